// `hrisim model` with the two drive models and the Bullet plant: what it prints is the library's
// model in the chosen form, and the inertia measured from the plant agrees with it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "hrisim/control/robot_model.h"
#include "random_state.h"
#include "run_command.h"

namespace {

using hrisim::control::DriveModel;
using hrisim::control::Matrix7;
using hrisim::control::RobotModel;
using hrisim::control::Vector7;
using hrisim::testing::CommandResult;
using hrisim::testing::RunHrisim;

const std::string kUrdf = std::string(HRISIM_ASSETS_DIR) + "/lwr4/lwr4.urdf";

std::string List(const Vector7& v) {
  std::ostringstream out;
  out.precision(17);
  for (int i = 0; i < 7; ++i) out << (i ? "," : "") << v[i];
  return out.str();
}

Matrix7 MassMatrixOf(const nlohmann::json& json, const char* key) {
  Matrix7 m;
  for (int r = 0; r < 7; ++r) {
    for (int c = 0; c < 7; ++c) m(r, c) = json[key][r][c].get<double>();
  }
  return m;
}

// The model's B as printed, in each form, equals the library's; the Bullet plant's measured B
// equals the model's to solver round-off, in each form.
TEST(ModelDrives, PrintedAndMeasuredInertiasAgreeInEachDriveModel) {
  const RobotModel geared = RobotModel::FromUrdfFile(kUrdf);
  hrisim::testing::RandomState random(geared, 11);
  hrisim::control::ModelData data;
  double worst_printed = 0.0, worst_plant = 0.0;
  for (int n = 0; n < 4; ++n) {
    const Vector7 q = n == 0 ? Vector7::Zero() : random.Position();
    for (const DriveModel form : {DriveModel::kGeared, DriveModel::kFolded}) {
      const std::string name = hrisim::control::DriveModelName(form);
      const Matrix7 expected =
          hrisim::control::ComputeMassMatrix(geared.WithDriveModel(form), data, q);
      const CommandResult printed =
          RunHrisim("model --json --drive-model " + name + " --q " + List(q));
      ASSERT_EQ(printed.exit_code, 0) << printed.output;
      const auto model_json = nlohmann::json::parse(printed.output);
      EXPECT_EQ(model_json["drive_model"], name);
      worst_printed =
          std::max(worst_printed,
                   (MassMatrixOf(model_json, "mass_matrix") - expected).norm() / expected.norm());
      const CommandResult measured =
          RunHrisim("model --json --plant bullet --drive-model " + name + " --q " + List(q));
      ASSERT_EQ(measured.exit_code, 0) << measured.output;
      const auto plant_json = nlohmann::json::parse(measured.output);
      EXPECT_EQ(plant_json["plant"], "bullet");
      const Matrix7 plant = MassMatrixOf(plant_json, "mass_matrix");
      worst_plant = std::max(worst_plant, (plant - expected).norm() / expected.norm());
      EXPECT_LT((MassMatrixOf(plant_json, "model_mass_matrix") - expected).norm(),
                1e-12 * expected.norm());
      if (n == 0) {
        // At q = 0 joints 1, 3, 5 and 7 share the vertical axis: folded rotors 3, 5 and 7 ride
        // on joint 1 (B(1,1) gains I_a1 + I_a3 + I_a5 + I_a7 = 5.195 kg m^2); geared, only
        // I_a1 = 2.01 and terms below I_a / N^2.
        const Matrix7 bare =
            hrisim::control::ComputeMassMatrix(geared.WithDriveInertiaScale(0.0), data, q);
        const double gain = plant(0, 0) - bare(0, 0);
        EXPECT_NEAR(gain, form == DriveModel::kGeared ? 2.01 : 5.195, 1e-3) << name;
      }
    }
  }
  std::printf("printed B vs library: %.3g relative; Bullet-measured B vs model: %.3g relative\n",
              worst_printed, worst_plant);
  EXPECT_LT(worst_printed, 1e-12);
  EXPECT_LT(worst_plant, 1e-9);
}

TEST(ModelDrives, UnknownDriveModelOrPlantExitsTwoAndNamesTheOption) {
  const CommandResult drive = RunHrisim("model --drive-model rigid");
  EXPECT_EQ(drive.exit_code, 2) << drive.output;
  EXPECT_NE(drive.output.find("--drive-model"), std::string::npos) << drive.output;
  EXPECT_NE(drive.output.find("geared"), std::string::npos) << drive.output;
  const CommandResult plant = RunHrisim("model --plant mujoco");
  EXPECT_EQ(plant.exit_code, 2) << plant.output;
  EXPECT_NE(plant.output.find("--plant"), std::string::npos) << plant.output;
}

}  // namespace
