// The limits of the hri module in one place: what a push and a teleoperation sample may ask, and
// the sizes of the queues to and from the sim thread. control/limits.h holds the reflexes and the
// motion limits; docs/REFERENCE.md lists every limit (tests/app/limits_table_test.cpp checks it).
#pragma once

#include <cstddef>

namespace hrisim::hri {

/// Safety limits applied to every push, whatever its source (docs/REFERENCE.md lists them).
struct PushLimits {
  double max_force = 150.0;            ///< N; larger forces are clamped (ISO/TS 15066 upper arm)
  double max_torque = 20.0;            ///< N m; larger torques are clamped
  double max_point_distance = 0.3;     ///< m from the link origin; farther points are rejected
  double max_duration = 5.0;           ///< s; longer (or non-positive) durations are rejected
  std::size_t max_string_length = 64;  ///< link and client id
  std::size_t max_clients = 16;        ///< distinct clients with active pushes
  double max_rate_per_client = 200.0;  ///< pushes per second per client (token bucket)
  double rate_burst = 20.0;            ///< pushes a client may send at once (the bucket size)
};

/// Validation limits of teleoperation samples and the ownership rule.
struct TeleopLimits {
  double max_target_distance = 3.0;  ///< m from the world origin; farther targets are dropped
  double max_linear_speed = 2.0;     ///< m/s; faster twists are dropped (slower ones are scaled
                                     ///< to the motion limits)
  double max_angular_speed = 2.0 * 3.14159265358979323846;  ///< rad/s, likewise
  /// A target's quaternion must have a norm within this of 1 (or be all zero: keep the current
  /// orientation); it is normalised where it is used.
  double max_quaternion_error = 0.01;
  double ownership_timeout = 0.5;  ///< s after its last sample an owner lets go
  double twist_hold = 0.1;         ///< s a twist sample holds
  std::size_t max_client_length = 96;
};

/// Commands (pushes, teleoperation samples, session commands) that may wait for the sim thread;
/// beyond it a submission is refused as busy.
inline constexpr std::size_t kInputQueueCapacity = 8192;

/// Inputs a live session's journal keeps for the recorder's thread (beyond: lost and counted).
inline constexpr std::size_t kJournalCapacity = std::size_t{1} << 15;

}  // namespace hrisim::hri
