#include "model_command.h"

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "arguments.h"
#include "hrisim/control/robot_model.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/physics/bullet_world.h"

namespace hrisim::app {
namespace {

using control::Vector7;

Vector7 ParseJointVector(const std::string& name, const std::string& text) {
  const std::vector<double> values = ParseNumberList(name, text, control::kDof);
  return Eigen::Map<const Vector7>(values.data());
}

void CheckWithin(const std::string& name, const Vector7& values, const Vector7& lower,
                 const Vector7& upper, const control::RobotModel& model, const char* unit) {
  for (int i = 0; i < control::kDof; ++i) {
    if (values[i] < lower[i] || values[i] > upper[i]) {
      std::ostringstream msg;
      msg << name << "[" << i + 1 << "] = " << values[i] << " " << unit << " is outside "
          << model.joints()[i].name << "'s limits [" << lower[i] << ", " << upper[i] << "] "
          << unit;
      throw ArgumentError(msg.str());
    }
  }
}

template <typename Matrix>
nlohmann::json Rows(const Matrix& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

template <typename Vector>
nlohmann::json Values(const Vector& v) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) out.push_back(v[i]);
  return out;
}

template <typename Matrix>
void PrintMatrix(std::ostream& out, const char* title, const Matrix& m) {
  out << title << "\n";
  char buffer[32];
  for (int r = 0; r < m.rows(); ++r) {
    out << "  ";
    for (int c = 0; c < m.cols(); ++c) {
      std::snprintf(buffer, sizeof buffer, "%12.6f", m(r, c));
      out << buffer;
    }
    out << "\n";
  }
}

// The joint-space inertia of the Bullet plant at rest at q, measured as on the real arm: contacts
// off, gravity compensated, a unit torque on joint k accelerates the joints by column k of B^-1
// (no Coriolis term at rest); Bullet's step is semi-implicit Euler, so dq after one step of dt is
// that acceleration times dt.
control::Matrix7 MeasurePlantInertia(const std::string& urdf_path, control::DriveModel drive_model,
                                     const control::RobotModel& model, const Vector7& q) {
  physics::WorldOptions o;
  o.urdf_path = urdf_path;
  o.drive_model = drive_model;
  o.initial_q = q;
  o.contacts = false;
  o.table = false;
  o.joint_limits = false;
  o.step_dt = 1e-3;
  control::ModelData data;
  const Vector7 gravity = control::ComputeGravity(model, data, q);
  control::Matrix7 inverse;
  for (int k = 0; k < control::kDof; ++k) {
    physics::BulletWorld world(o);
    world.SetJointTorques(gravity + Vector7::Unit(k));
    world.Step();
    inverse.col(k) = world.dq() / o.step_dt;
  }
  const control::Matrix7 measured = inverse.inverse();
  return 0.5 * (measured + measured.transpose());
}

}  // namespace

CLI::App* AddModelCommand(CLI::App& app, ModelOptions& options) {
  CLI::App* cmd = app.add_subcommand(
      "model", "Print the robot model (pose, Jacobian, B, C, g) at one configuration");
  cmd->add_option("--q", options.q, "joint positions, rad")
      ->capture_default_str()
      ->type_name("Q1,...,Q7");
  cmd->add_option("--dq", options.dq, "joint velocities, rad/s")
      ->capture_default_str()
      ->type_name("DQ1,...,DQ7");
  cmd->add_option("--urdf", options.urdf, "robot URDF (relative to the assets folder)")
      ->capture_default_str()
      ->type_name("FILE");
  cmd->add_option("--drive-model", options.drive_model,
                  "how the drives' rotors enter B: geared (on the parent link, N times faster) or "
                  "folded (into their own links)")
      ->capture_default_str()
      ->check(CLI::IsMember({"geared", "folded"}));
  cmd->add_option("--plant", options.plant,
                  "where mass_matrix comes from: the model, or measured from the Bullet plant "
                  "(unit torques at rest, contacts off)")
      ->capture_default_str()
      ->check(CLI::IsMember({"model", "bullet"}));
  cmd->add_flag("--json", options.json, "print JSON instead of a table");
  return cmd;
}

int RunModelCommand(const ModelOptions& options) {
  try {
    const control::DriveModel drive_model = options.drive_model == "folded"
                                                ? control::DriveModel::kFolded
                                                : control::DriveModel::kGeared;
    const std::string urdf_path = hri::ResolveAssetPath(options.urdf);
    const control::RobotModel model =
        control::RobotModel::FromUrdfFile(urdf_path).WithDriveModel(drive_model);
    const Vector7 q = ParseJointVector("--q", options.q);
    const Vector7 dq = ParseJointVector("--dq", options.dq);
    CheckWithin("--q", q, model.lower_limits(), model.upper_limits(), model, "rad");
    CheckWithin("--dq", dq, -model.velocity_limits(), model.velocity_limits(), model, "rad/s");

    control::ModelData data;
    control::UpdateModel(model, data, q, dq);
    const bool bullet = options.plant == "bullet";
    const control::Matrix7 model_mass_matrix = data.mass_matrix;
    if (bullet) data.mass_matrix = MeasurePlantInertia(urdf_path, drive_model, model, q);
    const Eigen::Vector3d position = data.tip_pose_world.translation();
    const Eigen::Quaterniond quaternion(data.tip_pose_world.linear());
    const Eigen::Vector4d wxyz(quaternion.w(), quaternion.x(), quaternion.y(), quaternion.z());

    if (options.json) {
      nlohmann::json out;
      out["drive_model"] = control::DriveModelName(drive_model);
      out["plant"] = options.plant;
      out["q"] = Values(q);
      out["dq"] = Values(dq);
      out["tool_position"] = Values(position);
      out["tool_quaternion"] = Values(wxyz);
      out["jacobian"] = Rows(data.tip_jacobian);
      out["mass_matrix"] = Rows(data.mass_matrix);
      if (bullet) out["model_mass_matrix"] = Rows(model_mass_matrix);
      out["coriolis_matrix"] = Rows(data.coriolis_matrix);
      out["gravity"] = Values(data.gravity_torque);
      std::cout << out.dump(2) << "\n";
    } else {
      std::cout << "hrisim model: " << model.tip_frame_name() << " of " << options.urdf
                << " (world frame, SI units), " << control::DriveModelName(drive_model) << " drives"
                << (bullet ? ", mass_matrix measured from the Bullet plant" : "") << "\n";
      PrintMatrix(std::cout, "q (rad)", q.transpose());
      PrintMatrix(std::cout, "dq (rad/s)", dq.transpose());
      PrintMatrix(std::cout, "tool_position (m)", position.transpose());
      PrintMatrix(std::cout, "tool_quaternion (w, x, y, z)", wxyz.transpose());
      PrintMatrix(std::cout, "jacobian (rows vx vy vz wx wy wz)", data.tip_jacobian);
      PrintMatrix(std::cout, "mass_matrix (kg m^2)", data.mass_matrix);
      if (bullet) PrintMatrix(std::cout, "model_mass_matrix (kg m^2)", model_mass_matrix);
      PrintMatrix(std::cout, "coriolis_matrix (N m s)", data.coriolis_matrix);
      PrintMatrix(std::cout, "gravity (N m)", data.gravity_torque.transpose());
    }
    return 0;
  } catch (const ArgumentError& e) {
    std::cerr << "hrisim model: " << e.what() << "\n";
    return 2;
  } catch (const control::ModelError& e) {
    std::cerr << "hrisim model: --urdf: " << e.what() << "\n";
    return 2;
  } catch (const std::runtime_error& e) {
    std::cerr << "hrisim model: --plant bullet: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace hrisim::app
