#include "model_command.h"

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "arguments.h"
#include "hrisim/control/robot_model.h"
#include "hrisim/hri/scenarios/scenario.h"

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
  cmd->add_flag("--json", options.json, "print JSON instead of a table");
  return cmd;
}

int RunModelCommand(const ModelOptions& options) {
  try {
    const control::RobotModel model =
        control::RobotModel::FromUrdfFile(hri::ResolveAssetPath(options.urdf));
    const Vector7 q = ParseJointVector("--q", options.q);
    const Vector7 dq = ParseJointVector("--dq", options.dq);
    CheckWithin("--q", q, model.lower_limits(), model.upper_limits(), model, "rad");
    CheckWithin("--dq", dq, -model.velocity_limits(), model.velocity_limits(), model, "rad/s");

    control::ModelData data;
    control::UpdateModel(model, data, q, dq);
    const Eigen::Vector3d position = data.tip_pose_world.translation();
    const Eigen::Quaterniond quaternion(data.tip_pose_world.linear());
    const Eigen::Vector4d wxyz(quaternion.w(), quaternion.x(), quaternion.y(), quaternion.z());

    if (options.json) {
      nlohmann::json out;
      out["q"] = Values(q);
      out["dq"] = Values(dq);
      out["tool_position"] = Values(position);
      out["tool_quaternion"] = Values(wxyz);
      out["jacobian"] = Rows(data.tip_jacobian);
      out["mass_matrix"] = Rows(data.mass_matrix);
      out["coriolis_matrix"] = Rows(data.coriolis_matrix);
      out["gravity"] = Values(data.gravity_torque);
      std::cout << out.dump(2) << "\n";
    } else {
      std::cout << "hrisim model: " << model.tip_frame_name() << " of " << options.urdf
                << " (world frame, SI units)\n";
      PrintMatrix(std::cout, "q (rad)", q.transpose());
      PrintMatrix(std::cout, "dq (rad/s)", dq.transpose());
      PrintMatrix(std::cout, "tool_position (m)", position.transpose());
      PrintMatrix(std::cout, "tool_quaternion (w, x, y, z)", wxyz.transpose());
      PrintMatrix(std::cout, "jacobian (rows vx vy vz wx wy wz)", data.tip_jacobian);
      PrintMatrix(std::cout, "mass_matrix (kg m^2)", data.mass_matrix);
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
  }
}

}  // namespace hrisim::app
