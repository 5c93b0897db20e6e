// The Bullet world against our own model: forward dynamics, gravity compensation, pushes and the
// ground-truth external torque, contacts, joint friction, mesh obstacles and errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "hrisim/control/robot_model.h"
#include "hrisim/physics/bullet_world.h"
#include "random_state.h"

namespace {

using hrisim::control::ModelData;
using hrisim::control::RobotModel;
using hrisim::control::Vector7;
using hrisim::physics::BulletWorld;
using hrisim::physics::ObstacleDesc;
using hrisim::physics::ObstacleShape;
using hrisim::physics::WorldOptions;

const std::string kUrdf = std::string(HRISIM_ASSETS_DIR) + "/lwr4/lwr4.urdf";

Vector7 CaseOneQ() {
  Vector7 q;
  q << 0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0;
  return q;
}

// The identified joint friction (docs/robot_model.md, the URDF's <drive> values).
Vector7 Coulomb() {
  Vector7 v;
  v << 11.9, 11.5, 8.98, 8.35, 8.31, 4.72, 6.04;
  return v;
}
Vector7 Viscous() {
  Vector7 v;
  v << 14.4, 15.3, 6.55, 11.0, 4.29, 2.26, 1.6;
  return v;
}

WorldOptions Options(bool contacts) {
  WorldOptions o;
  o.urdf_path = kUrdf;
  o.initial_q = CaseOneQ();
  o.contacts = contacts;
  o.table = contacts;
  return o;
}

class PhysicsTest : public ::testing::Test {
 protected:
  PhysicsTest() : model_(RobotModel::FromUrdfFile(kUrdf)) {}

  Vector7 Gravity(const Vector7& q) { return hrisim::control::ComputeGravity(model_, data_, q); }

  // Gravity compensation and joint damping D = 50/s * diag(B): explicit damping at 1 ms must stay
  // well below 2 B_ii / dt on the light wrist joints (a plain 3 N m s/rad makes joint 7 unstable).
  Vector7 CompensateAndDamp(const Vector7& q, const Vector7& dq) {
    const RobotModel& model = bare_links_ ? bare_ : model_;
    const Vector7 d = 50.0 * hrisim::control::ComputeMassMatrix(model, data_, q).diagonal();
    return Gravity(q) - d.cwiseProduct(dq);
  }

  // Tool tip in world at q.
  Eigen::Vector3d Tip(const Vector7& q) {
    hrisim::control::ForwardKinematics(model_, data_, q);
    return data_.tip_pose_world.translation();
  }

  // A box (or the given obstacle) resting on the table whose top lies `gap` below the tool tip.
  ObstacleDesc BoxUnderTip(double gap) {
    const Eigen::Vector3d tip = Tip(CaseOneQ());
    const double top = tip.z() - gap;
    ObstacleDesc box;
    box.name = "box";
    box.shape = ObstacleShape::kBox;
    box.size = Eigen::Vector3d(0.1, 0.1, top);
    box.position = Eigen::Vector3d(tip.x(), tip.y(), top / 2);
    return box;
  }

  // Gravity compensation plus joint damping, and a downward push at the tool tip, for `steps`.
  void PushDown(BulletWorld& world, const Eigen::Vector3d& force, int steps) {
    const Eigen::Vector3d tip_in_link7 = model_.last_link_to_tip().translation();
    for (int k = 0; k < steps; ++k) {
      world.SetJointTorques(CompensateAndDamp(world.q(), world.dq()));
      world.AddWrench(6, tip_in_link7, force, Eigen::Vector3d::Zero());
      world.Step();
    }
  }

  RobotModel model_;
  // The bare links (drive_inertia_scale 0): the contact test settles in a short run on them.
  RobotModel bare_ = model_.WithDriveInertiaScale(0.0);
  bool bare_links_ = false;
  ModelData data_;
};

TEST_F(PhysicsTest, LinkPosesMatchTheModel) {
  WorldOptions o = Options(true);
  o.initial_q << 0.3, -0.7, 0.5, 1.1, -0.4, -0.8, 0.9;
  BulletWorld world(o);
  hrisim::control::ForwardKinematics(model_, data_, o.initial_q);
  for (int i = 0; i < hrisim::control::kDof; ++i) {
    const Eigen::Isometry3d pose = world.LinkPose(i);
    EXPECT_LT((pose.translation() - data_.link_pose_world[i].translation()).norm(), 1e-12) << i;
    EXPECT_LT((pose.linear() - data_.link_pose_world[i].linear()).norm(), 1e-12) << i;
  }
}

// Bullet's featherstone step is semi-implicit Euler: dq1 = dq0 + dt * ddq(q0, dq0, tau), so
// (dq1 - dq0) / dt is the plant's acceleration at the start state, to compare with ours.
TEST_F(PhysicsTest, ModelAndPlantAgree) {
  hrisim::testing::RandomState random(model_);
  const Vector7 effort = model_.effort_limits();
  double worst = 0.0;
  for (int n = 0; n < 60; ++n) {
    WorldOptions o = Options(false);
    o.initial_q = random.Position();
    o.initial_dq = random.Velocity(0.5);
    o.step_dt = 1e-3;
    const Vector7 tau = random.Uniform(0.3).cwiseProduct(effort);
    BulletWorld world(o);
    world.SetJointTorques(tau);
    world.Step();
    const Vector7 plant = (world.dq() - o.initial_dq) / o.step_dt;
    const Vector7 ours =
        hrisim::control::ForwardDynamics(model_, data_, o.initial_q, o.initial_dq, tau);
    const double error = (plant - ours).norm() / std::max(ours.norm(), 1.0);
    worst = std::max(worst, error);
  }
  // The residual is floating-point round-off of two different O(n) algorithms (Bullet's
  // articulated-body algorithm against our CRBA + Cholesky) and of the (dq1 - dq0) difference.
  std::printf("largest relative acceleration error, model vs plant: %.3e\n", worst);
  EXPECT_LT(worst, 1e-5);
}

// The plant's joint-space inertia, drive inertia included, measured the way one would on the real
// arm: at rest, with gravity compensated and contacts off, a unit torque on joint k accelerates the
// joints by column k of B^-1 (no Coriolis term at rest). Bullet's step is semi-implicit Euler, so
// dq after one step over dt is that acceleration times dt. Both drive models: the geared one (the
// default, Bullet's folded tree driven by the torque that gives it the geared acceleration) and
// the folded one (Bullet's tree alone).
TEST_F(PhysicsTest, JointSpaceInertiaWithDrivesMatchesTheModel) {
  ASSERT_GT(model_.drive_inertias().minCoeff(), 0.1);  // the model carries the drives
  const RobotModel bare = model_.WithDriveInertiaScale(0.0);
  ModelData bare_data;
  for (const hrisim::control::DriveModel form :
       {hrisim::control::DriveModel::kGeared, hrisim::control::DriveModel::kFolded}) {
    const RobotModel model = model_.WithDriveModel(form);
    hrisim::testing::RandomState random(model, 7);
    double worst = 0.0, drive_share = 0.0;
    for (int n = 0; n < 20; ++n) {
      const Vector7 q = random.Position();
      hrisim::control::Matrix7 inverse;
      for (int k = 0; k < hrisim::control::kDof; ++k) {
        WorldOptions o = Options(false);
        o.drive_model = form;
        o.initial_q = q;
        o.step_dt = 1e-3;
        BulletWorld world(o);
        world.SetJointTorques(Gravity(q) + Vector7::Unit(k));
        world.Step();
        inverse.col(k) = world.dq() / o.step_dt;
      }
      const hrisim::control::Matrix7 measured = inverse.inverse();
      const hrisim::control::Matrix7& b = hrisim::control::ComputeMassMatrix(model, data_, q);
      worst = std::max(worst, (measured - b).norm() / b.norm());
      const hrisim::control::Matrix7& b_bare =
          hrisim::control::ComputeMassMatrix(bare, bare_data, q);
      drive_share = std::max(drive_share, (b - b_bare).norm() / b.norm());
    }
    std::printf(
        "%s drives: Bullet's joint-space inertia vs the model's, 20 configurations: %.3e "
        "relative (the drives are up to %.0f %% of B)\n",
        hrisim::control::DriveModelName(form), worst, 100.0 * drive_share);
    EXPECT_LT(worst, 1e-9);
  }
}

// The hard stops: torque driving a joint into its limit leaves it at the limit (a few mrad past
// it at most), and it comes off the stop when the torque reverses.
TEST_F(PhysicsTest, JointLimitsStopTheJoint) {
  WorldOptions o = Options(false);
  const double upper = model_.joints()[6].limits.upper;
  o.initial_q[6] = upper - 0.3;
  BulletWorld world(o);
  double worst = -1.0;
  for (int k = 0; k < 3000; ++k) {
    Vector7 tau = CompensateAndDamp(world.q(), world.dq());
    tau[6] = 20.0;  // joint 7 towards its upper limit, far above what damping resists
    world.SetJointTorques(tau);
    world.Step();
    worst = std::max(worst, world.q()[6] - upper);
  }
  std::printf(
      "joint 7 pushed with 20 N m into its stop: %.4f rad past the limit at most, at rest "
      "%.4f rad past it\n",
      worst, world.q()[6] - upper);
  EXPECT_GT(world.q()[6], upper - 0.01);  // it reached the stop
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(std::abs(world.dq()[6]), 0.01);
  for (int k = 0; k < 500; ++k) {
    Vector7 tau = CompensateAndDamp(world.q(), world.dq());
    tau[6] = -2.0;
    world.SetJointTorques(tau);
    world.Step();
  }
  EXPECT_LT(world.q()[6], upper - 0.05);  // it came off the stop
  // Without stops the same torque runs through the limit.
  o.joint_limits = false;
  BulletWorld free_world(o);
  for (int k = 0; k < 3000; ++k) {
    Vector7 tau = CompensateAndDamp(free_world.q(), free_world.dq());
    tau[6] = 20.0;
    free_world.SetJointTorques(tau);
    free_world.Step();
  }
  EXPECT_GT(free_world.q()[6], upper + 0.5);
}

TEST_F(PhysicsTest, GravityCompensationHoldsStill) {
  for (const bool table : {false, true}) {
    BulletWorld world(Options(table));
    const Vector7 q0 = world.q();
    for (int k = 0; k < 10000; ++k) {
      world.SetJointTorques(Gravity(world.q()));
      world.Step();
      ASSERT_TRUE(world.contacts().empty()) << "unexpected contact at step " << k;
    }
    EXPECT_NEAR(world.time(), 10.0, 1e-9);
    const double drift = (world.q() - q0).cwiseAbs().maxCoeff();
    std::printf("gravity compensation drift over 10 s (table %s): %.3e rad\n", table ? "on" : "off",
                drift);
    EXPECT_LT(drift, 1e-5);
  }
}

TEST_F(PhysicsTest, PushWrenchGivesExternalTorqueAndMotion) {
  BulletWorld world(Options(false));
  const Vector7 q0 = world.q();
  const int link = 3;
  const Eigen::Vector3d point(0.0, 0.05, 0.1), force(10.0, -5.0, 30.0), torque(0.5, 1.0, -0.3);
  const Eigen::Vector3d p0 = world.LinkPose(link) * point;

  // A twin world takes the same step without the wrench.
  BulletWorld twin(Options(false));
  world.SetJointTorques(Gravity(q0));
  world.AddWrench(link, point, force, torque);
  world.Step();
  twin.SetJointTorques(Gravity(q0));
  twin.Step();
  const Vector7 tau_ext = world.external_torque();
  // tau_ext = -J^T [F; T], computed here without a Jacobian, by virtual work on the model's
  // forward kinematics: joint i's share is F . dp/dq_i + T . w_i, the point's velocity and the
  // link's angular velocity per unit speed of joint i, from central differences (h = 1e-6 rad:
  // truncation about 1e-12, rounding about 1e-10 of the 33 N force's torques).
  Vector7 virtual_work;
  const double h = 1e-6;
  for (int i = 0; i < 7; ++i) {
    Vector7 plus = q0, minus = q0;
    plus[i] += h;
    minus[i] -= h;
    hrisim::control::ForwardKinematics(model_, data_, plus);
    const Eigen::Isometry3d pose_plus = data_.link_pose_world[link];
    hrisim::control::ForwardKinematics(model_, data_, minus);
    const Eigen::Isometry3d pose_minus = data_.link_pose_world[link];
    const Eigen::Vector3d velocity = (pose_plus * point - pose_minus * point) / (2.0 * h);
    const Eigen::AngleAxisd turn(pose_plus.linear() * pose_minus.linear().transpose());
    const Eigen::Vector3d angular = turn.angle() * turn.axis() / (2.0 * h);
    virtual_work[i] = force.dot(velocity) + torque.dot(angular);
  }
  std::printf("tau_ext of the wrench: |tau_ext + virtual work| = %.2e of %.2f N m\n",
              (tau_ext + virtual_work).norm(), virtual_work.norm());
  EXPECT_LT((tau_ext + virtual_work).norm(), 1e-7 * virtual_work.norm());
  EXPECT_GT(virtual_work.norm(), 1.0);  // a wrench that loads the joints
  // And Bullet's response to the wrench agrees: from rest under gravity compensation, one step of
  // semi-implicit Euler changes dq by dt B^-1 (-tau_ext) against the twin's step.
  hrisim::control::ComputeMassMatrix(model_, data_, q0);
  const Vector7 response = data_.mass_matrix * (world.dq() - twin.dq()) / Options(false).step_dt;
  std::printf("Bullet's response: |B ddq + tau_ext| = %.2e of %.2f N m\n",
              (response + tau_ext).norm(), tau_ext.norm());
  EXPECT_LT((response + tau_ext).norm(), 1e-8 * tau_ext.norm());

  // Wrenches last one step only.
  world.SetJointTorques(Gravity(world.q()));
  world.Step();
  EXPECT_LT(world.external_torque().norm(), 1e-15);

  for (int k = 0; k < 100; ++k) {
    world.SetJointTorques(Gravity(world.q()));
    world.AddWrench(link, point, force, Eigen::Vector3d::Zero());
    world.Step();
  }
  const Eigen::Vector3d moved = world.LinkPose(link) * point - p0;
  EXPECT_GT(moved.dot(force), 0.5 * moved.norm() * force.norm());  // within 60 degrees
  EXPECT_GT(moved.norm(), 1e-4);
}

TEST_F(PhysicsTest, ToolPressedOnABoxFeelsTheContactForce) {
  WorldOptions o = Options(true);
  o.obstacles.push_back(BoxUnderTip(0.005));
  // On the bare links: with the drives the damped arm creeps for many seconds before it rests.
  o.drive_inertia_scale = 0.0;
  bare_links_ = true;
  BulletWorld world(o);
  const Eigen::Vector3d push(0.0, 0.0, -20.0);
  PushDown(world, push, 2000);
  EXPECT_TRUE(world.tool_in_contact());
  // Average over the last 200 steps at rest.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  const int steps = 200;
  const Eigen::Vector3d tip_in_link7 = model_.last_link_to_tip().translation();
  for (int k = 0; k < steps; ++k) {
    world.SetJointTorques(CompensateAndDamp(world.q(), world.dq()));
    world.AddWrench(6, tip_in_link7, push, Eigen::Vector3d::Zero());
    world.Step();
    ASSERT_TRUE(world.tool_in_contact());
    ASSERT_FALSE(world.contacts().empty());
    for (const auto& c : world.contacts()) {
      EXPECT_EQ(c.other, "box");
      EXPECT_EQ(c.link_index, 6);
      EXPECT_TRUE(c.on_tool);
      EXPECT_GT(c.normal_world.z(), 0.99);
      sum += c.force_world;
    }
  }
  const Eigen::Vector3d mean = sum / steps;
  std::printf("contact force at rest (%.4f, %.4f, %.4f) N against a push of 20 N, speed %.2e\n",
              mean.x(), mean.y(), mean.z(), world.dq().norm());
  EXPECT_LT(world.dq().norm(), 1e-3);
  // At rest the contact impulse per step equals the push impulse; what is left is the solver's
  // convergence error (50 warm-started PGS iterations) and its position correction; measured
  // below 0.01 %, checked at 1 %.
  EXPECT_LT((mean + push).norm(), 0.01 * push.norm());
  // ... so the external torque of push and contact nearly cancels.
  EXPECT_LT(world.external_torque().norm(), 0.05 * 20.0);
}

TEST_F(PhysicsTest, JointFrictionHoldsBelowCoulombAndSlipsAbove) {
  for (const bool contacts : {true, false}) {
    for (const double factor : {0.5, 1.5}) {
      WorldOptions o = Options(contacts);
      o.joint_friction = true;
      o.coulomb_friction = Coulomb();
      o.viscous_friction = Viscous();
      BulletWorld world(o);
      const Vector7 q0 = world.q();
      const int joint = 3;
      Vector7 extra = Vector7::Zero();
      extra[joint] = factor * o.coulomb_friction[joint];
      for (int k = 0; k < 300; ++k) {
        world.SetJointTorques(Gravity(world.q()) + extra);
        world.Step();
      }
      const double moved = world.q()[joint] - q0[joint];
      std::printf("friction (contacts %d): %.1f x Coulomb moves joint 4 by %.3e rad in 0.3 s\n",
                  contacts, factor, moved);
      if (factor < 1.0) {
        EXPECT_LT((world.q() - q0).cwiseAbs().maxCoeff(), 1e-5);
      } else {
        EXPECT_GT(moved, 1e-2);
      }
    }
  }
}

TEST_F(PhysicsTest, MeshObstacleLoadsAndCollides) {
  // A cone of radius 0.05 and height `height` with its base at the file's origin.
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "hrisim_physics_test";
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "cone.obj";
  const Eigen::Vector3d tip = Tip(CaseOneQ());
  const double height = tip.z() - 0.005;
  {
    std::ofstream out(file);
    const int n = 24;
    for (int i = 0; i < n; ++i) {
      const double a = 2 * std::numbers::pi * i / n;
      out << "v " << 0.05 * std::cos(a) << " " << 0.05 * std::sin(a) << " 0\n";
    }
    out << "v 0 0 " << height << "\nv 0 0 0\n";
    for (int i = 0; i < n; ++i) {
      out << "f " << i + 1 << " " << (i + 1) % n + 1 << " " << n + 1 << "\n";
      out << "f " << (i + 1) % n + 1 << " " << i + 1 << " " << n + 2 << "\n";
    }
  }
  WorldOptions o = Options(true);
  ObstacleDesc cone;
  cone.name = "cone";
  cone.shape = ObstacleShape::kMesh;
  cone.mesh_file = file.string();
  cone.position = Eigen::Vector3d(tip.x(), tip.y(), 0.0);
  o.obstacles.push_back(cone);
  BulletWorld world(o);
  PushDown(world, Eigen::Vector3d(0, 0, -20.0), 1500);
  bool touched = false;
  for (const auto& c : world.contacts()) touched |= c.other == "cone" && c.on_tool;
  EXPECT_TRUE(touched);
  EXPECT_TRUE(world.tool_in_contact());

  o.obstacles[0].mesh_file = (dir / "missing.obj").string();
  try {
    BulletWorld bad(o);
    FAIL() << "a missing mesh must throw";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("missing.obj"), std::string::npos) << what;
    EXPECT_NE(what.find("cone"), std::string::npos) << what;
  }
  std::filesystem::remove_all(dir);
}

// The test robot whose tool is a block of 0.04 x 0.04 x 0.12 m given as a package:// mesh
// (tests/assets/package_robot): the world finds the mesh, and the tool pressed on a box touches it
// with the block's square end: contact points on the tool's end face, out to its corners, beyond
// the shipped stick's 15 mm radius.
TEST_F(PhysicsTest, APackageMeshColliderLoadsAndTouchesWithItsOwnShape) {
  WorldOptions o = Options(true);
  o.urdf_path = std::string(HRISIM_TESTS_DIR) + "/assets/package_robot/urdf/lwr4_block_tool.urdf";
  o.obstacles.push_back(BoxUnderTip(0.005));
  o.drive_inertia_scale = 0.0;
  bare_links_ = true;
  BulletWorld world(o);  // a mesh path the world did not find would throw here, naming it
  PushDown(world, Eigen::Vector3d(0.0, 0.0, -20.0), 2000);
  ASSERT_TRUE(world.tool_in_contact());
  double widest = 0.0;
  for (const auto& c : world.contacts()) {
    EXPECT_EQ(c.other, "box");
    EXPECT_TRUE(c.on_tool);
    const Eigen::Vector3d p = world.LinkPose(6).inverse() * c.point_world;  // tool frame
    EXPECT_NEAR(p.z(), 0.12, 0.003) << p.transpose();                       // on the end face
    EXPECT_LE(p.head<2>().cwiseAbs().maxCoeff(), 0.02 + 0.002) << p.transpose();
    widest = std::max(widest, p.head<2>().norm());
  }
  std::printf("block tool: %zu contact points, the farthest %.4f m from the tool's axis\n",
              world.contacts().size(), widest);
  EXPECT_GT(widest, 0.015 + 0.003);
}

TEST_F(PhysicsTest, BadInputsThrow) {
  WorldOptions o = Options(true);
  o.urdf_path = "/nonexistent/robot.urdf";
  try {
    BulletWorld bad(o);
    FAIL() << "a missing URDF must throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.urdf"), std::string::npos);
  }
  o = Options(true);
  ObstacleDesc box;
  box.name = "flat";
  box.size = Eigen::Vector3d(0.1, 0.0, 0.1);
  o.obstacles.push_back(box);
  EXPECT_THROW(BulletWorld{o}, std::runtime_error);
  BulletWorld world(Options(false));
  EXPECT_THROW(
      world.AddWrench(7, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()),
      std::invalid_argument);
}

}  // namespace
