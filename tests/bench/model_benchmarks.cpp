// Benchmarks of the robot model, with the same quantities from orocos KDL in the same binary.
// Run: build/bin/hrisim_benchmarks --benchmark_repetitions=5
// --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <vector>

#include "../support/random_state.h"
#include "hrisim/control/robot_model.h"
#include "kdl_oracle.h"

namespace {

using hrisim::control::ModelData;
using hrisim::control::RobotModel;
using hrisim::control::Vector7;

const std::string kUrdf = std::string(HRISIM_ASSETS_DIR) + "/lwr4/lwr4.urdf";

struct States {
  States() : model(RobotModel::FromUrdfFile(kUrdf)) {
    hrisim::testing::RandomState random(model);
    for (int i = 0; i < 64; ++i) {
      q.push_back(random.Position());
      dq.push_back(random.Velocity());
    }
  }
  RobotModel model;
  std::vector<Vector7> q, dq;
};

const States& Shared() {
  static const States states;
  return states;
}

hrisim::testing::KdlOracle& Kdl() {
  static hrisim::testing::KdlOracle kdl(kUrdf, "base_link", "tool_tip");
  return kdl;
}

template <typename Fn>
void Loop(benchmark::State& state, Fn&& fn) {
  const States& s = Shared();
  std::size_t i = 0;
  for (auto _ : state) {
    fn(s.model, s.q[i], s.dq[i]);
    i = (i + 1) & 63;
  }
}

void BM_ForwardKinematics(benchmark::State& state) {
  ModelData data;
  Loop(state, [&](const RobotModel& m, const Vector7& q, const Vector7&) {
    hrisim::control::ForwardKinematics(m, data, q);
    benchmark::DoNotOptimize(data.tip_pose_world);
  });
}
void BM_Jacobian(benchmark::State& state) {
  ModelData data;
  Loop(state, [&](const RobotModel& m, const Vector7& q, const Vector7&) {
    benchmark::DoNotOptimize(hrisim::control::ComputeTipJacobian(m, data, q));
  });
}
void BM_JacobianDot(benchmark::State& state) {
  ModelData data;
  Loop(state, [&](const RobotModel& m, const Vector7& q, const Vector7& dq) {
    benchmark::DoNotOptimize(hrisim::control::ComputeTipJacobianDot(m, data, q, dq));
  });
}
void BM_MassMatrix(benchmark::State& state) {
  ModelData data;
  Loop(state, [&](const RobotModel& m, const Vector7& q, const Vector7&) {
    benchmark::DoNotOptimize(hrisim::control::ComputeMassMatrix(m, data, q));
  });
}
void BM_CoriolisMatrix(benchmark::State& state) {
  ModelData data;
  Loop(state, [&](const RobotModel& m, const Vector7& q, const Vector7& dq) {
    benchmark::DoNotOptimize(hrisim::control::ComputeCoriolisMatrix(m, data, q, dq));
  });
}
void BM_CoriolisTorque(benchmark::State& state) {
  ModelData data;
  Loop(state, [&](const RobotModel& m, const Vector7& q, const Vector7& dq) {
    benchmark::DoNotOptimize(hrisim::control::ComputeCoriolisTorque(m, data, q, dq));
  });
}
void BM_Gravity(benchmark::State& state) {
  ModelData data;
  Loop(state, [&](const RobotModel& m, const Vector7& q, const Vector7&) {
    benchmark::DoNotOptimize(hrisim::control::ComputeGravity(m, data, q));
  });
}
void BM_ModelUpdate(benchmark::State& state) {
  ModelData data;
  Loop(state, [&](const RobotModel& m, const Vector7& q, const Vector7& dq) {
    hrisim::control::UpdateModel(m, data, q, dq);
    benchmark::DoNotOptimize(data);
  });
}

// orocos KDL on the same URDF and the same states.
// Joint accelerations by the articulated-body algorithm (what the ideal plant calls 4x per RK4
// step) and, for comparison, by B^-1 (tau - RNEA bias) with B from composite rigid bodies.
void BM_ForwardDynamics(benchmark::State& state) {
  ModelData data;
  const Vector7 tau = Vector7::Constant(1.0);
  Loop(state, [&](const RobotModel& m, const Vector7& q, const Vector7& dq) {
    benchmark::DoNotOptimize(hrisim::control::ForwardDynamics(m, data, q, dq, tau));
  });
}
void BM_ForwardDynamicsCrba(benchmark::State& state) {
  ModelData data;
  const Vector7 tau = Vector7::Constant(1.0);
  Loop(state, [&](const RobotModel& m, const Vector7& q, const Vector7& dq) {
    const Vector7 bias = hrisim::control::Rnea(m, data, q, dq, Vector7::Zero(), true);
    hrisim::control::ComputeMassMatrix(m, data, q);
    benchmark::DoNotOptimize(Vector7(data.mass_matrix.llt().solve(tau - bias)));
  });
}

void BM_Kdl_ForwardKinematics(benchmark::State& state) {
  Eigen::Vector3d p;
  Eigen::Matrix3d r;
  Loop(state, [&](const RobotModel&, const Vector7& q, const Vector7&) {
    Kdl().ForwardKinematics(q, p, r);
    benchmark::DoNotOptimize(p);
  });
}
void BM_Kdl_Jacobian(benchmark::State& state) {
  Loop(state, [&](const RobotModel&, const Vector7& q, const Vector7&) {
    benchmark::DoNotOptimize(Kdl().Jacobian(q));
  });
}
void BM_Kdl_JacobianDot(benchmark::State& state) {
  Loop(state, [&](const RobotModel&, const Vector7& q, const Vector7& dq) {
    benchmark::DoNotOptimize(Kdl().JacobianDot(q, dq));
  });
}
void BM_Kdl_MassMatrix(benchmark::State& state) {
  Loop(state, [&](const RobotModel&, const Vector7& q, const Vector7&) {
    benchmark::DoNotOptimize(Kdl().MassMatrix(q));
  });
}
void BM_Kdl_CoriolisTorque(benchmark::State& state) {
  Loop(state, [&](const RobotModel&, const Vector7& q, const Vector7& dq) {
    benchmark::DoNotOptimize(Kdl().CoriolisTorque(q, dq));
  });
}
void BM_Kdl_Gravity(benchmark::State& state) {
  Loop(state, [&](const RobotModel&, const Vector7& q, const Vector7&) {
    benchmark::DoNotOptimize(Kdl().Gravity(q));
  });
}

BENCHMARK(BM_ForwardKinematics);
BENCHMARK(BM_Kdl_ForwardKinematics);
BENCHMARK(BM_Jacobian);
BENCHMARK(BM_Kdl_Jacobian);
BENCHMARK(BM_JacobianDot);
BENCHMARK(BM_Kdl_JacobianDot);
BENCHMARK(BM_MassMatrix);
BENCHMARK(BM_Kdl_MassMatrix);
BENCHMARK(BM_CoriolisMatrix);
BENCHMARK(BM_CoriolisTorque);
BENCHMARK(BM_Kdl_CoriolisTorque);
BENCHMARK(BM_Gravity);
BENCHMARK(BM_Kdl_Gravity);
BENCHMARK(BM_ModelUpdate);
BENCHMARK(BM_ForwardDynamics);
BENCHMARK(BM_ForwardDynamicsCrba);

}  // namespace
