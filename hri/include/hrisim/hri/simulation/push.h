// Pushes from every source (scripts, DDS, the browser) and the arbiter that validates, clamps,
// expires and sums them. Forces in N and torques in N m in the world frame, points in the link
// frame (m), times in simulation seconds.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "hrisim/control/robot_model.h"
#include "hrisim/hri/limits.h"
#include "hrisim/hri/simulation/push_profile.h"

namespace hrisim::hri {

/// Where a push comes from.
enum class PushSource { kScript, kDds, kBrowser, kHttp, kLocal };
/// The source's name: "script", "dds", "browser", "http" or "local" (a caller in this process).
const char* PushSourceName(PushSource source);

/// A push as requested by a source (before validation).
struct Push {
  std::string link;                                  ///< URDF link name, link_1..link_7 or tool
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   ///< application point, link frame, m
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   ///< world frame, N
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  ///< world frame, N m
  double start = 0.0;                                ///< s; a negative value means "now"
  double duration = 0.0;                             ///< s, (0, max_duration]
  PushProfile profile = PushProfile::kStep;
  PushSource source = PushSource::kScript;
  std::string client_id;  ///< who sent it (all pushes of a client can be ended together)
};

/// Why a push was rejected or clamped; the counters in the status are indexed by it.
enum class PushVerdict {
  kAccepted = 0,
  kNonFinite,
  kUnknownLink,
  kPointTooFar,
  kBadDuration,
  kOversizedString,
  kTooManyClients,
  kRateLimited,
  kBusy,  ///< the queue to the sim thread is full
  kCount
};

/// Name of a verdict for logs and JSON ("non_finite", "unknown_link", ...).
const char* VerdictName(PushVerdict verdict);

/// The result of submitting one push.
struct SubmitResult {
  PushVerdict verdict = PushVerdict::kAccepted;
  bool force_clamped = false;
  bool torque_clamped = false;
  std::uint64_t id = 0;  ///< set when accepted
  std::string message;   ///< human-readable reason when rejected
};

/// A wrench acting during one tick, already scaled by its profile.
struct ActiveWrench {
  int link_index = 0;  ///< 0..6
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
};

/// Counts of what the arbiter did, for the status and the summary.
struct PushCounters {
  std::uint64_t accepted = 0;
  std::uint64_t applied = 0;  ///< accepted pushes that acted on the robot for at least one tick
  std::array<std::uint64_t, static_cast<int>(PushVerdict::kCount)> rejected{};
  std::uint64_t force_clamped = 0;
  std::uint64_t torque_clamped = 0;
  std::uint64_t rejected_total() const;
};

/// Profile factor in [0, 1] of a push `elapsed` seconds after its start (duration in s).
double ProfileFactor(PushProfile profile, double elapsed, double duration);

/// A push that passed admission, validated and clamped: plain data, so that it can travel through
/// a lock-free queue to the sim thread. Vectors as in Push (link frame point, world frame force).
struct AdmittedPush {
  std::uint64_t id = 0;
  std::uint64_t client = 0;  ///< the client's key, from the admission that accepted it
  int link_index = 0;        ///< 0..6
  std::array<double, 3> point{}, force{}, torque{};
  double start = -1.0;  ///< s, sim time; negative: the tick that takes it in
  double duration = 0.0;
  PushProfile profile = PushProfile::kStep;
  bool force_clamped = false, torque_clamped = false;
};

/// The verdict on each push: validation against the limits and the model's links, clamping,
/// a rate limit per client and a cap on clients with pushes in force. Not thread-safe: one
/// thread at a time (LiveSession keeps it on the callers' side, away from the sim thread).
class PushAdmission {
 public:
  /// `model` names the links (kept by reference); push ids and client keys (two counters) start
  /// after `first_id`.
  PushAdmission(const control::RobotModel& model, const PushLimits& limits = {},
                std::uint64_t first_id = 0);
  /// Decides on `push` at `now` (s, the clock of the rate limit and of the client cap); fills
  /// `admitted` when accepted.
  SubmitResult Admit(const Push& push, double now, AdmittedPush& admitted);
  /// The key of a client that has pushed, or 0; the client no longer counts for the cap.
  std::uint64_t Forget(const std::string& client_id);
  /// Rejections by verdict, accepted pushes and clamps so far.
  const PushCounters& counters() const { return counters_; }
  const PushLimits& limits() const { return limits_; }
  /// The largest push id given out so far (`first_id` before the first).
  std::uint64_t last_id() const { return next_id_ - 1; }

 private:
  struct Client {
    std::uint64_t key;
    double tokens;        // rate-limit bucket, burst 20
    double last;          // s, last refill
    double active_until;  // s, end of its last accepted push
  };
  const control::RobotModel& model_;
  PushLimits limits_;
  std::map<std::string, Client> clients_;
  PushCounters counters_;
  std::uint64_t next_id_;
  std::uint64_t next_key_;
};

/// Pushes in force that an arbiter and a session hold room for from the start (more grow them).
inline constexpr std::size_t kReservedPushes = 256;

/// The pushes in force: sums them each tick and expires them. Single-threaded, owned by the
/// thread that runs the ticks; Submit admits through an admission of its own (scripts, offline
/// runs), Insert takes what an outside admission accepted.
class PushArbiter {
 public:
  /// `model` names the links; kept by reference.
  PushArbiter(const control::RobotModel& model, const PushLimits& limits = {});

  /// Validates and queues a push; `now` is the current sim time (used for start < 0 and the rate).
  SubmitResult Submit(const Push& push, double now);
  /// Queues an admitted push; a negative start becomes `now` (sim time, s).
  void Insert(const AdmittedPush& push, double now);
  /// Ends every push that `client_id` submitted through Submit, at once.
  void EndClient(const std::string& client_id);
  /// Ends every push of the client with this admission key.
  void EndClientKey(std::uint64_t client);
  /// Ends the pushes of `client_id` gently at sim time `now`: those not started are dropped, those
  /// in force fade to zero over `fade` s (half a cosine) and end.
  void FadeOutClient(const std::string& client_id, double now, double fade);
  /// The wrenches acting at sim time t (expired pushes are dropped).
  void Collect(double t, std::vector<ActiveWrench>& wrenches);
  /// Number of pushes active at the last Collect.
  std::size_t active_count() const { return active_; }
  /// What was submitted and inserted, and applied.
  PushCounters counters() const;
  /// The largest id inserted (0 before the first): the tick that applies a push is the first
  /// whose last_inserted_id reaches its id.
  std::uint64_t last_inserted_id() const { return last_inserted_id_; }
  /// Continues the inserted ids of the arbiter this one replaces (a live session's swap).
  void ContinueIds(const PushArbiter& previous) {
    last_inserted_id_ = std::max(last_inserted_id_, previous.last_inserted_id_);
  }
  const PushLimits& limits() const { return admission_.limits(); }

 private:
  struct Entry {
    AdmittedPush push;
    bool applied;
    bool submitted;  // through Submit: its client key is this arbiter's own admission's
    double fade_start = 0.0, fade_length = -1.0;  // s; a negative length: no fade
  };
  PushAdmission admission_;
  std::vector<Entry> entries_;
  std::uint64_t inserted_ = 0, applied_ = 0, force_clamped_ = 0, torque_clamped_ = 0;
  std::uint64_t last_inserted_id_ = 0;
  std::size_t active_ = 0;
};

/// Scales a finite `v` down to norm `limit` along its own direction when it is longer (true), for
/// any finite components (even when the norm itself exceeds the largest double).
bool ClampNorm(Eigen::Vector3d& v, double limit);

/// Link index (0..6) of a pushable link name (link_1..link_7; the tool maps to link_7),
/// -1 when unknown or not pushable.
int PushableLinkIndex(const control::RobotModel& model, const std::string& link);

}  // namespace hrisim::hri
