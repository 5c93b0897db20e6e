// The cost of the ControlLaw interface: the paper's law called through a ControlLaw reference (a
// virtual call the compiler cannot resolve) against the same law called on its final class.
#include <benchmark/benchmark.h>

#include "hrisim/control/controller.h"
#include "hrisim/control/robot_model.h"
#include "null_space_compliance.h"

namespace {

using namespace hrisim::control;

const std::string kUrdfPath = std::string(HRISIM_ASSETS_DIR) + "/lwr4/lwr4.urdf";

struct LawFixture {
  LawFixture() : model(RobotModel::FromUrdfFile(kUrdfPath)) {
    q = (Vector7() << 0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0).finished();
    dq = Vector7::Constant(0.05);
    UpdateModel(model, data, q, dq);
    reference.pose.position = data.tip_pose_world.translation();
    reference.pose.rotation = data.tip_pose_world.linear();
    reference.q = q;
    reference.pose.position += Eigen::Vector3d(0.002, -0.001, 0.0);
    position_error = reference.pose.position - data.tip_pose_world.translation();
    error_quaternion =
        OrientationErrorQuaternion(reference.pose.rotation, data.tip_pose_world.linear());
    options.free_joints = {2, 5};
    options.gains.kgamma = 100.0;
  }
  RobotModel model;
  ModelData data;
  Vector7 q, dq;
  Reference reference;
  ControllerOptions options;
  ControllerOutput out;
  Eigen::Vector3d position_error;
  Eigen::Quaterniond error_quaternion;
};

// One Compute on the final class: the compiler may call it directly.
void BM_PaperLawDirect(benchmark::State& state) {
  LawFixture f;
  NullSpaceComplianceLaw law(f.model, f.options);
  const LawInput input{f.q, f.dq, f.reference, f.data, 0.002, f.position_error, f.error_quaternion};
  for (auto _ : state) {
    law.Compute(input, f.out);
    law.Applied(f.out.tau);
    benchmark::DoNotOptimize(f.out.tau);
  }
}
BENCHMARK(BM_PaperLawDirect);

// The same through ControlLaw&, from a unique_ptr made by the registry.
void BM_PaperLawInterface(benchmark::State& state) {
  LawFixture f;
  const std::unique_ptr<ControlLaw> made =
      ControlLawRegistry().Make("null_space_compliance", f.model, f.options);
  ControlLaw* law = made.get();
  benchmark::DoNotOptimize(law);
  const LawInput input{f.q, f.dq, f.reference, f.data, 0.002, f.position_error, f.error_quaternion};
  for (auto _ : state) {
    law->Compute(input, f.out);
    law->Applied(f.out.tau);
    benchmark::DoNotOptimize(f.out.tau);
  }
}
BENCHMARK(BM_PaperLawInterface);

}  // namespace
