// Cross-checks of the robot model: finite differences, energy, Newton-Euler and orocos KDL.
#include "hrisim/control/robot_model.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

#include "kdl_oracle.h"
#include "random_state.h"

namespace hrisim::control {
namespace {

constexpr int kSamples = 100;
const std::string kUrdf = std::string(HRISIM_ASSETS_DIR) + "/lwr4/lwr4.urdf";

double RelativeError(const Eigen::MatrixXd& actual, const Eigen::MatrixXd& expected) {
  return (actual - expected).norm() / std::max(expected.norm(), 1e-12);
}

// Every cross-check runs on both forms of the drives: the geared rotors (the default) and the
// rotors folded into their links.
class RobotModelTest : public ::testing::TestWithParam<DriveModel> {
 protected:
  RobotModelTest()
      : model_(RobotModel::FromUrdfFile(kUrdf).WithDriveModel(GetParam())), random_(model_) {}
  const RobotModel model_;
  ModelData data_;
  testing::RandomState random_;
};

INSTANTIATE_TEST_SUITE_P(DriveModels, RobotModelTest,
                         ::testing::Values(DriveModel::kGeared, DriveModel::kFolded),
                         [](const ::testing::TestParamInfo<DriveModel>& param) {
                           return std::string(DriveModelName(param.param));
                         });

// Orientation difference log(R_a R_b^T) as a world-frame rotation vector.
Eigen::Vector3d RotationVector(const Eigen::Matrix3d& ra, const Eigen::Matrix3d& rb) {
  const Eigen::AngleAxisd aa(ra * rb.transpose());
  return aa.angle() * aa.axis();
}

TEST_P(RobotModelTest, ChainMatchesLwr4Table) {
  // docs/robot_model.md, "The URDF": frame heights at q = 0 and the total moving mass of the CAD
  // set plus the 0.2 kg tool.
  const double heights[kDof] = {0.102, 0.3105, 0.502, 0.7105, 0.902, 1.1005, 1.1785};
  ForwardKinematics(model_, data_, Vector7::Zero());
  for (int i = 0; i < kDof; ++i) {
    EXPECT_NEAR(data_.link_pose_world[i].translation().z(), heights[i], 1e-12) << i;
  }
  EXPECT_NEAR(data_.tip_pose_world.translation().z(), 1.1785 + 0.12, 1e-12);
  EXPECT_NEAR(model_.moving_mass(), 2.3034 * 4 + 1.6006 + 1.4930 + 0.1087 + 0.2, 1e-12);
  EXPECT_EQ(model_.LinkIndex("link_4"), 3);
  EXPECT_EQ(model_.LinkIndex("base_link"), -1);
  EXPECT_THROW(model_.LinkIndex("link_9"), ModelError);
}

TEST_P(RobotModelTest, JacobianMatchesFiniteDifferencesOfForwardKinematics) {
  const double h = 1e-6;
  double worst = 0.0;
  for (int s = 0; s < kSamples; ++s) {
    const Vector7 q = random_.Position();
    const Matrix6x7 jacobian = ComputeTipJacobian(model_, data_, q);
    Matrix6x7 numeric;
    for (int j = 0; j < kDof; ++j) {
      Vector7 qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      ForwardKinematics(model_, data_, qp);
      const Eigen::Isometry3d tp = data_.tip_pose_world;
      ForwardKinematics(model_, data_, qm);
      const Eigen::Isometry3d tm = data_.tip_pose_world;
      numeric.col(j).head<3>() = (tp.translation() - tm.translation()) / (2 * h);
      numeric.col(j).tail<3>() = RotationVector(tp.linear(), tm.linear()) / (2 * h);
    }
    worst = std::max(worst, RelativeError(jacobian, numeric));
  }
  std::printf("largest relative error J vs FD: %.3g\n", worst);
  EXPECT_LT(worst, 1e-6);
}

TEST_P(RobotModelTest, JacobianDotMatchesFiniteDifferencesOfJacobian) {
  const double h = 1e-6;
  double worst = 0.0;
  for (int s = 0; s < kSamples; ++s) {
    const Vector7 q = random_.Position();
    const Vector7 dq = random_.Velocity();
    const Matrix6x7 jacobian_dot = ComputeTipJacobianDot(model_, data_, q, dq);
    const Matrix6x7 jp = ComputeTipJacobian(model_, data_, q + h * dq);
    const Matrix6x7 jm = ComputeTipJacobian(model_, data_, q - h * dq);
    worst = std::max(worst, RelativeError(jacobian_dot, (jp - jm) / (2 * h)));
  }
  std::printf("largest relative error dJ/dt vs FD: %.3g\n", worst);
  EXPECT_LT(worst, 1e-6);
}

TEST_P(RobotModelTest, MassMatrixDerivativeEqualsCPlusCTranspose) {
  const double h = 1e-6;
  double worst = 0.0;
  for (int s = 0; s < kSamples; ++s) {
    const Vector7 q = random_.Position();
    const Vector7 dq = random_.Velocity();
    const Matrix7 c = ComputeCoriolisMatrix(model_, data_, q, dq);
    const Matrix7 bp = ComputeMassMatrix(model_, data_, q + h * dq);
    const Matrix7 bm = ComputeMassMatrix(model_, data_, q - h * dq);
    const Matrix7 b_dot = (bp - bm) / (2 * h);
    worst = std::max(worst, RelativeError(c + c.transpose(), b_dot));
  }
  std::printf("largest relative error dB/dt(FD) vs C + C^T: %.3g\n", worst);
  EXPECT_LT(worst, 1e-6);
}

TEST_P(RobotModelTest, CoriolisTimesVelocityEqualsNewtonEulerBias) {
  double worst = 0.0;
  for (int s = 0; s < kSamples; ++s) {
    const Vector7 q = random_.Position();
    const Vector7 dq = random_.Velocity();
    UpdateModel(model_, data_, q, dq);
    const Vector7 c_dq = data_.coriolis_matrix * dq;
    const Vector7 g = data_.gravity_torque;
    const Vector7 bias = Rnea(model_, data_, q, dq, Vector7::Zero(), true) - g;
    worst = std::max(worst, (c_dq - bias).cwiseAbs().maxCoeff());
    // C dq from the dedicated RNEA call agrees too.
    EXPECT_LT((ComputeCoriolisTorque(model_, data_, q, dq) - c_dq).cwiseAbs().maxCoeff(), 1e-12);
  }
  std::printf("largest |C dq - (RNEA(q, dq, 0) - g)|: %.3g N m\n", worst);
  EXPECT_LT(worst, 1e-12);
}

TEST_P(RobotModelTest, MassMatrixColumnsEqualNewtonEulerAtZeroVelocity) {
  double worst = 0.0;
  for (int s = 0; s < kSamples; ++s) {
    const Vector7 q = random_.Position();
    const Matrix7 b = ComputeMassMatrix(model_, data_, q);
    for (int j = 0; j < kDof; ++j) {
      const Vector7 column = Rnea(model_, data_, q, Vector7::Zero(), Vector7::Unit(j), false);
      worst = std::max(worst, (column - b.col(j)).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst, 1e-12);
}

TEST_P(RobotModelTest, GravityIsGradientOfPotentialEnergy) {
  const double h = 1e-6;
  double worst = 0.0;
  for (int s = 0; s < kSamples; ++s) {
    const Vector7 q = random_.Position();
    const Vector7 g = ComputeGravity(model_, data_, q);
    Vector7 gradient;
    for (int j = 0; j < kDof; ++j) {
      gradient[j] = (PotentialEnergy(model_, data_, q + h * Vector7::Unit(j)) -
                     PotentialEnergy(model_, data_, q - h * Vector7::Unit(j))) /
                    (2 * h);
    }
    worst = std::max(worst, RelativeError(g, gradient));
    EXPECT_LT(
        (Rnea(model_, data_, q, Vector7::Zero(), Vector7::Zero(), true) - g).cwiseAbs().maxCoeff(),
        1e-12);
  }
  std::printf("largest relative error g vs grad U: %.3g\n", worst);
  EXPECT_LT(worst, 1e-6);
}

TEST_P(RobotModelTest, MassMatrixIsSymmetricPositiveDefinite) {
  double smallest = 1e9;
  for (int s = 0; s < kSamples; ++s) {
    const Matrix7 b = ComputeMassMatrix(model_, data_, random_.Position());
    EXPECT_LT((b - b.transpose()).cwiseAbs().maxCoeff(), 1e-15);
    smallest = std::min(smallest, Eigen::SelfAdjointEigenSolver<Matrix7>(b).eigenvalues()[0]);
  }
  std::printf("smallest eigenvalue of B over the samples: %.3g kg m^2\n", smallest);
  EXPECT_GT(smallest, 0.0);
}

TEST_P(RobotModelTest, ArticulatedBodyAccelerationsMatchCompositeRigidBodySolve) {
  // Two independent algorithms: ABA (ForwardDynamics) against B^-1 (tau - RNEA bias) with B from
  // composite rigid bodies, and RNEA at the ABA accelerations gives back tau.
  double worst_solve = 0.0, worst_inverse = 0.0;
  for (int s = 0; s < kSamples; ++s) {
    const Vector7 q = random_.Position();
    const Vector7 dq = random_.Velocity();
    const Vector7 tau = model_.effort_limits().cwiseProduct(Vector7::Random());
    const Vector7 ddq = ForwardDynamics(model_, data_, q, dq, tau);
    const Vector7 bias = Rnea(model_, data_, q, dq, Vector7::Zero(), true);
    const Matrix7 b = ComputeMassMatrix(model_, data_, q);
    const Vector7 expected = b.llt().solve(tau - bias);
    worst_solve = std::max(worst_solve, RelativeError(ddq, expected));
    const Vector7 tau_back = Rnea(model_, data_, q, dq, ddq, true);
    worst_inverse = std::max(worst_inverse, RelativeError(tau_back, tau));
  }
  std::printf("ABA vs CRBA solve: %.3g relative; RNEA(ABA) vs tau: %.3g relative\n", worst_solve,
              worst_inverse);
  // B's condition number here is below 1e4, so double rounding leaves about 1e-12.
  EXPECT_LT(worst_solve, 1e-9);
  EXPECT_LT(worst_inverse, 1e-9);
}

TEST(RobotModelAxes, ForwardKinematicsHandlesAnyAxisDirection) {
  // The coordinate-axis fast path and the Rodrigues path against a product of AngleAxis rotations.
  std::string urdf;
  {
    std::FILE* file = std::fopen(kUrdf.c_str(), "r");
    ASSERT_NE(file, nullptr);
    char buffer[4096];
    std::size_t n;
    while ((n = std::fread(buffer, 1, sizeof buffer, file)) > 0) urdf.append(buffer, n);
    std::fclose(file);
  }
  const std::string from = "<axis xyz=\"0 1 0\"/>";
  const std::size_t at = urdf.find(from);
  ASSERT_NE(at, std::string::npos);
  urdf.replace(at, from.size(), "<axis xyz=\"0.48 0.6 0.64\"/>");  // a unit, skewed axis
  const RobotModel model = RobotModel::FromUrdfString(urdf);
  ModelData data;
  testing::RandomState random(model);
  for (int s = 0; s < kSamples; ++s) {
    const Vector7 q = random.Position();
    ForwardKinematics(model, data, q);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    for (int i = 0; i < kDof; ++i) {
      const Joint& joint = model.joints()[i];
      pose = pose * joint.parent_to_joint * Eigen::AngleAxisd(q[i], joint.axis.normalized());
      EXPECT_LT((data.link_pose_world[i].matrix() - pose.matrix()).norm(), 1e-14);
    }
    pose = pose * model.last_link_to_tip();
    EXPECT_LT((data.tip_pose_world.matrix() - pose.matrix()).norm(), 1e-14);
  }
}

TEST_P(RobotModelTest, FreeFallConservesEnergy) {
  // RK4 at 0.1 ms for 1 s of the model's own forward dynamics with tau = 0.
  Vector7 q = (Vector7() << 0.3, -0.9, 0.4, 1.3, -0.2, -0.95, 0.1).finished();
  Vector7 dq = Vector7::Zero();
  const double dt = 1e-4;
  auto energy = [&](const Vector7& qq, const Vector7& vv) {
    return KineticEnergy(model_, data_, qq, vv) + PotentialEnergy(model_, data_, qq);
  };
  const double e0 = energy(q, dq);
  double scale = 0.0, worst = 0.0;
  const Vector7 zero = Vector7::Zero();
  for (int k = 0; k < 10000; ++k) {
    const Vector7 a1 = ForwardDynamics(model_, data_, q, dq, zero);
    const Vector7 a2 = ForwardDynamics(model_, data_, q + 0.5 * dt * dq, dq + 0.5 * dt * a1, zero);
    const Vector7 a3 = ForwardDynamics(model_, data_, q + 0.5 * dt * (dq + 0.5 * dt * a1),
                                       dq + 0.5 * dt * a2, zero);
    const Vector7 a4 =
        ForwardDynamics(model_, data_, q + dt * (dq + 0.5 * dt * a2), dq + dt * a3, zero);
    q += dt * (dq + dt / 6.0 * (a1 + a2 + a3));
    dq += dt / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4);
    if (k % 100 == 99) {
      const double e = energy(q, dq);
      worst = std::max(worst, std::abs(e - e0));
      scale = std::max(scale, KineticEnergy(model_, data_, q, dq));
    }
  }
  // Relative to the kinetic energy reached (the potential's zero is arbitrary).
  std::printf("free fall: max |E - E0| = %.3g J, max kinetic energy %.3g J\n", worst, scale);
  EXPECT_GT(scale, 1.0);  // it really fell
  EXPECT_LT(worst / scale, 1e-6);
}

// KDL reads the URDF's links only (its own joint inertia would be a diagonal armature term), so
// it checks the bare-link model; the drive term has its own test below.
TEST_P(RobotModelTest, AgreesWithOrocosKdl) {
  testing::KdlOracle kdl(kUrdf, "base_link", "tool_tip");
  ASSERT_EQ(kdl.joint_count(), kDof);
  const RobotModel bare = model_.WithDriveInertiaScale(0.0);
  double worst_b = 0, worst_g = 0, worst_c = 0, worst_j = 0, worst_jd = 0, worst_fk = 0;
  for (int s = 0; s < kSamples; ++s) {
    const Vector7 q = random_.Position();
    const Vector7 dq = random_.Velocity();
    UpdateModel(bare, data_, q, dq);
    Eigen::Vector3d p;
    Eigen::Matrix3d r;
    kdl.ForwardKinematics(q, p, r);
    worst_fk = std::max(worst_fk, (p - data_.tip_pose_world.translation()).norm() +
                                      (r - data_.tip_pose_world.linear()).norm());
    worst_b = std::max(worst_b, (kdl.MassMatrix(q) - data_.mass_matrix).cwiseAbs().maxCoeff());
    worst_g = std::max(worst_g, (kdl.Gravity(q) - data_.gravity_torque).cwiseAbs().maxCoeff());
    worst_c = std::max(worst_c,
                       (kdl.CoriolisTorque(q, dq) - data_.coriolis_torque).cwiseAbs().maxCoeff());
    worst_j = std::max(worst_j, (kdl.Jacobian(q) - data_.tip_jacobian).cwiseAbs().maxCoeff());
    worst_jd =
        std::max(worst_jd, (kdl.JacobianDot(q, dq) - data_.tip_jacobian_dot).cwiseAbs().maxCoeff());
  }
  std::printf("largest |hrisim - KDL|: FK %.3g, J %.3g, dJ %.3g, B %.3g, g %.3g, C dq %.3g\n",
              worst_fk, worst_j, worst_jd, worst_b, worst_g, worst_c);
  EXPECT_LT(worst_fk, 1e-9);
  EXPECT_LT(worst_j, 1e-9);
  EXPECT_LT(worst_jd, 1e-9);
  EXPECT_LT(worst_b, 1e-9);
  EXPECT_LT(worst_g, 1e-9);
  EXPECT_LT(worst_c, 1e-9);
}

// The rotor's angular rate about its own axis per unit rate of each joint, from the link angular
// velocities (a second route to the axis products the dynamics use): rotor i turns at
// z_i . w_(i-1) + N_i dq_i.
Vector7 RotorRate(const RobotModel& model, ModelData& data, const Vector7& q, int i) {
  Vector7 u = Vector7::Zero();
  for (int j = 0; j < kDof; ++j) {
    ForwardKinematicsVelocity(model, data, q, Vector7::Unit(j));
    if (i > 0) u[j] = data.axis_world[i].dot(data.link_angular_velocity[i - 1]);
  }
  u[i] += model.gear_ratios()[i];
  return u;
}

// The default drive model: each rotor, of axial inertia I_a / N^2, on its parent link, so B is the
// bare links' B plus sum_i (I_a / N^2) u_i u_i^T: I_a on the diagonal, and cross terms of at most
// I_a / N (the rotor's gear coupling with the joints below it) and I_a / N^2.
TEST(DriveModels, GearedRotorsAddTheirInertiaOnTheDiagonalAndOnlyIaOverNCouplings) {
  const RobotModel model = RobotModel::FromUrdfFile(kUrdf);
  ASSERT_EQ(model.drive_model(), DriveModel::kGeared);
  const Vector7 drives = model.drive_inertias();
  const Vector7 expected_drives =
      (Vector7() << 2.01, 2.01, 2.01, 1.92, 0.776, 0.391, 0.399).finished();
  EXPECT_LT((drives - expected_drives).norm(), 1e-12);
  EXPECT_EQ(model.gear_ratios(), Vector7::Constant(160.0));
  const Vector7 coulomb = (Vector7() << 11.9, 11.5, 8.98, 8.35, 8.31, 4.72, 6.04).finished();
  const Vector7 viscous = (Vector7() << 14.4, 15.3, 6.55, 11.0, 4.29, 2.26, 1.6).finished();
  EXPECT_LT((model.coulomb_frictions() - coulomb).norm(), 1e-12);
  EXPECT_LT((model.viscous_frictions() - viscous).norm(), 1e-12);
  const RobotModel bare = model.WithDriveInertiaScale(0.0);
  EXPECT_EQ(bare.drive_inertias().norm(), 0.0);
  // Sum of I_a / N over the rotors: a bound on any entry of B - B_bare - diag(I_a).
  double coupling_bound = 0.0;
  for (int i = 0; i < kDof; ++i) coupling_bound += drives[i] / 160.0;
  testing::RandomState random(model);
  ModelData data, bare_data, rate_data;
  double worst = 0.0, largest_cross = 0.0, worst_diagonal = 0.0;
  for (int s = 0; s < kSamples; ++s) {
    const Vector7 q = s == 0 ? Vector7::Zero() : random.Position();
    const Matrix7 b = ComputeMassMatrix(model, data, q);
    const Matrix7 b_bare = ComputeMassMatrix(bare, bare_data, q);
    Matrix7 rotors = Matrix7::Zero();
    for (int i = 0; i < kDof; ++i) {
      const Vector7 u = RotorRate(model, rate_data, q, i);
      rotors += drives[i] / (160.0 * 160.0) * u * u.transpose();
    }
    worst = std::max(worst, RelativeError(b - b_bare, rotors));
    const Matrix7 extra = b - b_bare - Matrix7(drives.asDiagonal());
    largest_cross = std::max(largest_cross, extra.cwiseAbs().maxCoeff());
    worst_diagonal = std::max(worst_diagonal, extra.diagonal().cwiseAbs().maxCoeff());
    if (s == 0) {
      // At q = 0 joints 1, 3, 5 and 7 share the z axis: only I_a1 and the small terms on B(1,1).
      EXPECT_NEAR(b(0, 0) - b_bare(0, 0), drives[0], 2.0 * coupling_bound / 160.0);
      EXPECT_NEAR(b(2, 0) - b_bare(2, 0), drives[2] / 160.0, 1e-12 + coupling_bound / 160.0);
    }
  }
  std::printf(
      "geared: B - B_bare against sum I_r u u^T %.3g relative; largest |B - B_bare - diag(I_a)| "
      "%.4g kg m^2 (%.4g on the diagonal), bound sum I_a / N = %.4g\n",
      worst, largest_cross, worst_diagonal, coupling_bound);
  EXPECT_LT(worst, 1e-12);
  EXPECT_LE(largest_cross, coupling_bound);
  EXPECT_LE(worst_diagonal, coupling_bound / 160.0);
  // Without a gear ratio the rotors are pure armature: exactly diag(I_a).
  std::ifstream file(kUrdf);
  std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  for (std::size_t at; (at = text.find(" gear_ratio=\"160\"")) != std::string::npos;) {
    text.erase(at, 18);
  }
  const RobotModel armature = RobotModel::FromUrdfString(text);
  EXPECT_EQ(armature.gear_ratios().norm(), 0.0);
  const Vector7 q = random.Position();
  EXPECT_LT((ComputeMassMatrix(armature, data, q) - ComputeMassMatrix(bare, bare_data, q) -
             Matrix7(drives.asDiagonal()))
                .cwiseAbs()
                .maxCoeff(),
            1e-14);
}

// The folded form: a rotor of inertia I_k turning with link k about axis z_k adds I_k a_k a_k^T
// to B, with (a_k)_j = z_j . z_k for j <= k (the rotor's angular rate about its axis per unit
// joint rate) and 0 beyond; at q = 0 B(1,1) gains I_a1 + I_a3 + I_a5 + I_a7.
TEST(DriveModels, FoldedRotorsTurnWithTheirLinks) {
  const RobotModel model = RobotModel::FromUrdfFile(kUrdf).WithDriveModel(DriveModel::kFolded);
  const Vector7 drives = model.drive_inertias();
  const RobotModel bare = model.WithDriveInertiaScale(0.0);
  testing::RandomState random(model);
  ModelData data, bare_data;
  double worst = 0.0;
  for (int s = 0; s < kSamples; ++s) {
    const Vector7 q = s == 0 ? Vector7::Zero() : random.Position();
    const Matrix7 b = ComputeMassMatrix(model, data, q);
    const Matrix7 b_bare = ComputeMassMatrix(bare, bare_data, q);
    Matrix7 rotor = Matrix7::Zero();
    for (int k = 0; k < kDof; ++k) {
      Vector7 a = Vector7::Zero();
      for (int j = 0; j <= k; ++j) a[j] = data.axis_world[j].dot(data.axis_world[k]);
      rotor += drives[k] * a * a.transpose();
    }
    worst = std::max(worst, RelativeError(b - b_bare, rotor));
    for (int k = 0; k < kDof; ++k) EXPECT_GE(b(k, k) - b_bare(k, k), drives[k] - 1e-12);
    if (s == 0) {
      EXPECT_NEAR(b(0, 0) - b_bare(0, 0), drives[0] + drives[2] + drives[4] + drives[6], 1e-12);
    }
  }
  std::printf("folded: drive term of B against I_k a_k a_k^T: %.3g relative\n", worst);
  EXPECT_LT(worst, 1e-12);
  // Scaling by 2 doubles the term; the kinematics and masses stay.
  const RobotModel doubled = model.WithDriveInertiaScale(2.0);
  EXPECT_LT((doubled.drive_inertias() - 2.0 * drives).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(doubled.moving_mass(), model.moving_mass());
  EXPECT_THROW(model.WithDriveInertiaScale(-1.0), ModelError);
}

TEST(DriveModels, DriveElementIsValidated) {
  const std::string arm = R"(<robot name="a"><link name="b"/>
    <joint name="j" type="revolute"><parent link="b"/><child link="l"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" velocity="1" effort="1"/>DRIVE</joint>
    <link name="l"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  </robot>)";
  auto with = [&arm](const std::string& drive) {
    std::string text = arm;
    text.replace(text.find("DRIVE"), 5, drive);
    return text;
  };
  // The arm has one joint, so the chain check fails after the drive check: the message tells which.
  auto message = [](const std::string& urdf) {
    try {
      RobotModel::FromUrdfString(urdf, "l");
    } catch (const ModelError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(
      message(with("<drive reflected_inertia='abc'/>")).find("'abc' is not a number in [0, 100]"),
      std::string::npos);
  EXPECT_NE(message(with("<drive reflected_inertia='-1'/>")).find("joint j <drive"),
            std::string::npos);
  EXPECT_NE(message(with("<drive/>")).find("missing"), std::string::npos);
  EXPECT_NE(message(with("<drive reflected_inertia='1' coulomb_friction='-2'/>"))
                .find("joint j <drive coulomb_friction>: '-2' is not a number in [0, 1000] N m"),
            std::string::npos);
  EXPECT_NE(message(with("<drive reflected_inertia='1' gear_ratio='0.5'/>"))
                .find("joint j <drive gear_ratio>: '0.5' is not a number in [1, 10000]"),
            std::string::npos);
  EXPECT_NE(message(with("<drive reflected_inertia='1' gear_ratio='nan'/>")).find("gear_ratio"),
            std::string::npos);
  EXPECT_NE(message(with("<drive reflected_inertia='1'/><drive reflected_inertia='1'/>"))
                .find("more than one"),
            std::string::npos);
  EXPECT_NE(message(with("<drive reflected_inertia='1'/>")).find("7 are required"),
            std::string::npos);
}

TEST_P(RobotModelTest, PointJacobianMatchesFiniteDifferences) {
  const double h = 1e-6;
  const Eigen::Vector3d point(0.02, -0.01, 0.1);
  for (int s = 0; s < 20; ++s) {
    const Vector7 q = random_.Position();
    ForwardKinematics(model_, data_, q);
    const Matrix6x7 jacobian = PointJacobian(model_, data_, 3, point);
    for (int j = 0; j < kDof; ++j) {
      ForwardKinematics(model_, data_, q + h * Vector7::Unit(j));
      const Eigen::Vector3d pp = data_.link_pose_world[3] * point;
      ForwardKinematics(model_, data_, q - h * Vector7::Unit(j));
      const Eigen::Vector3d pm = data_.link_pose_world[3] * point;
      EXPECT_LT(((pp - pm) / (2 * h) - jacobian.col(j).head<3>()).norm(), 1e-8);
    }
  }
}

TEST(RobotModelErrors, BadUrdfsAreRejectedWithTheReason) {
  EXPECT_THROW(RobotModel::FromUrdfFile("/nonexistent.urdf"), ModelError);
  EXPECT_THROW(RobotModel::FromUrdfString("<robot name='x'>"), ModelError);
  const RobotModel model = RobotModel::FromUrdfFile(kUrdf);
  try {
    RobotModel::FromUrdfFile(kUrdf, "no_such_frame");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_frame"), std::string::npos);
  }
  try {  // a tip at link_5 leaves joints 6 and 7 as a moving branch
    RobotModel::FromUrdfFile(kUrdf, "link_5");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("moving branch"), std::string::npos) << e.what();
  }
  const std::string one_joint_arm = R"(<robot name="a"><link name="b"/><link name="l"/>
    <joint name="j" type="revolute"><parent link="b"/><child link="l"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>)";
  try {
    RobotModel::FromUrdfString(one_joint_arm, "l");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("has 1 revolute joints; 7 are required"),
              std::string::npos)
        << e.what();
  }
  const std::string no_limit_arm = R"(<robot name="a"><link name="b"/><link name="l"/>
    <joint name="j" type="continuous"><parent link="b"/><child link="l"/></joint></robot>)";
  EXPECT_THROW(RobotModel::FromUrdfString(no_limit_arm, "l"), ModelError);
}

// The shipped URDF with one attribute replaced (the n-th match of `pattern`, 0 first).
std::string EditedUrdf(const std::string& pattern, const std::string& replacement, int n) {
  std::ifstream in(kUrdf);
  std::stringstream text;
  text << in.rdbuf();
  std::string urdf = text.str();
  std::size_t at = 0;
  for (int i = 0; i <= n; ++i) {
    at = urdf.find(pattern, i == 0 ? 0 : at + 1);
    if (at == std::string::npos) return "";
  }
  return urdf.replace(at, pattern.size(), replacement);
}

std::string ModelMessage(const std::string& urdf) {
  try {
    RobotModel::FromUrdfString(urdf);
  } catch (const ModelError& e) {
    return e.what();
  }
  return "";
}

// Joint loops (urdfdom would leak them, and the walk to the root would not end), a link with two
// parents, and values whose products overflow are refused by name; an axis whose norm overflows is
// still normalised.
TEST(RobotModelErrors, LoopsAndOverflowingValuesAreRefused) {
  const std::string loop =  // link_1 hangs from link_3: link_1, link_2, link_3, link_1, ...
      ModelMessage(EditedUrdf(R"(<parent link="base_link"/>)", R"(<parent link="link_3"/>)", 0));
  EXPECT_NE(loop.find("is its own ancestor (the joints make a loop)"), std::string::npos) << loop;
  EXPECT_EQ(ModelMessage(EditedUrdf(R"(<child link="link_5"/>)", R"(<child link="link_4"/>)", 0)),
            "joint joint_5: link link_4 already hangs from joint joint_4 (a link has one parent "
            "joint)");
  EXPECT_NE(ModelMessage(EditedUrdf(R"(<child link="link_3"/>)", R"(<child link="link_5"/>)", 0))
                .find("link link_5 already hangs from joint"),
            std::string::npos);
  EXPECT_NE(ModelMessage(EditedUrdf(R"(<origin xyz="0 0 0.2)", R"(<origin xyz="1e200 0 0.2)", 0))
                .find("each component must lie within 100 m"),
            std::string::npos)
      << ModelMessage(EditedUrdf(R"(<origin xyz="0 0 0.2)", R"(<origin xyz="1e200 0 0.2)", 0));
  EXPECT_NE(ModelMessage(EditedUrdf(R"(<mass value="2.3034"/>)", R"(<mass value="1e300"/>)", 0))
                .find("link link_1: inertial mass 1e+300 kg must be finite, in [0, 1e+06] kg"),
            std::string::npos);
  const RobotModel huge_axis = RobotModel::FromUrdfString(
      EditedUrdf(R"(<axis xyz="0 0 1"/>)", R"(<axis xyz="0 0 1e200"/>)", 0));
  EXPECT_EQ(huge_axis.joints()[0].axis, Eigen::Vector3d::UnitZ());
  EXPECT_NE(ModelMessage("<robot name='x'><link name='a'>"), "");  // not XML: refused, says so
  EXPECT_EQ(ModelMessage("<robot name='x'><link name='a'>").rfind("not a valid URDF", 0), 0u);
}

TEST(RobotModelErrors, MassErrorScalesDynamicsOnly) {
  const RobotModel model = RobotModel::FromUrdfFile(kUrdf);
  const RobotModel heavier = model.WithMassError(0.1);
  ModelData a, b;
  const Vector7 q = (Vector7() << 0.1, -0.8, 0.2, 1.2, 0.0, -0.9, 0.3).finished();
  ComputeMassMatrix(model, a, q);
  ComputeMassMatrix(heavier, b, q);
  EXPECT_LT((b.mass_matrix - 1.1 * a.mass_matrix).norm(), 1e-12);
  EXPECT_LT((b.tip_pose_world.matrix() - a.tip_pose_world.matrix()).norm(), 1e-15);
  EXPECT_THROW(model.WithMassError(-1.5), ModelError);
}

}  // namespace
}  // namespace hrisim::control
