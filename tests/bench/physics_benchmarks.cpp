// Benchmarks of the Bullet world.
// Run: build/bin/hrisim_benchmarks --benchmark_filter=Physics
#include <benchmark/benchmark.h>

#include <algorithm>
#include <string>

#include "hrisim/control/robot_model.h"
#include "hrisim/physics/bullet_world.h"

namespace {

using hrisim::control::Vector7;

// One 1 ms step of the case-1 scene (table, box and cylinder, arm under gravity compensation);
// argument 0: the geared drives (the default), 1: the folded ones.
void BM_PhysicsStep(benchmark::State& state) {
  hrisim::physics::WorldOptions o;
  o.drive_model = state.range(0) == 0 ? hrisim::control::DriveModel::kGeared
                                      : hrisim::control::DriveModel::kFolded;
  o.urdf_path = std::string(HRISIM_ASSETS_DIR) + "/lwr4/lwr4.urdf";
  o.initial_q << 0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0;
  hrisim::physics::ObstacleDesc box;
  box.name = "middle";
  box.shape = hrisim::physics::ObstacleShape::kBox;
  box.size = Eigen::Vector3d(0.08, 0.08, 0.16);
  box.position = Eigen::Vector3d(0.5, 0.0, 0.08);
  hrisim::physics::ObstacleDesc cylinder;
  cylinder.name = "cylinder";
  cylinder.shape = hrisim::physics::ObstacleShape::kCylinder;
  cylinder.radius = 0.04;
  cylinder.length = 0.2;
  cylinder.position = Eigen::Vector3d(0.5, 0.25, 0.1);
  o.obstacles = {box, cylinder};
  hrisim::physics::BulletWorld world(o);
  hrisim::control::ModelData data;
  for (auto _ : state) {
    world.SetJointTorques(hrisim::control::ComputeGravity(world.model(), data, world.q()));
    world.Step();
    benchmark::DoNotOptimize(world.q());
  }
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PhysicsStep)->ArgName("folded")->Arg(0)->Arg(1);

// One 1 ms step against the scene's size: `obstacles` boxes on the table out of the arm's reach
// (broadphase entries that never touch) and `contacts` 6 cm boxes about the centres of mass of
// links 4, 5, ... (a pair in contact every step), the arm held at its posture by a joint PD on
// gravity compensation. Counter: the contact points a step reported, on average.
void BM_PhysicsStepScene(benchmark::State& state) {
  const int obstacles = static_cast<int>(state.range(0));
  const int contacts = static_cast<int>(state.range(1));
  hrisim::physics::WorldOptions o;
  o.urdf_path = std::string(HRISIM_ASSETS_DIR) + "/lwr4/lwr4.urdf";
  o.initial_q << 0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0;
  for (int i = 0; i < obstacles; ++i) {
    hrisim::physics::ObstacleDesc box;
    box.name = "far_" + std::to_string(i);
    box.shape = hrisim::physics::ObstacleShape::kBox;
    box.size = Eigen::Vector3d(0.05, 0.05, 0.05);
    box.position = Eigen::Vector3d(-0.35 + 0.03 * (i % 6), -0.75 + 0.05 * (i / 6), 0.025);
    o.obstacles.push_back(box);
  }
  {
    const hrisim::control::RobotModel model =
        hrisim::control::RobotModel::FromUrdfFile(o.urdf_path);
    hrisim::control::ModelData data;
    hrisim::control::ForwardKinematics(model, data, o.initial_q);
    for (int i = 0; i < contacts; ++i) {
      hrisim::physics::ObstacleDesc box;
      box.name = "touching_" + std::to_string(i);
      box.shape = hrisim::physics::ObstacleShape::kBox;
      box.size = Eigen::Vector3d(0.06, 0.06, 0.06);
      // about the centre of mass of link 4 (then 5, ...), inside its collider
      box.position = data.link_pose_world[3 + i] * model.joints()[3 + i].link_inertia.com;
      o.obstacles.push_back(box);
    }
  }
  hrisim::physics::BulletWorld world(o);
  hrisim::control::ModelData data;
  const Vector7 q0 = o.initial_q;
  long points = 0;
  for (auto _ : state) {
    const Vector7 hold = 200.0 * (q0 - world.q()) - 20.0 * world.dq();
    world.SetJointTorques(hrisim::control::ComputeGravity(world.model(), data, world.q()) + hold);
    world.Step();
    points += static_cast<long>(world.contacts().size());
    benchmark::DoNotOptimize(world.q());
  }
  state.counters["contact_points"] =
      static_cast<double>(points) / static_cast<double>(std::max<long>(1, state.iterations()));
}
BENCHMARK(BM_PhysicsStepScene)
    ->ArgNames({"obstacles", "contacts"})
    ->Args({0, 0})
    ->Args({3, 0})
    ->Args({10, 0})
    ->Args({30, 0})
    ->Args({0, 1})
    ->Args({30, 1});

}  // namespace
