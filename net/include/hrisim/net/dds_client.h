// Clients of a simulator's DDS bridge: the push client of `hrisim push` (the deadman writer QoS of
// README "DDS and ROS 2": reliable, keep last 1, lifespan 300 ms, liveliness MANUAL_BY_TOPIC with a
// 500 ms lease that the client asserts while its push lasts) and a status view.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hrisim::net {

/// What became of one recent push, as the simulator reports it in its status.
struct PushAckView {
  std::string client_id;
  std::uint32_t seq = 0;
  std::string verdict;  ///< "accepted", or the arbiter's reason ("non_finite", "unknown_link", ...)
  bool applied = false;
  double applied_sim_time = 0.0;     ///< s
  std::int64_t applied_wall_ns = 0;  ///< CLOCK_REALTIME of the tick that applied it
};

/// One rt/hrisim/status sample (world frame, SI units).
struct StatusView {
  std::string scenario, mode;
  double sim_time = 0.0;
  std::array<double, 3> tool_position{}, desired_position{};
  std::array<double, 4> tool_orientation{}, desired_orientation{};  ///< quaternion w, x, y, z
  double position_error = 0.0, orientation_error = 0.0, joint_error_norm = 0.0;
  std::array<double, 7> gamma{};
  std::uint32_t active_pushes = 0;
  std::uint64_t pushes_accepted = 0, pushes_applied = 0, pushes_rejected = 0;
  std::array<std::uint64_t, 7> rejected_by{};  ///< non_finite, unknown_link, point_too_far,
                                               ///< bad_duration, oversized_string,
                                               ///< too_many_clients, rate_limited
  std::uint64_t force_clamped = 0, torque_clamped = 0;
  double realtime_factor = 0.0;
  std::vector<PushAckView> acks;
  /// The reflex that stopped the arm ("" when none), when it tripped (s), its joint (1..7, 0 for
  /// none), value and limit.
  std::string reflex;
  double reflex_time = 0.0;
  std::uint32_t reflex_joint = 0;
  double reflex_value = 0.0, reflex_limit = 0.0;
  /// Teleoperation: an operator took control; who owns the target ("" when none); samples
  /// refused as busy, dropped; targets clipped (the newest one's reason); the target in use.
  bool teleop_live = false;
  std::string teleop_owner;
  std::uint64_t teleop_busy = 0, teleop_dropped = 0, teleop_clipped = 0;
  std::string teleop_message;
  std::optional<std::array<double, 3>> teleop_target;
  std::array<double, 4> teleop_target_orientation{1, 0, 0, 0};  ///< w, x, y, z
  bool teleop_at_rest = true;
  std::string recording;   ///< "off", "recording DIR" or "stopped: why"
  std::string controller;  ///< the law that runs (controller.type)
};

/// A push as a client sends it: point in the link frame (m), force (N) and torque (N m) in the
/// world frame, duration in s.
struct PushRequest {
  std::string link;
  std::array<double, 3> point{}, force{}, torque{};
  double duration = 1.0;
};

/// A participant with a deadman push writer and a status reader (throws DdsError on failure).
class PushClient {
 public:
  PushClient(int domain, std::string client_id);
  ~PushClient();  ///< deletes the writer: its instance is disposed, so its pushes end at once
  PushClient(const PushClient&) = delete;
  PushClient& operator=(const PushClient&) = delete;

  /// Waits until a simulator's push reader and status writer are matched; false on timeout (s).
  bool WaitForSimulator(double timeout_s);
  /// Writes one push stamped now; returns its seq (1, 2, ...). A nonzero `resend_seq` sends the
  /// sample again under that seq: the simulator applies a (client, seq) at most once.
  std::uint32_t Send(const PushRequest& request, std::uint32_t resend_seq = 0);
  /// Tells the simulator this client is alive (call at least every 500 ms while pushing).
  void AssertLiveliness();
  /// The newest status received since the last call.
  std::optional<StatusView> TakeStatus();
  const std::string& client_id() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A teleoperation client: rt/hrisim/target and rt/hrisim/target_twist writers (best effort is
/// enough for a stream; `hrisim target` resends) with automatic liveliness of a given lease, and
/// a status reader. Throws DdsError on failure.
class TeleopClient {
 public:
  /// `liveliness_lease` (s): how soon the simulator notices this process is gone.
  TeleopClient(int domain, double liveliness_lease = 0.5);
  ~TeleopClient();
  TeleopClient(const TeleopClient&) = delete;
  TeleopClient& operator=(const TeleopClient&) = delete;

  /// Waits until a simulator's target reader and status writer are matched; false on timeout.
  bool WaitForSimulator(double timeout_s);
  /// Writes a pose target (world frame: m, quaternion w, x, y, z), stamped `stamp_ns` (0: now).
  void SendTarget(const std::array<double, 3>& position, const std::array<double, 4>& orientation,
                  std::int64_t stamp_ns = 0);
  /// Writes a twist (m/s, rad/s) in `frame` ("world" or "tool"), stamped `stamp_ns` (0: now).
  void SendTwist(const std::array<double, 3>& linear, const std::array<double, 3>& angular,
                 const std::string& frame = "world", std::int64_t stamp_ns = 0);
  /// The newest status received since the last call.
  std::optional<StatusView> TakeStatus();
  /// How the simulator names this client as the target's owner ("dds/<GUID prefix>").
  const std::string& client_id() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Wall clock (CLOCK_REALTIME) in ns, as stamped into headers.
std::int64_t WallClockNs();

/// What the statuses say of one push so far.
struct PushAnswer {
  enum class State { kNone, kAccepted, kApplied, kRejected };
  State state = State::kNone;
  PushAckView ack;  ///< the ack that says so (all but kNone)
};

/// The answer one status gives to the push (`client_id`, `seq`): a rejection of any of its
/// samples wins, then an application, then an acceptance.
PushAnswer AnswerOf(const StatusView& status, const std::string& client_id, std::uint32_t seq);

/// Follows one tool target through the simulator's statuses: what `hrisim target` waits for.
class TargetWatch {
 public:
  enum class State {
    kWaiting,  ///< not there yet
    kReached,  ///< the tool is within the tolerances and its reference rests on the goal
    kReflex,   ///< a reflex holds the arm
    kBusy,     ///< another source owns the target
  };
  /// `position` (m), `orientation` (unit quaternion w, x, y, z; none: keep the current one) and
  /// the tolerances (m, rad) of the target that `client_id` sends.
  TargetWatch(std::string client_id, const std::array<double, 3>& position,
              const std::optional<std::array<double, 4>>& orientation, double tolerance,
              double angle_tolerance);
  /// Reads one status. `note` gets a line to print once: how the simulator moved a target out of
  /// reach (left as it is otherwise).
  State Update(const StatusView& status, std::string& note);
  /// The point the tool goes to (the target, or the reachable point nearest it).
  const std::array<double, 3>& goal() const { return goal_; }
  /// The goal is not the target itself.
  bool clipped() const { return clipped_; }
  /// The tool's distance (m; -1 before this client owned the target) and angle (rad) from the goal
  /// in the newest status that named this client the owner.
  double distance() const { return distance_; }
  double angle() const { return angle_; }

 private:
  std::string client_id_;
  std::array<double, 3> position_;
  std::optional<std::array<double, 4>> orientation_;
  double tolerance_, angle_tolerance_;
  std::array<double, 3> goal_;
  int refused_ = 0;
  bool owned_ = false, clipped_ = false, clip_reported_ = false;
  double distance_ = -1.0, angle_ = 0.0;
};

/// Geodesic angle (rad) between two unit quaternions (w, x, y, z); NaN when either is not finite
/// or not of unit norm within 1e-6.
double QuaternionAngle(const std::array<double, 4>& a, const std::array<double, 4>& b);

}  // namespace hrisim::net
