// `hrisim model` end to end: the JSON contract, its values against the model library (and
// against computations that do not share its algorithms), the table, and exit code 2 with a
// message for bad arguments.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "hrisim/control/robot_model.h"
#include "run_command.h"

namespace {

using hrisim::control::Matrix7;
using hrisim::control::ModelData;
using hrisim::control::RobotModel;
using hrisim::control::Vector7;
using hrisim::testing::CommandResult;
using hrisim::testing::RunHrisim;

const RobotModel& Model() {
  static const RobotModel model =
      RobotModel::FromUrdfFile(std::string(HRISIM_ASSETS_DIR) + "/lwr4/lwr4.urdf");
  return model;
}

Eigen::MatrixXd Matrix(const nlohmann::json& rows) {
  Eigen::MatrixXd m(rows.size(), rows[0].size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (std::size_t c = 0; c < rows[r].size(); ++c) m(r, c) = rows[r][c].get<double>();
  }
  return m;
}

Eigen::VectorXd Vector(const nlohmann::json& values) {
  Eigen::VectorXd v(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) v[i] = values[i].get<double>();
  return v;
}

TEST(ModelCommand, JsonHasEveryContractKeyWithTheRightShapes) {
  const CommandResult r =
      RunHrisim("model --q 0.1,-0.8,0.2,1.2,0,-0.9,0.3 --dq 0.1,0.2,0,0,0,0,0.1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto json = nlohmann::json::parse(r.output);
  EXPECT_EQ(json["q"].size(), 7u);
  EXPECT_DOUBLE_EQ(json["q"][3].get<double>(), 1.2);
  EXPECT_EQ(json["dq"].size(), 7u);
  EXPECT_EQ(json["tool_position"].size(), 3u);
  ASSERT_EQ(json["tool_quaternion"].size(), 4u);
  double norm = 0;
  for (const auto& v : json["tool_quaternion"]) norm += v.get<double>() * v.get<double>();
  EXPECT_NEAR(norm, 1.0, 1e-12);
  EXPECT_EQ(json["jacobian"].size(), 6u);
  EXPECT_EQ(json["jacobian"][0].size(), 7u);
  EXPECT_EQ(json["mass_matrix"].size(), 7u);
  EXPECT_EQ(json["coriolis_matrix"].size(), 7u);
  EXPECT_EQ(json["gravity"].size(), 7u);
}

// The printed values at one configuration: equal to the model library's at the same q and dq
// (JSON numbers round-trip doubles, so to the last bit but for the library's own rounding), and
// checked against what does not share its algorithms: B against recursive Newton-Euler (its
// columns are the torques of unit accelerations), symmetric and positive definite; g against
// finite differences of the potential energy; C dq against Newton-Euler's Coriolis torque, and
// dB/dt = C + C^T; the Jacobian's linear rows against finite differences of the tool position.
TEST(ModelCommand, PrintedValuesAreTheModelsAtThatConfiguration) {
  Vector7 q, dq;
  q << 0.1, -0.8, 0.2, 1.2, 0.0, -0.9, 0.3;
  dq << 0.1, 0.2, 0.0, 0.0, 0.0, 0.0, 0.1;
  const CommandResult r =
      RunHrisim("model --q 0.1,-0.8,0.2,1.2,0,-0.9,0.3 --dq 0.1,0.2,0,0,0,0,0.1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto json = nlohmann::json::parse(r.output);
  const RobotModel& model = Model();
  ModelData data;
  EXPECT_EQ(Vector(json["q"]), q);
  EXPECT_EQ(Vector(json["dq"]), dq);

  const Eigen::MatrixXd mass = Matrix(json["mass_matrix"]);
  ASSERT_EQ(mass.rows(), 7);
  ASSERT_EQ(mass.cols(), 7);
  EXPECT_LT((mass - hrisim::control::ComputeMassMatrix(model, data, q)).norm(), 1e-12);
  Matrix7 newton_euler;
  for (int i = 0; i < 7; ++i) {
    newton_euler.col(i) =
        hrisim::control::Rnea(model, data, q, Vector7::Zero(), Vector7::Unit(i), false);
  }
  EXPECT_LT((mass - newton_euler).norm(), 1e-10 * mass.norm());
  EXPECT_LT((mass - mass.transpose()).norm(), 1e-12 * mass.norm());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(mass);
  std::printf("mass matrix eigenvalues %.4g to %.4g kg m^2\n", eigen.eigenvalues().minCoeff(),
              eigen.eigenvalues().maxCoeff());
  EXPECT_GT(eigen.eigenvalues().minCoeff(), 0.0);
  EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(mass).info(), Eigen::Success);

  const Eigen::VectorXd gravity = Vector(json["gravity"]);
  ASSERT_EQ(gravity.size(), 7);
  EXPECT_LT((gravity - hrisim::control::ComputeGravity(model, data, q)).norm(), 1e-12);
  const double h = 1e-6;
  Vector7 dpotential;
  for (int i = 0; i < 7; ++i) {
    const Vector7 e = h * Vector7::Unit(i);
    dpotential[i] = (hrisim::control::PotentialEnergy(model, data, q + e) -
                     hrisim::control::PotentialEnergy(model, data, q - e)) /
                    (2.0 * h);
  }
  EXPECT_LT((gravity - dpotential).norm(), 1e-6 * gravity.norm());
  EXPECT_GT(gravity.norm(), 1.0);  // an arm held out against gravity

  const Eigen::MatrixXd coriolis = Matrix(json["coriolis_matrix"]);
  ASSERT_EQ(coriolis.rows(), 7);
  EXPECT_LT((coriolis - hrisim::control::ComputeCoriolisMatrix(model, data, q, dq)).norm(), 1e-12);
  const Vector7 coriolis_torque = hrisim::control::ComputeCoriolisTorque(model, data, q, dq);
  EXPECT_LT((coriolis * dq - coriolis_torque).norm(), 1e-10 + 1e-8 * coriolis_torque.norm());
  EXPECT_GT(coriolis_torque.norm(), 1e-4);  // dq is not zero: C dq is not either
  const Matrix7 mass_ahead = hrisim::control::ComputeMassMatrix(model, data, q + h * dq);
  const Matrix7 mass_behind = hrisim::control::ComputeMassMatrix(model, data, q - h * dq);
  const Matrix7 mass_rate = (mass_ahead - mass_behind) / (2.0 * h);
  EXPECT_LT((mass_rate - coriolis - coriolis.transpose()).norm(), 1e-6 * mass_rate.norm());

  const Eigen::MatrixXd jacobian = Matrix(json["jacobian"]);
  ASSERT_EQ(jacobian.rows(), 6);
  ASSERT_EQ(jacobian.cols(), 7);
  EXPECT_LT((jacobian - hrisim::control::ComputeTipJacobian(model, data, q)).norm(), 1e-12);
  hrisim::control::ForwardKinematics(model, data, q);
  const Eigen::Vector3d position = Vector(json["tool_position"]);
  EXPECT_LT((position - data.tip_pose_world.translation()).norm(), 1e-12);
  const Eigen::Vector4d wxyz = Vector(json["tool_quaternion"]);
  const Eigen::Quaterniond printed(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  EXPECT_LT(printed.angularDistance(Eigen::Quaterniond(data.tip_pose_world.linear())), 1e-9);
  for (int i = 0; i < 7; ++i) {
    const Vector7 e = h * Vector7::Unit(i);
    hrisim::control::ForwardKinematics(model, data, q + e);
    const Eigen::Vector3d ahead = data.tip_pose_world.translation();
    hrisim::control::ForwardKinematics(model, data, q - e);
    const Eigen::Vector3d behind = data.tip_pose_world.translation();
    EXPECT_LT((jacobian.block<3, 1>(0, i) - (ahead - behind) / (2.0 * h)).norm(), 1e-8)
        << "column " << i + 1;
  }
}

// The table prints the same values as the JSON, to its 6 decimals.
TEST(ModelCommand, TheTableHoldsTheJsonsValues) {
  const std::string q = "--q 0.1,-0.8,0.2,1.2,0,-0.9,0.3 --dq 0.1,0.2,0,0,0,0,0.1";
  const CommandResult table = RunHrisim("model " + q);
  const CommandResult json_run = RunHrisim("model " + q + " --json");
  ASSERT_EQ(table.exit_code, 0) << table.output;
  ASSERT_EQ(json_run.exit_code, 0) << json_run.output;
  const auto json = nlohmann::json::parse(json_run.output);
  // The numbers printed under a title, row by row, up to the next title.
  const auto numbers_under = [&](const std::string& title) {
    std::vector<double> values;
    const std::size_t at = table.output.find("\n" + title + " (");
    if (at == std::string::npos) return values;
    std::istringstream lines(table.output.substr(table.output.find('\n', at + 1) + 1));
    std::string line;
    while (std::getline(lines, line) && line.rfind("  ", 0) == 0) {
      std::istringstream row(line);
      double v = 0.0;
      while (row >> v) values.push_back(v);
    }
    return values;
  };
  for (const char* key : {"mass_matrix", "coriolis_matrix", "jacobian"}) {
    const std::vector<double> printed = numbers_under(key);
    std::vector<double> expected;
    for (const auto& row : json[key]) {
      for (const auto& v : row) expected.push_back(v.get<double>());
    }
    ASSERT_EQ(printed.size(), expected.size()) << key << "\n" << table.output;
    for (std::size_t i = 0; i < printed.size(); ++i) {
      EXPECT_NEAR(printed[i], expected[i], 5e-7 + 1e-12) << key << " " << i;
    }
  }
  for (const char* key : {"gravity", "tool_position"}) {
    const std::vector<double> printed = numbers_under(key);
    ASSERT_EQ(printed.size(), json[key].size()) << key << "\n" << table.output;
    for (std::size_t i = 0; i < printed.size(); ++i) {
      EXPECT_NEAR(printed[i], json[key][i].get<double>(), 5e-7 + 1e-12) << key << " " << i;
    }
  }
}

TEST(ModelCommand, DefaultConfigurationPutsTheToolNearTheDesignPoint) {
  const CommandResult r = RunHrisim("model --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto p = nlohmann::json::parse(r.output)["tool_position"];
  // The default q = [0, -0.9, 0, 1.3, 0, -0.95, 0] puts the tool near (0.63, 0, 0.13).
  EXPECT_NEAR(p[0].get<double>(), 0.63, 0.01);
  EXPECT_NEAR(p[1].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(p[2].get<double>(), 0.13, 0.01);
}

TEST(ModelCommand, TableOutputNamesEveryQuantity) {
  const CommandResult r = RunHrisim("model");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* key : {"tool_position", "tool_quaternion", "jacobian", "mass_matrix",
                          "coriolis_matrix", "gravity"}) {
    EXPECT_NE(r.output.find(key), std::string::npos) << key;
  }
}

void ExpectRejected(const std::string& arguments, const std::string& message) {
  const CommandResult r = RunHrisim(arguments);
  EXPECT_EQ(r.exit_code, 2) << arguments << "\n" << r.output;
  EXPECT_NE(r.output.find(message), std::string::npos) << arguments << "\n" << r.output;
}

TEST(ModelCommand, BadArgumentsExitTwoAndNameTheArgument) {
  ExpectRejected("model --q 0,0,0,0,0,0", "--q: expected 7 comma-separated numbers, got 6");
  ExpectRejected("model --q 0,0,0,0,0,0,0,0", "got 8");
  ExpectRejected("model --q 0,0,abc,0,0,0,0", "--q[3]: 'abc' is not a finite number");
  ExpectRejected("model --q 0,0,nan,0,0,0,0", "--q[3]");
  ExpectRejected("model --q 0,2.5,0,0,0,0,0", "--q[2] = 2.5 rad is outside joint_2's limits");
  ExpectRejected("model --dq 0,0,0,0,0,0,9", "--dq[7] = 9 rad/s is outside joint_7's limits");
  ExpectRejected("model --q 0,,0,0,0,0,0", "--q[2]: empty value");
  ExpectRejected("model --urdf /nonexistent.urdf", "cannot be opened");
  ExpectRejected("model --bogus", "bogus");
}

}  // namespace
