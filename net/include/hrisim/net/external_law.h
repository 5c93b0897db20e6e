// controller.type: external (docs/EXTERNAL_CONTROLLER.md): a control law that runs in another
// process and talks to hrisim over DDS (ROS 2 layouts). hrisim publishes the URDF on
// rt/robot_description, each control tick's joint state on rt/hrisim/controller/joint_states and
// its reference on rt/hrisim/controller/reference, stamped with the tick's sim time; the
// controller answers each state on rt/hrisim/joint_command with the joint torques and the same
// stamp. The law runs under control::Controller like any other: reflexes, limits and the stop.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "hrisim/control/control_law.h"

namespace hrisim::net {

/// How the law meets the controller's answers.
enum class ExternalMode {
  /// hrisim run: each tick waits for the answer to its own state (deterministic whatever the
  /// network); controller.timeout wall s without one is the fault controller_timeout.
  kLockstep,
  /// hrisim demo: each tick takes the newest answer, no older than controller.max_age ticks, and
  /// never waits; past that age (or `timeout` before the first answer) the fault stops the arm.
  kRealtime,
};

/// "lockstep" or "realtime".
const char* ExternalModeName(ExternalMode mode);

/// What the external law saw, summed over every session the link served.
struct ExternalStats {
  ExternalMode mode = ExternalMode::kLockstep;
  bool started = false;                ///< a law was built: the DDS entities exist
  std::uint64_t states_published = 0;  ///< joint states written (resends in lockstep included)
  std::uint64_t commands_received = 0;
  std::uint64_t commands_applied = 0;  ///< ticks whose torque came from a command
  std::uint64_t rejected_size = 0;     ///< effort not of 7 values
  std::uint64_t rejected_non_finite = 0;
  std::uint64_t rejected_names = 0;    ///< names given but not the URDF's 7 joints
  std::uint64_t commands_clamped = 0;  ///< an effort beyond its URDF limit (clamped to it)
  std::uint64_t unmatched = 0;         ///< valid commands whose stamp answered no awaited state
  std::uint64_t faults = 0;            ///< controller_timeout reported
  std::uint64_t round_trips = 0;       ///< states whose first answer was timed
  double round_trip_p50 = 0.0, round_trip_p99 = 0.0, round_trip_max = 0.0;  ///< s
  /// Real time: ticks that applied an answer 1, 2, ..., 7 ticks old, and 8 or more.
  std::array<std::uint64_t, 8> answer_age{};
  std::int64_t last_state_stamp_ns = -1, last_command_stamp_ns = -1;  ///< sim time, ns

  /// Commands refused (size, non-finite, names).
  std::uint64_t rejected_total() const {
    return rejected_size + rejected_non_finite + rejected_names;
  }
};

/// One line for people: "lockstep: 1001 states, 1001 commands received, applied on 1001 ticks,
/// 0 rejected (...), ...; round trip p50 41 us, ...".
std::string DescribeExternalStats(const ExternalStats& stats);

/// The DDS side of the external law, one per process: a participant on `domain` with the
/// writers, the command reader and, in real time, a writer thread (the sim thread only fills a
/// lock-free mailbox). Idle until the first law is built (nothing touches DDS before). Laws keep
/// it alive while they exist.
class ExternalLink {
 public:
  /// Throws std::invalid_argument when `domain` is outside [0, 232].
  ExternalLink(int domain, ExternalMode mode);
  ~ExternalLink();
  ExternalLink(const ExternalLink&) = delete;
  ExternalLink& operator=(const ExternalLink&) = delete;

  /// The counters so far (any thread).
  ExternalStats stats() const;
  ExternalMode mode() const;
  int domain() const;

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
  friend void AddExternalLaw(control::ControlLawRegistry& registry,
                             const std::shared_ptr<ExternalLink>& link);
};

/// Adds "external" to `registry`, served by `link`. Building the law (on the caller's thread)
/// starts the link's DDS entities and publishes the robot's URDF; it throws
/// std::invalid_argument naming what failed (the URDF file, DDS).
void AddExternalLaw(control::ControlLawRegistry& registry,
                    const std::shared_ptr<ExternalLink>& link);

/// The built-in laws and "external" served by `link`.
std::shared_ptr<const control::ControlLawRegistry> LawsWithExternal(
    const std::shared_ptr<ExternalLink>& link);

}  // namespace hrisim::net
