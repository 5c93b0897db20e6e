// The control-law interface and the two baselines: each law checked against a second route
// (the equilibrium the law's own equations predict, the null-space projector's defining identity,
// the energy of a passive loop), the supervision every law gets, and no heap allocation per tick.
#include "hrisim/control/control_law.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <string>

#include "hrisim/control/controller.h"
#include "hrisim/control/robot_model.h"

namespace {

// Heap allocations made while counting is on (this binary's own operator new).
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};

}  // namespace

void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

using hrisim::control::ControlLaw;
using hrisim::control::ControlLawRegistry;
using hrisim::control::Controller;
using hrisim::control::ControllerOptions;
using hrisim::control::ControllerOutput;
using hrisim::control::LawInput;
using hrisim::control::Matrix6x7;
using hrisim::control::Matrix7;
using hrisim::control::ModelData;
using hrisim::control::Reference;
using hrisim::control::RobotModel;
using hrisim::control::Vector6;
using hrisim::control::Vector7;

const std::string kUrdf = std::string(HRISIM_ASSETS_DIR) + "/lwr4/lwr4.urdf";
// Case 1's start posture (tool near (0.55, -0.3, 0.13)).
const Vector7 kQ0 =
    (Vector7() << -0.18100, -0.96429, -0.53841, 1.31714, 0.51620, -0.98822, 1.60179).finished();

class ControlLawTest : public ::testing::Test {
 protected:
  ControlLawTest() : model_(RobotModel::FromUrdfFile(kUrdf)) {}

  // A reference that holds the pose and joints of q.
  Reference HoldAt(const Vector7& q) {
    ForwardKinematics(model_, data_, q);
    Reference reference;
    reference.pose.position = data_.tip_pose_world.translation();
    reference.pose.rotation = data_.tip_pose_world.linear();
    reference.q = q;
    return reference;
  }

  // Runs `controller` on the model's own dynamics (RK4, 2 substeps) for `duration` s with a
  // constant reference and the joint torque `applied` (N m) of a person on the arm; returns the
  // final state.
  void RunLoop(Controller& controller, const Reference& reference, const Vector7& applied,
               double duration, Vector7& q, Vector7& dq) {
    ModelData plant;
    controller.Reset(q, dq);
    const double dt = controller.options().period;
    for (int k = 0; k < static_cast<int>(duration / dt); ++k) {
      const Vector7 tau = controller.Update(q, dq, reference).tau;
      for (int s = 0; s < 2; ++s) {
        hrisim::control::IntegrateRk4(model_, plant, q, dq, tau + applied, dt / 2);
      }
    }
  }

  ControllerOptions Options(const std::string& law) {
    ControllerOptions options;
    options.law = law;
    options.reflexes.enabled = false;
    options.guard.enabled = false;
    return options;
  }

  RobotModel model_;
  ModelData data_;
};

TEST_F(ControlLawTest, RegistryKnowsTheBuiltinsAndNamesThemOnAnUnknownLaw) {
  const ControlLawRegistry registry;
  ASSERT_EQ(registry.names().size(), 3u);
  EXPECT_EQ(registry.names()[0], "null_space_compliance");
  for (const std::string& name : registry.names()) {
    EXPECT_EQ(registry.Make(name, model_, ControllerOptions{})->name(), name);
  }
  try {
    registry.Make("pid", model_, ControllerOptions{});
    FAIL() << "no error for an unknown law";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "controller.type: unknown law 'pid'; known: null_space_compliance "
                 "cartesian_impedance joint_impedance");
  }
  ControllerOptions bad = Options("joint_impedance");
  bad.joint.stiffness[2] = -1.0;
  EXPECT_THROW(Controller(model_, bad), std::invalid_argument);
  bad = Options("cartesian_impedance");
  bad.cartesian.rotational_damping = std::nan("");
  EXPECT_THROW(Controller(model_, bad), std::invalid_argument);
}

// At rest, J B^-1 (J^T K e + N^T tau_0 + J^T F) = 0 and J B^-1 N^T = 0 give K e = -F on the task
// rows exactly, whatever the null-space spring does: the tool yields F / K to a force at the tip.
TEST_F(ControlLawTest, CartesianImpedanceYieldsForceOverStiffnessAtTheTip) {
  ControllerOptions options = Options("cartesian_impedance");
  options.cartesian.stiffness = Eigen::Vector3d(2000.0, 1000.0, 1500.0);
  options.cartesian.damping = Eigen::Vector3d(300.0, 200.0, 250.0);
  options.cartesian.rotational_stiffness = 50.0;
  options.cartesian.rotational_damping = 5.0;
  options.cartesian.null_stiffness = 5.0;
  options.cartesian.null_damping = 6.0;
  Controller controller(model_, options);
  const Reference reference = HoldAt(kQ0);
  ComputeTipJacobian(model_, data_, kQ0);
  const Eigen::Vector3d force(6.0, -4.0, 0.0);  // N, world; z is not a task row here
  Vector6 wrench;
  wrench << force, Eigen::Vector3d::Zero();
  // The force acts at the tip as it moves: its joint torque J(q)^T F at every stage.
  Vector7 q = kQ0, dq = Vector7::Zero();
  ModelData plant;
  controller.Reset(q, dq);
  for (int k = 0; k < 10000; ++k) {  // 20 s
    const Vector7 tau = controller.Update(q, dq, reference).tau;
    for (int s = 0; s < 2; ++s) {
      hrisim::control::IntegrateRk4(
          model_, plant, q, dq, tau, 0.001, [this, &wrench](const Vector7& qs, const Vector7&) {
            ModelData d;
            return Vector7(ComputeTipJacobian(model_, d, qs).transpose() * wrench);
          });
    }
  }
  EXPECT_LT(dq.norm(), 1e-4);
  ForwardKinematics(model_, data_, q);
  const Eigen::Vector3d displacement = data_.tip_pose_world.translation() - reference.pose.position;
  // 6 N / 2000 N/m = 3 mm along x, -4 N / 1000 N/m = -4 mm along y; 1 % for the settling left.
  EXPECT_NEAR(displacement.x(), force.x() / 2000.0, 0.01 * 3e-3);
  EXPECT_NEAR(displacement.y(), force.y() / 1000.0, 0.01 * 4e-3);
  EXPECT_LT(controller.output().orientation_error, 1e-6);  // no torque at the tip: no rotation
}

// The null-space torque moves no task row: with K = D = 0 the law's torque less C dq + g is
// N^T tau_0, and J B^-1 N^T tau_0 = 0 (the projector's defining identity, a second route).
TEST_F(ControlLawTest, CartesianImpedanceNullSpaceTorqueAcceleratesNoTaskRow) {
  ControllerOptions options = Options("cartesian_impedance");
  options.cartesian.stiffness.setZero();
  options.cartesian.damping.setZero();
  options.cartesian.rotational_stiffness = options.cartesian.rotational_damping = 0.0;
  options.cartesian.null_stiffness = 40.0;
  options.cartesian.null_damping = 3.0;
  Controller controller(model_, options);
  std::srand(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector7 q = kQ0 + 0.3 * Vector7::Random(), dq = Vector7::Random();
    Reference reference = HoldAt(kQ0);
    reference.q = kQ0 + 0.4 * Vector7::Random();
    const Vector7 tau = controller.Update(q, dq, reference).tau;
    ModelData d;
    UpdateModel(model_, d, q, dq);
    const Vector7 null_torque = tau - d.coriolis_torque - d.gravity_torque;
    ASSERT_GT(null_torque.norm(), 1.0);
    const Matrix6x7 j = d.tip_jacobian;
    const Vector6 task_acceleration = j * d.mass_matrix.llt().solve(null_torque);
    // Rows x, y, rx, ry, rz are the task; z is free and may move.
    for (int row : {0, 1, 3, 4, 5}) {
      EXPECT_LT(std::abs(task_acceleration[row]), 1e-10 * null_torque.norm()) << row;
    }
    EXPECT_GT(std::abs(task_acceleration[2]), 1e-6);  // the free row is not projected out
  }
}

// At rest under a constant joint torque tau_p, K (q_d - q) + tau_p = 0: q - q_d = tau_p / K.
TEST_F(ControlLawTest, JointImpedanceYieldsTorqueOverStiffness) {
  ControllerOptions options = Options("joint_impedance");
  options.joint.stiffness << 500, 500, 200, 200, 50, 50, 20;
  options.joint.damping << 60, 60, 25, 25, 6, 6, 2;
  Controller controller(model_, options);
  const Vector7 applied = (Vector7() << 2.0, -3.0, 1.0, 2.0, 0.5, -0.3, 0.2).finished();
  Vector7 q = kQ0, dq = Vector7::Zero();
  RunLoop(controller, HoldAt(kQ0), applied, 10.0, q, dq);
  const Vector7 expected = applied.cwiseQuotient(options.joint.stiffness);
  EXPECT_LT(dq.norm(), 1e-5);
  EXPECT_LT((q - kQ0 - expected).norm(), 1e-3 * expected.norm());
}

// With gravity compensated and a fixed q_d, the loop is passive: the kinetic energy plus the
// spring's falls; D dissipates it (up to the hold of the torque over each control period).
TEST_F(ControlLawTest, JointImpedanceLoopLosesEnergy) {
  ControllerOptions options = Options("joint_impedance");
  options.joint.stiffness << 300, 300, 150, 150, 40, 40, 15;
  options.joint.damping << 30, 30, 15, 15, 4, 4, 1.5;
  Controller controller(model_, options);
  const Reference reference = HoldAt(kQ0);
  Vector7 q = kQ0 + 0.1 * Vector7::Ones(), dq = Vector7::Zero();
  ModelData plant;
  controller.Reset(q, dq);
  const auto energy = [&](const Vector7& qs, const Vector7& dqs) {
    const Vector7 e = qs - kQ0;
    return hrisim::control::KineticEnergy(model_, plant, qs, dqs) +
           0.5 * e.dot(options.joint.stiffness.cwiseProduct(e));
  };
  const double e0 = energy(q, dq);
  double previous = e0, largest_rise = 0.0;
  for (int k = 0; k < 2500; ++k) {  // 5 s
    const Vector7 tau = controller.Update(q, dq, reference).tau;
    hrisim::control::IntegrateRk4(model_, plant, q, dq, tau, 0.002);
    const double now = energy(q, dq);
    largest_rise = std::max(largest_rise, now - previous);
    previous = now;
  }
  EXPECT_LT(largest_rise, 1e-4 * e0);  // the zero-order hold of g(q) and C dq over 2 ms
  EXPECT_LT(previous, 0.01 * e0);
}

// A law of the caller's own, registered by name, gets the same supervision as the built-ins.
class ConstantLaw final : public ControlLaw {
 public:
  explicit ConstantLaw(Vector7 tau, const char* fault = nullptr) : tau_(tau), fault_(fault) {}
  std::string_view name() const noexcept override { return "constant"; }
  void Reset(const Vector7&, const Vector7&) noexcept override {}
  void Compute(const LawInput&, ControllerOutput& out) noexcept override { out.tau = tau_; }
  const char* fault() const noexcept override { return fault_; }

 private:
  Vector7 tau_;
  const char* fault_;
};

TEST_F(ControlLawTest, EveryLawIsClampedAndStoppedByTheSameReflexes) {
  ControllerOptions options;
  options.law = "constant";
  ControlLawRegistry registry;
  registry.Add("constant", [](const RobotModel&, const ControllerOptions&) {
    return std::make_unique<ConstantLaw>(Vector7::Constant(1e4));
  });
  Controller controller(model_, options, registry.Make("constant", model_, options));
  const Reference reference = HoldAt(kQ0);
  const ControllerOutput& first = controller.Update(kQ0, Vector7::Zero(), reference);
  EXPECT_TRUE(first.saturated);
  EXPECT_EQ(first.tau, model_.effort_limits());
  for (int k = 0; k < 40 && !controller.reflex(); ++k) {
    controller.Update(kQ0, Vector7::Zero(), reference);
  }
  ASSERT_TRUE(controller.reflex().has_value());
  EXPECT_EQ(controller.reflex()->name, "torque_saturation");
  EXPECT_NEAR(controller.reflex()->value, 0.052, 1e-9);  // 26 ticks of 2 ms > 50 ms
  EXPECT_TRUE(controller.output().safe_mode);

  Controller nan_law(model_, options,
                     std::make_unique<ConstantLaw>(Vector7::Constant(std::nan(""))));
  nan_law.Update(kQ0, Vector7::Zero(), reference);
  ASSERT_TRUE(nan_law.reflex().has_value());
  EXPECT_EQ(nan_law.reflex()->name, "non_finite");
  EXPECT_TRUE(nan_law.output().tau.allFinite());

  Controller faulty(model_, options,
                    std::make_unique<ConstantLaw>(Vector7::Zero(), "controller_timeout"));
  faulty.Update(kQ0, Vector7::Zero(), reference);
  ASSERT_TRUE(faulty.reflex().has_value());
  EXPECT_EQ(faulty.reflex()->name, "controller_timeout");
  // The stop law holds the arm: gravity compensation at rest.
  ModelData d;
  EXPECT_LT((faulty.output().tau - ComputeGravity(model_, d, kQ0)).norm(), 1e-9);
}

TEST_F(ControlLawTest, NoLawAllocatesPerTick) {
  for (const char* law : hrisim::control::kBuiltinControlLaws) {
    ControllerOptions options;
    options.law = law;
    Controller controller(model_, options);
    Reference reference = HoldAt(kQ0);
    Vector7 q = kQ0, dq = Vector7::Zero();
    controller.Reset(q, dq);
    controller.Update(q, dq, reference);  // warm-up
    g_allocations = 0;
    g_counting = true;
    for (int k = 0; k < 500; ++k) {
      q[3] = kQ0[3] + 0.01 * std::sin(0.01 * k);
      dq[3] = 0.1 * std::cos(0.01 * k);
      reference.q[1] = kQ0[1] + 0.01 * std::sin(0.02 * k);
      controller.Update(q, dq, reference);
    }
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << law;
    EXPECT_FALSE(controller.reflex().has_value()) << law;
  }
}

}  // namespace

namespace {

// A reflex that trips on a non-finite measurement and then sees the arm at rest holds the posture
// it then measures, not the one before the fault.
TEST_F(ControlLawTest, AStopAfterANonFiniteMeasurementHoldsWhereTheArmIs) {
  Controller controller(model_, ControllerOptions{});
  const Reference reference = HoldAt(kQ0);
  Vector7 bad = kQ0;
  bad[2] = std::nan("");
  controller.Update(bad, Vector7::Zero(), reference);
  ASSERT_TRUE(controller.reflex().has_value());
  EXPECT_EQ(controller.reflex()->name, "non_finite");
  EXPECT_EQ(controller.output().tau, Vector7::Zero());
  const Vector7 tau = controller.Update(kQ0, Vector7::Zero(), reference).tau;
  ModelData d;
  EXPECT_LT((tau - ComputeGravity(model_, d, kQ0)).norm(), 1e-9);
}

}  // namespace
