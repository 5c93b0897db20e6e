// Scenarios that ask too much: a trajectory out of reach is refused before the run (exit 2, the
// key named, nothing written); an arm stretched to the planner's limit and pulled towards the
// singularity runs with damped least squares and torque saturation, reported in summary.json,
// torques within the effort limits and no NaN in log.csv.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "fault_util.h"

namespace hrisim::fault {
namespace {

namespace fs = std::filesystem;

struct RunResult {
  int code = -1;
  std::string output;
};

RunResult Hrisim(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {HRISIM_BINARY};
  argv.insert(argv.end(), args.begin(), args.end());
  net::test::Child child(argv);
  RunResult run;
  run.code = child.Wait(120.0);
  run.output = child.Output();
  return run;
}

std::string Scenario(const std::string& name) {
  return std::string(HRISIM_FAULT_TEST_DIR) + "/" + name + ".yaml";
}

class ScenarioFaultTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char name[] = "/tmp/hrisim_scenario_fault_XXXXXX";
    ASSERT_NE(mkdtemp(name), nullptr);
    dir_ = name;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path dir_;
};

TEST_F(ScenarioFaultTest, OutOfReachIsRefusedBeforeTheRun) {
  const fs::path out = dir_ / "run";
  const RunResult run = Hrisim({"run", Scenario("out_of_reach"), "--out", out.string()});
  std::printf("%s", run.output.c_str());
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.output.find("trajectory"), std::string::npos) << "the key is named";
  EXPECT_NE(run.output.find("out of reach"), std::string::npos);
  EXPECT_FALSE(fs::exists(out)) << "refused before any output";
  // The target is named as written (not a point of the path on the way to it).
  EXPECT_NE(run.output.find("trajectory.position.to: the target (0.55, 2.7, 0.13) m is out of "
                            "reach: 2.76 m from the shoulder (joint 2); the arm reaches 0.988 m"),
            std::string::npos)
      << run.output;

  // The live demo refuses it the same way, before DDS or the viewer start.
  const RunResult demo = Hrisim({"demo", Scenario("out_of_reach"), "--no-render", "--port",
                                 std::to_string(FreePort()), "--domain", "74"});
  EXPECT_EQ(demo.code, 2) << demo.output;
  EXPECT_NE(demo.output.find("trajectory"), std::string::npos) << demo.output;
}

// The effort limits of joint_1..joint_7 from the URDF.
std::vector<double> EffortLimits() {
  std::ifstream in(std::string(HRISIM_ASSETS_DIR) + "/lwr4/lwr4.urdf");
  std::stringstream text;
  text << in.rdbuf();
  const std::string urdf = text.str();
  const std::regex limit(R"re(<limit[^>]*effort="([0-9.eE+-]+)")re");
  std::vector<double> limits;
  for (auto it = std::sregex_iterator(urdf.begin(), urdf.end(), limit);
       it != std::sregex_iterator(); ++it) {
    limits.push_back(std::stod((*it)[1].str()));
  }
  return limits;
}

struct LogCheck {
  long rows = 0;
  long non_finite = 0;                 // fields that are not finite numbers
  double max_tau_over_limit = -1e300;  // max over rows and joints of |tau_i| - effort_i
  std::string first_bad;
};

LogCheck CheckLog(const fs::path& path, const std::vector<double>& effort) {
  LogCheck check;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::stringstream header(line);
    std::string name;
    while (std::getline(header, name, ',')) names.push_back(name);
  }
  std::vector<int> tau(7, -1);
  for (std::size_t i = 0; i < names.size(); ++i) {
    for (int j = 0; j < 7; ++j) {
      if (names[i] == "tau" + std::to_string(j + 1)) tau[j] = static_cast<int>(i);
    }
  }
  for (int j = 0; j < 7; ++j) EXPECT_GE(tau[j], 0) << "no column tau" << j + 1;
  while (std::getline(in, line)) {
    ++check.rows;
    std::stringstream row(line);
    std::string field;
    std::vector<double> values;
    while (std::getline(row, field, ',')) {
      char* end = nullptr;
      const double v = std::strtod(field.c_str(), &end);
      if (field.empty() || *end != '\0' || !std::isfinite(v)) {
        if (check.non_finite++ == 0) check.first_bad = line;
      }
      values.push_back(v);
    }
    if (values.size() != names.size()) {
      if (check.non_finite++ == 0) check.first_bad = line;
      continue;
    }
    for (int j = 0; j < 7; ++j) {
      check.max_tau_over_limit =
          std::max(check.max_tau_over_limit, std::abs(values[tau[j]]) - effort[j]);
    }
  }
  return check;
}

json Summary(const fs::path& out) {
  std::ifstream in(out / "summary.json");
  return json::parse(in, nullptr, false);
}

TEST_F(ScenarioFaultTest, StretchedArmUsesDampedLeastSquaresAndStaysSafe) {
  const std::vector<double> effort = EffortLimits();
  ASSERT_EQ(effort.size(), 7u);

  // The line alone: the planner keeps sigma_min(J) above the DLS threshold, torques are small.
  const fs::path quiet = dir_ / "quiet";
  const RunResult line =
      Hrisim({"run", Scenario("stretched_line"), "--out", quiet.string(), "--no-figures"});
  ASSERT_EQ(line.code, 0) << line.output;
  const json q = Summary(quiet);
  ASSERT_FALSE(q.is_discarded());

  // Pulled up at the far end with the clamped 150 N: the arm straightens towards the singularity.
  const fs::path pulled = dir_ / "pulled";
  const RunResult run =
      Hrisim({"run", Scenario("stretched_pulled"), "--out", pulled.string(), "--no-figures"});
  const json s = Summary(pulled);
  ASSERT_FALSE(s.is_discarded()) << run.output;
  std::printf(
      "line: dls_ticks %ld, saturated_ticks %ld; pulled: dls_ticks %ld, saturated_ticks %ld, "
      "reflexes %zu, max position error %.4f m, max orientation error %.2f deg, max push force "
      "%.1f N\n",
      q["dls_ticks"].get<long>(), q["saturated_ticks"].get<long>(), s["dls_ticks"].get<long>(),
      s["saturated_ticks"].get<long>(), s["reflexes"].size(),
      s["max_position_error_m"].get<double>(), s["max_orientation_error_deg"].get<double>(),
      s["max_push_force_n"].get<double>());
  EXPECT_EQ(q["dls_ticks"].get<long>(), 0);
  EXPECT_EQ(q["saturated_ticks"].get<long>(), 0);
  EXPECT_GT(s["dls_ticks"].get<long>(), 0) << "damped least squares never engaged";
  // Degraded but sane: the null-space guard keeps the joints below their speed limits, so no
  // reflex trips; the push is clamped to 150 N and the tool held to centimetres against it.
  EXPECT_TRUE(s["reflexes"].empty()) << s["reflexes"].dump();
  EXPECT_LE(s["max_push_force_n"].get<double>(), 150.0 + 1e-9);
  EXPECT_LT(s["max_position_error_m"].get<double>(), 0.1);
  EXPECT_EQ(run.code, 0) << run.output;
  LogCheck log = CheckLog(pulled / "log.csv", effort);
  EXPECT_EQ(log.rows, s["control_ticks"].get<long>());
  EXPECT_EQ(log.non_finite, 0) << log.first_bad;
  EXPECT_LE(log.max_tau_over_limit, 1e-6);

  // The paper's law alone (no guard): the pull spins a joint past its speed limit within a
  // fraction of a second; the joint_velocity reflex stops the arm, saturating on the way, and the
  // log stays finite with every torque within its limit.
  std::ifstream in(Scenario("stretched_pulled"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("controller:\n"), 12, "controller:\n  null_space_guard: false\n");
  const fs::path bare_file = dir_ / "stretched_pulled_no_guard.yaml";
  std::ofstream(bare_file) << text;
  const fs::path bare = dir_ / "no_guard";
  const RunResult bare_run =
      Hrisim({"run", bare_file.string(), "--out", bare.string(), "--no-figures"});
  const json b = Summary(bare);
  ASSERT_FALSE(b.is_discarded()) << bare_run.output;
  ASSERT_EQ(b["reflexes"].size(), 1u) << b.dump();
  const json& reflex = b["reflexes"][0];
  std::printf(
      "without the guard: reflex %s at %.3f s (joint %d, %.3f against %.3f), saturated "
      "ticks %ld\n",
      reflex["name"].get<std::string>().c_str(), reflex["t"].get<double>(),
      reflex.value("joint", 0), reflex["value"].get<double>(), reflex["limit"].get<double>(),
      b["saturated_ticks"].get<long>());
  EXPECT_EQ(reflex["name"], "joint_velocity");
  EXPECT_GT(reflex["t"].get<double>(), 10.0);  // during the pull
  EXPECT_EQ(bare_run.code, 1) << bare_run.output;
  log = CheckLog(bare / "log.csv", effort);
  EXPECT_EQ(log.non_finite, 0) << log.first_bad;
  EXPECT_LE(log.max_tau_over_limit, 1e-6);
  if (b["saturated_ticks"].get<long>() > 0) {
    // Saturation holds each torque at its effort limit: equality up to the log's 9 digits.
    EXPECT_GT(log.max_tau_over_limit, -1e-6) << "a saturated torque sits on its limit";
  }
}

}  // namespace
}  // namespace hrisim::fault
