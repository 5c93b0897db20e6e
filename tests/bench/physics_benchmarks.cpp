// Benchmarks of the Bullet world.
// Run: build/bin/hrisim_benchmarks --benchmark_filter=Physics
#include <benchmark/benchmark.h>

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

}  // namespace
