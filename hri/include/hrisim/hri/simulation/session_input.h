// One input a session takes between two ticks, as plain data: what a live session's sim thread
// applies, what a recording keeps with the tick that took it, and what a replay applies again at
// the same tick. Also the trajectory hash that says whether two runs went the same way.
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "hrisim/control/robot_model.h"
#include "hrisim/hri/simulation/push.h"

namespace hrisim::hri {

class Session;
struct Scenario;

/// An input between two ticks (SI units, world frame unless `tool_frame`).
struct SessionInput {
  enum class Kind : std::uint8_t {
    kPush,         ///< an admitted push (`push`)
    kEndClient,    ///< the end of every push of a client (`client`, its admission key)
    kPause,        ///< the simulation pauses (no tick until kResume)
    kResume,       ///< the simulation resumes
    kTakeControl,  ///< an operator takes the tool
    kTarget,       ///< a pose target: values x y z (m), then w x y z (all zero: keep the last)
    kTwist,        ///< a twist: values linear (m/s), then angular (rad/s), holding `hold` s
    kTeleopStop,   ///< the operator is gone: the reference comes to rest
    kSwap,         ///< a new session replaces the running one (reset, scenario change, restart)
    kEnd,          ///< the recording ends here (no input: where the last session stopped)
    kCount
  };
  Kind kind = Kind::kPush;
  AdmittedPush push;
  std::uint64_t client = 0;
  std::array<double, 7> values{};
  bool tool_frame = false;
  std::uint64_t teleop_id = 0;  ///< the live sample's id
  double hold = 0.1;            ///< s
  bool restart = false;         ///< kSwap: the session restarted by itself (loop)
};

/// The input kind's name in a recording ("push", "end_client", "pause", ...), "" when unknown.
const char* SessionInputKindName(SessionInput::Kind kind);
/// The kind with this name; false when there is none.
bool SessionInputKindFromName(const std::string& name, SessionInput::Kind& kind);

/// Applies a push, end of client or teleoperation input to `session` before its next tick; pause,
/// resume, swap and end belong to whoever owns the sessions and are ignored here.
void ApplySessionInput(Session& session, const SessionInput& input);

/// FNV-1a's 64-bit offset basis.
inline constexpr std::uint64_t kFnv1aBasis = 14695981039346656037ull;
/// The basis recordings of format 1 were hashed from (one digit short of FNV's): their recorded
/// hashes are checked with it.
inline constexpr std::uint64_t kFormat1HashBasis = 1469598103934665603ull;

/// FNV-1a (64 bit) of `size` bytes, continuing from `hash`.
inline std::uint64_t Fnv1a(const void* data, std::size_t size, std::uint64_t hash = kFnv1aBasis) {
  const unsigned char* bytes = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    hash ^= bytes[i];
    hash *= 1099511628211ull;
  }
  return hash;
}

/// FNV-1a (64 bit) over the bytes of q and dq of every tick, in tick order: equal runs give equal
/// hashes (summary.json's `trajectory_hash`).
class TrajectoryHash {
 public:
  /// Starts from FNV-1a's basis (or another one: kFormat1HashBasis for older recordings).
  explicit TrajectoryHash(std::uint64_t basis = kFnv1aBasis) : hash_(basis) {}
  /// Adds one tick's q (rad) and dq (rad/s).
  void Add(const control::Vector7& q, const control::Vector7& dq) {
    hash_ = Fnv1a(q.data(), sizeof(double) * 7, hash_);
    hash_ = Fnv1a(dq.data(), sizeof(double) * 7, hash_);
  }
  std::uint64_t value() const { return hash_; }
  /// 16 lower-case hex digits.
  static std::string Hex(std::uint64_t value) {
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(value));
    return text;
  }

 private:
  std::uint64_t hash_;
};

/// An input of a scenario's `inputs` list: applied before the tick at `t` (s).
struct ScriptedInput {
  double t = 0.0;
  SessionInput input;
};

/// One input as a live session's journal keeps it: with the session it went to and the tick.
struct JournalEntry {
  std::uint64_t segment = 0;  ///< sessions handed over before the one that took it (0: the first)
  long tick = 0;              ///< ticks that session had done when it took the input
  SessionInput input;
  std::uint64_t hash = 0;                    ///< kSwap, kEnd: trajectory hash of every tick so far
  std::shared_ptr<const Scenario> scenario;  ///< kSwap: the new session's scenario
};

}  // namespace hrisim::hri
