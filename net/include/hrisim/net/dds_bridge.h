// The DDS bridge of a live session (README, "DDS and ROS 2"): pushes in over rt/hrisim/push and
// rt/hrisim/wrench, teleoperation in over rt/hrisim/target, rt/hrisim/target_twist and an optional
// unstamped twist topic, state out over rt/hrisim/joint_states, rt/hrisim/status and
// rt/hrisim/tool_wrench (world) and rt/hrisim/tool_wrench_tool (tool frame), ROS 2 compatible
// (Cyclone DDS, C API, hidden behind a pimpl: no DDS header leaks out of this one).
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

#include "hrisim/control/error.h"
#include "hrisim/hri/simulation/live_session.h"

namespace hrisim::net {

/// A DDS entity could not be created (bad domain, no free participant index, ...).
class DdsError : public hrisim::Error {
 public:
  using hrisim::Error::Error;
};

/// The domain id used when none is given: ROS_DOMAIN_ID when set to a number in [0, 232], else 0.
int DefaultDomain();

struct DdsOptions {
  int domain = 0;                      ///< DDS domain id, [0, 232]
  double joint_state_rate_hz = 100.0;  ///< rt/hrisim/joint_states, (0, 1 / control period]
  double status_rate_hz = 20.0;        ///< rt/hrisim/status, (0, 1 / control period]
  /// A ROS 2 topic of unstamped geometry_msgs/msg/Twist read as world-frame twists ("" for
  /// none), e.g. /spacenav/twist or /cmd_vel.
  std::string twist_topic;
};

/// "" when `name` is a valid ROS 2 topic name (letters, digits, _ and /, no empty part), else why.
std::string CheckTwistTopic(const std::string& name);
/// The DDS topic of a ROS 2 topic name: "/cmd_vel" is "rt/cmd_vel".
std::string TwistTopicDdsName(const std::string& name);

/// Counters of the bridge itself (the arbiter's verdicts are in the snapshot's push counters).
struct BridgeStats {
  std::uint64_t push_samples = 0;    ///< valid rt/hrisim/push samples received
  std::uint64_t wrench_samples = 0;  ///< valid rt/hrisim/wrench samples received
  std::uint64_t coalesced = 0;       ///< wrench samples superseded within 5.5 ms, not submitted
  std::uint64_t duplicates = 0;      ///< push samples whose (client, seq) was already taken
  std::uint64_t clients_ended = 0;   ///< EndClient calls (liveliness lost, disposed, unregistered)
  std::uint64_t joint_states_published = 0;
  std::uint64_t status_published = 0;
  std::uint64_t target_samples = 0;        ///< rt/hrisim/target samples received
  std::uint64_t twist_samples = 0;         ///< twist samples received (stamped and unstamped)
  std::uint64_t teleop_refused = 0;        ///< refused by the admission (busy, dropped, reflex)
  std::uint64_t teleop_bad_frame = 0;      ///< header.frame_id neither world nor tool (nor empty)
  std::uint64_t teleop_writers_ended = 0;  ///< teleoperation writers lost or gone
  std::uint64_t tool_wrench_published = 0;
};

/// Bridges a LiveSession to DDS. Readers take every sample on Cyclone's listener threads and hand
/// it to LiveSession::SubmitPush (source "dds"); a publishing thread of its own writes joint
/// states and status from LiveSession::Latest(); the sim thread only records one tick mark.
class DdsBridge {
 public:
  /// Creates the participant, readers and writers and starts the publishing thread. Call before
  /// session.Start() (it adds a tick observer). Throws DdsError, or std::invalid_argument naming
  /// the option that is out of range. `session` must outlive the bridge.
  DdsBridge(hri::LiveSession& session, const DdsOptions& options = {});
  /// Stops the publishing thread and deletes the participant (its pushes stay in the arbiter
  /// until they expire).
  ~DdsBridge();
  DdsBridge(const DdsBridge&) = delete;
  DdsBridge& operator=(const DdsBridge&) = delete;

  BridgeStats stats() const;
  /// Latencies (s) of the pushes applied since the last call: from the sample's header.stamp
  /// (the sender's CLOCK_REALTIME) to the end of the control tick that first applied it.
  std::vector<double> TakeLatencies();
  /// Latencies (s) of the teleoperation samples applied since the last call: from header.stamp
  /// to the end of the first tick whose reference the sample moved.
  std::vector<double> TakeTeleopLatencies();
  const DdsOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hrisim::net
