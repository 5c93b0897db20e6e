#include "hrisim/hri/simulation/snapshot.h"

#include <cmath>
#include <memory>
#include <new>
#include <vector>

#include "hrisim/hri/simulation/session.h"
#include "simulation/snapshot_pool.h"

namespace hrisim::hri {

ToolWrench EstimatedToolWrench(const Snapshot& snapshot, const control::RobotModel& model) {
  control::ModelData data;
  const control::Vector6 w =
      control::TipWrenchFromJointTorque(model, data, snapshot.q, snapshot.gamma);
  return ToolWrench{w.head<3>(), w.tail<3>()};
}

void FillSnapshot(const Session& s, const std::shared_ptr<const Scenario>& scene, Snapshot& out) {
  const TickRecord& r = s.last();
  out.sequence = 0;
  out.scenario.assign(s.scenario().name);
  out.controller.assign(s.controller().law().name());
  out.mode = s.reflex() ? SessionMode::kReflex : SessionMode::kRunning;
  if (!s.reflex()) {
    out.reflex.reset();
  } else if (out.reflex) {
    *out.reflex = *s.reflex();  // the name's assignment reuses the string
  } else {
    out.reflex = s.reflex();
  }
  out.sim_time = s.ticks() == 0 ? 0.0 : r.t;
  out.duration = s.scenario().run_time();
  out.finished = s.done() && !s.teleop().live;
  out.loop = false;
  out.restarts = 0;
  out.realtime_factor = 0.0;
  out.q = s.ticks() == 0 ? s.scenario().robot.initial_q : r.q;
  out.dq = r.dq;
  out.q_d = r.q_d;
  out.tau = r.tau;
  out.gamma = r.gamma;
  out.tau_ext = r.tau_ext;
  control::ModelData pose_data;
  control::ForwardKinematics(s.model(), pose_data, out.q);
  out.link_poses = pose_data.link_pose_world;
  out.tool_pose = pose_data.tip_pose_world;
  out.desired_position = r.desired_position;
  out.desired_orientation = Eigen::Quaterniond(r.desired_quaternion[0], r.desired_quaternion[1],
                                               r.desired_quaternion[2], r.desired_quaternion[3]);
  double e = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (s.controller().options().task.position[i]) e += r.position_error[i] * r.position_error[i];
  }
  out.position_error = std::sqrt(e);
  out.orientation_error = r.orientation_error;
  out.joint_error_norm = r.joint_error.norm();
  out.pushes.clear();  // keeps its capacity
  for (const ActiveWrench& w : s.active_wrenches()) {
    out.pushes.push_back(
        PushView{w.link_index, pose_data.link_pose_world[w.link_index] * w.point, w.force});
  }
  out.push_counters = s.arbiter().counters();
  const TeleopStatus& teleop = s.teleop();
  TeleopView& view = out.teleop;
  view.live = teleop.live;
  view.last_id = teleop.last_id;
  view.applied = teleop.applied;
  view.clipped = teleop.clipped;
  view.message.assign(teleop.message);
  view.target = teleop.target;
  view.target_orientation = teleop.target_orientation;
  view.active = false;
  view.at_rest = true;
  view.limits = control::MotionLimits{};
  if (const control::OnlineReference* online = s.online_reference()) {
    view.active = true;
    view.at_rest = online->at_rest();
    view.limits = online->limits();
  }
  out.contact = r.contact;
  if (out.scene != scene) out.scene = scene;
  out.segment = 0;
}

std::shared_ptr<Snapshot> MakeSnapshot(const Session& session,
                                       std::shared_ptr<const Scenario> scene) {
  auto snapshot = std::make_shared<Snapshot>();
  FillSnapshot(session, scene, *snapshot);
  return snapshot;
}

namespace detail {

struct SnapshotPool::Storage {
  std::unique_ptr<Entry[]> entries;
  std::size_t size = 0;
};

namespace {

// Places the control block of a pooled snapshot's shared_ptr in the entry's block and frees the
// entry when the block goes (after the last reference and the deleter). It holds the storage, so
// that a snapshot held beyond the live session keeps its entry.
template <typename T>
struct BlockAllocator {
  using value_type = T;
  std::shared_ptr<SnapshotPool::Storage> storage;
  SnapshotPool::Entry* entry = nullptr;

  BlockAllocator(std::shared_ptr<SnapshotPool::Storage> s, SnapshotPool::Entry* e) noexcept
      : storage(std::move(s)), entry(e) {}
  template <typename U>
  BlockAllocator(const BlockAllocator<U>& other) noexcept  // NOLINT: rebinding converts
      : storage(other.storage), entry(other.entry) {}

  T* allocate(std::size_t n) {
    static_assert(
        sizeof(T) <= sizeof(SnapshotPool::Entry::block) && alignof(T) <= alignof(std::max_align_t),
        "the control block does not fit the entry's block");
    if (n != 1) throw std::bad_alloc();
    return reinterpret_cast<T*>(entry->block);
  }
  void deallocate(T*, std::size_t) noexcept { entry->free.store(true, std::memory_order_release); }
  template <typename U>
  bool operator==(const BlockAllocator<U>& other) const noexcept {
    return entry == other.entry;
  }
};

// The snapshot stays in its entry: nothing to delete.
struct KeepInPool {
  void operator()(const Snapshot*) const noexcept {}
};

}  // namespace

SnapshotPool::SnapshotPool(std::size_t size, std::size_t pushes, std::size_t text)
    : storage_(std::make_shared<Storage>()) {
  storage_->entries = std::make_unique<Entry[]>(size);
  storage_->size = size;
  for (std::size_t i = 0; i < size; ++i) {
    Entry& e = storage_->entries[i];
    e.snapshot.pushes.reserve(pushes);
    e.snapshot.scenario.reserve(text);
    e.snapshot.controller.reserve(text);
    e.snapshot.teleop.message.reserve(text);
    e.spare_reflex_name.reserve(text);
  }
}

SnapshotPool::Entry* SnapshotPool::Acquire() {
  for (std::size_t k = 0; k < storage_->size; ++k) {
    Entry& e = storage_->entries[(next_ + k) % storage_->size];
    if (e.free.load(std::memory_order_acquire)) {
      e.free.store(false, std::memory_order_relaxed);
      next_ = (next_ + k + 1) % storage_->size;
      return &e;
    }
  }
  return nullptr;
}

std::shared_ptr<const Snapshot> SnapshotPool::Share(Entry& entry) {
  return std::shared_ptr<const Snapshot>(&entry.snapshot, KeepInPool{},
                                         BlockAllocator<Snapshot>(storage_, &entry));
}

std::size_t SnapshotPool::size() const { return storage_->size; }

}  // namespace detail
}  // namespace hrisim::hri
