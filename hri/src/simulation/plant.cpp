#include "hrisim/hri/simulation/plant.h"

#include <algorithm>
#include <numbers>
#include <stdexcept>

#include "hrisim/physics/bullet_world.h"
#include "scenarios/scenario_options.h"

namespace hrisim::hri {
namespace {

static_assert(physics::kReservedWrenches >= kReservedPushes,
              "a world holds room for the pushes a session does");

using control::Vector7;

class IdealPlant final : public Plant {
 public:
  IdealPlant(const control::RobotModel& model, const Vector7& q0) : model_(model), q_(q0) {
    // Hard stops: a spring-damper past each limit, tuned on the joint's own inertia at q0 to
    // a 20 Hz, critically damped mode: with the drive inertias a joint's full effort pushes it
    // less than 0.01 rad past its limit.
    control::ComputeMassMatrix(model_, data_, q0);
    constexpr double kStopOmega = 2.0 * std::numbers::pi * 20.0;  // rad/s
    for (int i = 0; i < control::kDof; ++i) {
      const double inertia = data_.mass_matrix(i, i);
      stop_stiffness_[i] = inertia * kStopOmega * kStopOmega;
      stop_damping_[i] = 2.0 * inertia * kStopOmega;
    }
    lower_ = model_.lower_limits();
    upper_ = model_.upper_limits();
  }

  void Step(const Vector7& tau, const std::vector<ActiveWrench>& wrenches, double dt) override {
    tau_ext_.setZero();
    if (!wrenches.empty()) {
      control::ForwardKinematics(model_, data_, q_);
      for (const ActiveWrench& w : wrenches) {
        control::Vector6 wrench;
        wrench << w.force, w.torque;
        tau_ext_ -=
            control::PointJacobian(model_, data_, w.link_index, w.point).transpose() * wrench;
      }
    }
    // The stop torques are state dependent: evaluated at every RK4 stage.
    control::IntegrateRk4(
        model_, data_, q_, dq_, tau - tau_ext_, dt,
        [this](const Vector7& q, const Vector7& dq) { return StopTorque(q, dq); });
  }
  const Vector7& q() const override { return q_; }
  const Vector7& dq() const override { return dq_; }
  const Vector7& external_torque() const override { return tau_ext_; }
  bool in_contact() const override { return false; }
  bool tool_in_contact() const override { return false; }

 private:
  // Torque of the stops at (q, dq): zero inside the limits; past one, a spring that pushes back
  // and a damper that only resists motion further into the stop (it never pulls).
  Vector7 StopTorque(const Vector7& q, const Vector7& dq) const {
    Vector7 t = Vector7::Zero();
    for (int i = 0; i < control::kDof; ++i) {
      if (q[i] > upper_[i]) {
        t[i] = -stop_stiffness_[i] * (q[i] - upper_[i]) - stop_damping_[i] * std::max(dq[i], 0.0);
      } else if (q[i] < lower_[i]) {
        t[i] = stop_stiffness_[i] * (lower_[i] - q[i]) - stop_damping_[i] * std::min(dq[i], 0.0);
      }
    }
    return t;
  }

  const control::RobotModel& model_;
  control::ModelData data_;
  Vector7 q_, dq_ = Vector7::Zero(), tau_ext_ = Vector7::Zero();
  Vector7 stop_stiffness_, stop_damping_, lower_, upper_;
};

class BulletPlant final : public Plant {
 public:
  explicit BulletPlant(const physics::WorldOptions& options) : world_(options) {
    scratch_.reserve(physics::kReservedContacts);  // a step's pairs are fewer than its points
    pairs_.reserve(physics::kReservedContacts);
  }

  void Step(const Vector7& tau, const std::vector<ActiveWrench>& wrenches, double dt) override {
    (void)dt;  // the world steps at the substep it was built with
    world_.SetJointTorques(tau);
    for (const ActiveWrench& w : wrenches)
      world_.AddWrench(w.link_index, w.point, w.force, w.torque);
    world_.Step();
  }
  const Vector7& q() const override { return world_.q(); }
  const Vector7& dq() const override { return world_.dq(); }
  const Vector7& external_torque() const override { return world_.external_torque(); }
  bool in_contact() const override { return !world_.contacts().empty(); }
  bool tool_in_contact() const override { return world_.tool_in_contact(); }
  const std::vector<std::string>& contact_pairs() const override {
    // Written into strings kept from step to step, then compared: `pairs_` changes (and may
    // allocate) only when the touching pairs do.
    std::size_t n = 0;
    for (const physics::Contact& c : world_.contacts()) {
      if (n == scratch_.size()) scratch_.emplace_back();
      std::string& pair = scratch_[n++];
      if (c.on_tool) {
        pair.assign("tool");
      } else {
        pair.assign("link_");
        AppendNumber(pair, c.link_index + 1);
      }
      pair += '/';
      pair += c.other;
    }
    const auto end = scratch_.begin() + static_cast<std::ptrdiff_t>(n);
    std::sort(scratch_.begin(), end);
    const auto last = std::unique(scratch_.begin(), end);
    const std::size_t unique = static_cast<std::size_t>(last - scratch_.begin());
    if (unique != pairs_.size() || !std::equal(pairs_.begin(), pairs_.end(), scratch_.begin())) {
      pairs_.assign(scratch_.begin(), last);
    }
    return pairs_;
  }

 private:
  static void AppendNumber(std::string& text, int value) {
    char digits[12];
    int n = 0;
    do {
      digits[n++] = static_cast<char>('0' + value % 10);
      value /= 10;
    } while (value > 0 && n < 12);
    while (n > 0) text += digits[--n];
  }

  physics::BulletWorld world_;
  mutable std::vector<std::string> scratch_, pairs_;
};

}  // namespace

const std::vector<std::string>& Plant::contact_pairs() const {
  static const std::vector<std::string> kNone;
  return kNone;
}

std::unique_ptr<Plant> MakeIdealPlant(const control::RobotModel& model, const Vector7& q0) {
  return std::make_unique<IdealPlant>(model, q0);
}

std::unique_ptr<Plant> MakeBulletPlant(const Scenario& scenario, const control::RobotModel& model,
                                       double substep) {
  return std::make_unique<BulletPlant>(WorldOptionsOf(scenario, model, substep));
}

}  // namespace hrisim::hri
