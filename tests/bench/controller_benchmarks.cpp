// Benchmarks of one controller tick and of the ideal plant's substep.
#include <benchmark/benchmark.h>

#include <limits>

#include "hrisim/control/controller.h"
#include "hrisim/control/joint_trajectory.h"
#include "hrisim/control/online_reference.h"
#include "hrisim/control/robot_model.h"

namespace {

using namespace hrisim::control;

const std::string kUrdf = std::string(HRISIM_ASSETS_DIR) + "/lwr4/lwr4.urdf";
const Vector7 kStartPosture = (Vector7() << 0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0).finished();

// The benchmarks' motion: the tool 0.3 m along +y from the start posture over 10 s.
PoseTrajectory BenchmarkMotion(const RobotModel& model) {
  ModelData data;
  ForwardKinematics(model, data, kStartPosture);
  PoseTrajectory trajectory(data.tip_pose_world.translation(),
                            Eigen::Quaterniond(data.tip_pose_world.linear()));
  trajectory.SetPositionMotion(data.tip_pose_world.translation() + Eigen::Vector3d(0, 0.3, 0), 0.0,
                               0.15, 10.0);
  return trajectory;
}

// Model update plus the control law `law` with the paper's 5 task rows, at states along a
// tracking run.
void ControllerStep(benchmark::State& state, const char* law) {
  const RobotModel model = RobotModel::FromUrdfFile(kUrdf);
  const Vector7 q0 = kStartPosture;
  const PoseTrajectory trajectory = BenchmarkMotion(model);
  const JointTrajectory joints = JointTrajectory::Generate(model, {}, trajectory, q0, 10.0);
  ControllerOptions options;
  options.law = law;
  options.free_joints = {2, 5};
  options.gains.kgamma = 100.0;  // what the eigenvalue test picks with the drive inertias
  // The states below jump along the run, so the observer sees nonsense and the torques saturate:
  // limits that never trip keep the reflex checks in the measured step without the stop taking
  // over.
  const double never = std::numeric_limits<double>::infinity();
  options.reflexes.position_margin = -never;
  options.reflexes.velocity_ratio = never;
  options.reflexes.task_position_error = never;
  options.reflexes.task_orientation_error = never;
  options.reflexes.saturation_time = never;
  Controller controller(model, options);
  controller.Reset(q0, Vector7::Zero());
  std::vector<Reference> references(64);
  std::vector<Vector7> qs(64), dqs(64);
  for (int i = 0; i < 64; ++i) {
    const double t = 0.15 * i;
    references[i].pose = trajectory.Evaluate(t);
    joints.Evaluate(t, references[i].q, references[i].dq, references[i].ddq);
    qs[i] = references[i].q + Vector7::Constant(1e-3);
    dqs[i] = references[i].dq;
  }
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(controller.Update(qs[i], dqs[i], references[i]));
    i = (i + 1) & 63;
  }
  if (controller.reflex()) state.SkipWithError("a reflex tripped: the stop was measured");
}

// The paper's law (null_space_compliance), through the ControlLaw interface.
void BM_ControllerStep(benchmark::State& state) { ControllerStep(state, "null_space_compliance"); }
// The offline joint trajectory: CLIK over a 10 s motion of 0.3 m, RK4 at 1 ms (10,000 steps,
// four CLIK right-hand sides each), on the paper's 5 task rows.
void BM_JointTrajectoryGenerate(benchmark::State& state) {
  const RobotModel model = RobotModel::FromUrdfFile(kUrdf);
  const PoseTrajectory trajectory = BenchmarkMotion(model);
  const TaskSelection task;  // the paper's rows: x, y and the orientation
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        JointTrajectory::Generate(model, task, trajectory, kStartPosture, 10.0));
  }
}
BENCHMARK(BM_JointTrajectoryGenerate)->Unit(benchmark::kMillisecond);

BENCHMARK(BM_ControllerStep);
void BM_CartesianImpedanceStep(benchmark::State& state) {
  ControllerStep(state, "cartesian_impedance");
}
BENCHMARK(BM_CartesianImpedanceStep);
void BM_JointImpedanceStep(benchmark::State& state) { ControllerStep(state, "joint_impedance"); }
BENCHMARK(BM_JointImpedanceStep);

// One step of the online reference generator while it moves towards a target that jumps between
// the corners of a 0.2 m square every 0.3 s, turning the tool by 45 degrees and back.
void BM_OnlineReferenceStep(benchmark::State& state) {
  hrisim::control::PoseReference start;
  start.position = Eigen::Vector3d(0.5, -0.1, 0.3);
  hrisim::control::OnlineReference reference(start);
  const Eigen::Vector3d corners[4] = {{0.2, 0, 0}, {0.2, 0.2, 0}, {0, 0.2, 0}, {0, 0, 0}};
  const Eigen::Quaterniond turns[2] = {
      Eigen::Quaterniond::Identity(),
      Eigen::Quaterniond(Eigen::AngleAxisd(0.785, Eigen::Vector3d::UnitZ()))};
  long k = 0;
  double t = 0.0;
  for (auto _ : state) {
    if (k % 150 == 0) {
      reference.SetTarget(start.position + corners[(k / 150) % 4], turns[(k / 150) % 2]);
    }
    t += 0.002;
    benchmark::DoNotOptimize(reference.Step(t, 0.002));
    ++k;
  }
}
BENCHMARK(BM_OnlineReferenceStep);

// A teleoperation tick's control work: the online reference step, the online CLIK step for q_d
// and the controller (full 6-D task, the free joint 3) along a square of targets, the state on
// the reference.
void BM_TeleopControllerStep(benchmark::State& state) {
  const RobotModel model = RobotModel::FromUrdfFile(kUrdf);
  ModelData data;
  const Vector7 q0 = (Vector7() << 0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0).finished();
  ForwardKinematics(model, data, q0);
  PoseReference start;
  start.position = data.tip_pose_world.translation();
  start.rotation = data.tip_pose_world.linear();
  OnlineReference reference(start);
  OnlineClik clik(model, q0);
  ControllerOptions options;
  options.task.position = {true, true, true};
  options.free_joints = {2};
  options.gains.kgamma = 100.0;
  Controller controller(model, options);
  controller.Reset(q0, Vector7::Zero());
  const Eigen::Vector3d corners[4] = {
      {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.1, 0}, {-0.1, -0.1, 0}};
  const Eigen::Quaterniond q(start.rotation);
  long k = 0;
  double t = 0.0;
  for (auto _ : state) {
    if (k % 1250 == 0) reference.SetTarget(start.position + corners[(k / 1250) % 4], q);
    t += 0.002;
    Reference r;
    r.pose = reference.Step(t, 0.002);
    clik.Step(r.pose, 0.002);
    r.q = clik.q();
    r.dq = clik.dq();
    r.ddq = clik.ddq();
    benchmark::DoNotOptimize(controller.Update(clik.q(), clik.dq(), r));
    ++k;
  }
}
BENCHMARK(BM_TeleopControllerStep);

// One RK4 substep of the ideal plant (four forward-dynamics evaluations).
void BM_IdealPlantSubstep(benchmark::State& state) {
  const RobotModel model = RobotModel::FromUrdfFile(kUrdf);
  ModelData data;
  Vector7 q = (Vector7() << 0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0).finished();
  Vector7 dq = Vector7::Constant(0.1);
  for (auto _ : state) {
    IntegrateRk4(model, data, q, dq, Vector7::Zero(), 1e-6);
    benchmark::DoNotOptimize(q);
  }
}
BENCHMARK(BM_IdealPlantSubstep);

}  // namespace
