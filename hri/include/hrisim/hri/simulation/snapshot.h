// The latest state of a live session for other threads (DDS bridge, renderer, viewer server):
// published by the sim thread, read without blocking it. World frame, SI units.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hrisim/control/controller.h"
#include "hrisim/control/online_reference.h"
#include "hrisim/control/robot_model.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/push.h"

namespace hrisim::hri {

/// A push acting now, for drawing (arrow from point_world along force_world).
struct PushView {
  int link_index = 0;
  Eigen::Vector3d point_world = Eigen::Vector3d::Zero();  ///< m
  Eigen::Vector3d force_world = Eigen::Vector3d::Zero();  ///< N
};

/// What a live session is doing.
enum class SessionMode { kRunning, kPaused, kReflex };
/// The mode's name on the wire (DDS status, viewer state): "running", "paused" or "reflex".
inline const char* SessionModeName(SessionMode mode) {
  switch (mode) {
    case SessionMode::kRunning:
      return "running";
    case SessionMode::kPaused:
      return "paused";
    case SessionMode::kReflex:
      return "reflex";
  }
  return "unknown";
}

/// Teleoperation as the session sees it (world frame).
struct TeleopView {
  bool live = false;    ///< an operator took control
  bool active = false;  ///< the reference is online (teleoperation scenario or live)
  bool at_rest = true;  ///< the online reference is at rest
  std::uint64_t last_id = 0, applied = 0, clipped = 0;
  std::string message;                    ///< why the newest clipped target was moved
  std::optional<Eigen::Vector3d> target;  ///< m
  std::optional<Eigen::Quaterniond> target_orientation;
  control::MotionLimits limits;
};

/// The state of the session at one tick.
struct Snapshot {
  std::uint64_t sequence = 0;                ///< increases with every published snapshot
  std::string scenario;                      ///< scenario name
  std::string controller;                    ///< the law that runs (controller.type)
  SessionMode mode = SessionMode::kRunning;  ///< kReflex: stopped until a reset
  double sim_time = 0.0;                     ///< s
  double duration = 0.0;                     ///< s, the scenario's
  bool finished = false;       ///< the duration has been simulated (never under live teleoperation)
  bool loop = false;           ///< a finished scenario restarts by itself (LiveSession::SetLoop)
  std::uint64_t restarts = 0;  ///< times it restarted by itself since the live session began
  double realtime_factor = 0.0;  ///< sim time over wall time, last second
  control::Vector7 q = control::Vector7::Zero(), dq = control::Vector7::Zero();
  control::Vector7 q_d = control::Vector7::Zero(), tau = control::Vector7::Zero();
  control::Vector7 gamma = control::Vector7::Zero(), tau_ext = control::Vector7::Zero();
  std::array<Eigen::Isometry3d, control::kDof> link_poses;      ///< link frames, world
  Eigen::Isometry3d tool_pose = Eigen::Isometry3d::Identity();  ///< tool tip
  Eigen::Vector3d desired_position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond desired_orientation = Eigen::Quaterniond::Identity();
  double position_error = 0.0;     ///< m, over the constrained position rows
  double orientation_error = 0.0;  ///< geodesic, rad
  double joint_error_norm = 0.0;   ///< |q_d - q|, rad
  std::vector<PushView> pushes;
  PushCounters push_counters;
  TeleopView teleop;
  bool contact = false;
  std::optional<control::Reflex> reflex;  ///< the reflex that stopped the arm, until a reset
  std::shared_ptr<const Scenario> scene;  ///< static scene (table, obstacles) of this scenario
  std::uint64_t segment = 0;              ///< sessions handed over before this one
};

class Session;

/// The state of `session` after its last tick as a snapshot (what LiveSession publishes, without
/// the live session's own fields: sequence, mode, loop, restarts, real-time factor, rejected
/// pushes, segment and hash); `scene` is the scenario it was built from.
std::shared_ptr<Snapshot> MakeSnapshot(const Session& session,
                                       std::shared_ptr<const Scenario> scene);

/// MakeSnapshot's state written into `out`, every field, in place: it allocates only where a text
/// or the push list outgrows what `out` holds already (LiveSession's sim thread refills the
/// snapshots of a pool so).
void FillSnapshot(const Session& session, const std::shared_ptr<const Scenario>& scene,
                  Snapshot& out);

/// A wrench at the tool tip: force (N) and torque about the tip (N m).
struct ToolWrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
};

/// The observer's external torque estimate (gamma) of `snapshot` as the wrench at the tool tip,
/// world axes (computed by whoever publishes it, not on the sim thread).
ToolWrench EstimatedToolWrench(const Snapshot& snapshot, const control::RobotModel& model);

/// Holds the newest snapshot. Publish (one thread, the sim thread) never waits and never
/// allocates: it writes a slot that no reader holds and then publishes its index. Latest (any
/// thread) marks the slot it reads and retries if the slot stopped being the newest meanwhile, so a
/// slot is never written while a reader copies it (sequentially consistent marks and index). No
/// lock anywhere.
class SnapshotBuffer {
 public:
  /// Replaces the newest snapshot (one publishing thread); false when every other slot is held by
  /// a reader, and this snapshot is dropped (the next one will be published).
  bool Publish(std::shared_ptr<const Snapshot> snapshot) {
    const int newest = newest_.load();
    for (int k = 1; k <= kSlots; ++k) {
      const int slot = ((newest < 0 ? 0 : newest) + k) % kSlots;
      if (slot == newest || slots_[slot].readers.load() != 0) continue;
      slots_[slot].snapshot = std::move(snapshot);
      newest_.store(slot);
      return true;
    }
    return false;
  }
  /// The newest snapshot, or nullptr before the first (any thread).
  std::shared_ptr<const Snapshot> Latest() const {
    for (;;) {
      const int slot = newest_.load();
      if (slot < 0) return nullptr;
      slots_[slot].readers.fetch_add(1);
      if (newest_.load() == slot) {
        std::shared_ptr<const Snapshot> snapshot = slots_[slot].snapshot;
        slots_[slot].readers.fetch_sub(1);
        return snapshot;
      }
      slots_[slot].readers.fetch_sub(1);  // replaced meanwhile: read the newer one
    }
  }

 private:
  static constexpr int kSlots = 8;  // the newest, plus one for each reader copying a pointer
  struct Slot {
    std::shared_ptr<const Snapshot> snapshot;
    mutable std::atomic<int> readers{0};
  };
  std::array<Slot, kSlots> slots_{};
  std::atomic<int> newest_{-1};
};

}  // namespace hrisim::hri
