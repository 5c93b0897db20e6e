// Live teleoperation inputs (pose targets and twists from DDS, HTTP, the page) and the admission
// that validates them and gives the target to one operator at a time. World frame, SI units; the
// admission's clock is any monotonic clock in seconds (the live session uses the wall clock).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>

#include "hrisim/hri/limits.h"
#include "hrisim/hri/simulation/push.h"

namespace hrisim::hri {

/// One teleoperation sample as a source sends it.
struct TeleopSample {
  enum class Kind { kTarget, kTwist, kTakeControl };
  Kind kind = Kind::kTarget;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< kTarget: m, world
  /// kTarget: unit quaternion (w, x, y, z), world; (0, 0, 0, 0) keeps the current orientation.
  Eigen::Vector4d orientation = Eigen::Vector4d::Zero();
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();   ///< kTwist: m/s
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();  ///< kTwist: rad/s
  bool tool_frame = false;                            ///< kTwist: in the tool frame, else world
  PushSource source = PushSource::kLocal;
  std::string client_id;  ///< who sent it: the owner's name in the status
};

/// What became of a teleoperation sample.
enum class TeleopVerdict {
  kAccepted = 0,
  kNonFinite,  ///< NaN or infinite values: dropped
  kOversized,  ///< beyond TeleopLimits, a zero quaternion or an overlong client id: dropped
  kBusy,       ///< another source owns the target
  kQueueFull,  ///< the queue to the sim thread is full
  kReflex,     ///< a reflex has stopped the arm: no teleoperation until a reset
  kCount
};

/// The verdict's name ("accepted", "non_finite", "oversized", "busy", "queue_full", "reflex").
const char* TeleopVerdictName(TeleopVerdict verdict);

struct TeleopResult {
  TeleopVerdict verdict = TeleopVerdict::kAccepted;
  std::uint64_t id = 0;  ///< n-th accepted sample, when accepted
  bool took_ownership = false;
  std::string message;   ///< why it was refused, or how an accepted target was clipped, in words
  bool clipped = false;  ///< an accepted target was moved into the workspace
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< the target used (m), when clipped
};

/// Counters of the admission.
struct TeleopCounters {
  std::uint64_t accepted = 0;
  std::uint64_t busy = 0;     ///< refused while another source owned the target
  std::uint64_t dropped = 0;  ///< non-finite or oversized
  std::uint64_t takeovers = 0;
};

/// Validates samples and arbitrates ownership: the first source to send owns the target until
/// `ownership_timeout` after its last accepted sample or until End. Single-threaded (the live
/// session calls it under its callers' lock).
class TeleopAdmission {
 public:
  explicit TeleopAdmission(const TeleopLimits& limits = {});

  /// Decides on `sample` at `now` (s); an accepted sample refreshes its source's ownership.
  TeleopResult Admit(const TeleopSample& sample, double now);
  /// Ends the ownership of `client_id` (liveliness lost, connection closed); true when it owned.
  bool End(const std::string& client_id);
  /// The owner at `now`, or "" when none.
  std::string Owner(double now) const;
  /// The owner's source at `now` (meaningful when Owner is not empty).
  PushSource OwnerSource() const { return owner_source_; }
  const TeleopCounters& counters() const { return counters_; }
  /// Counts from zero again (a new session: reset, another scenario, a restart).
  void ResetCounters() { counters_ = TeleopCounters{}; }
  const TeleopLimits& limits() const { return limits_; }

 private:
  TeleopLimits limits_;
  TeleopCounters counters_;
  std::string owner_;
  PushSource owner_source_ = PushSource::kLocal;
  double owner_last_ = 0.0;
  std::uint64_t next_id_ = 1;
};

}  // namespace hrisim::hri
