// `hrisim run` end to end: each kind of scenario error exits 2 with a message naming the key, and
// an output folder that cannot be written exits 2 without a summary; `hrisim replay` of a run's
// bag in real time gives the run's log again, and a truncated bag exits 2.
#include "run_command.h"  // tests/support: RunHrisim

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

namespace {

using hrisim::testing::CommandResult;
using hrisim::testing::RunHrisim;

const std::string kScenario = R"(name: errors
duration: 2.0
plant: ideal
robot:
  initial_q: [0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0]
)";

std::string WriteScenario(const std::string& name, const std::string& text) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "hrisim_run_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / (name + ".yaml")).string();
  std::ofstream(path) << text;
  return path;
}

void ExpectExit2(const std::string& name, const std::string& text, const std::string& message) {
  const CommandResult r =
      RunHrisim("run " + WriteScenario(name, text) + " --no-figures --out " +
                (std::filesystem::temp_directory_path() / "hrisim_run_out").string());
  EXPECT_EQ(r.exit_code, 2) << name << ":\n" << r.output;
  EXPECT_NE(r.output.find(message), std::string::npos) << name << ":\n" << r.output;
}

TEST(RunCommand, EveryKindOfScenarioErrorExitsTwoNamingTheKey) {
  ExpectExit2("unknown_key", kScenario + "bogus: 1\n", "bogus: unknown key");
  ExpectExit2("wrong_type",
              kScenario + "pushes:\n  - {start: 0.5, duration: 1, link: link_4, force: 3}\n",
              "pushes[0].force");
  ExpectExit2("out_of_range", std::string(kScenario).replace(kScenario.find("2.0"), 3, "5000"),
              "duration: 5000 is outside (0, 3600] s");
  ExpectExit2("missing_key", "name: x\nduration: 1.0\n", "robot: missing required key");
  ExpectExit2("infeasible_timing",
              kScenario +
                  "trajectory:\n  position: {delta: [0, 0.3, 0], start: 0.0, acceleration: "
                  "0.01, duration: 1.5}\n",
              "trajectory.position: infeasible timing");
  ExpectExit2("out_of_reach",
              kScenario +
                  "trajectory:\n  position: {delta: [1.5, 0, 0], start: 0.0, acceleration: "
                  "4.0, duration: 1.5}\n",
              "trajectory.position.delta: the target (");
}

// The regression bounds are checks of their own: a run within the paper-style `expect` but past
// its `regression` bound fails by that bound's name; `regression` takes no allow_reflexes.
TEST(RunCommand, ARegressionBoundPastItsValueFailsTheRun) {
  const std::string motion =
      "trajectory:\n  position: {delta: [0, 0.1, 0], start: 0.2, acceleration: 1.0, duration: "
      "1.0}\nexpect: {max_position_error: 0.02}\n";
  const std::string dir = (std::filesystem::temp_directory_path() / "hrisim_regression").string();
  CommandResult r = RunHrisim("run " +
                              WriteScenario("regression_ok", kScenario + motion +
                                                                 "regression: {max_position_error: "
                                                                 "0.01}\n") +
                              " --no-figures --out " + dir + "/ok");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = RunHrisim("run " +
                WriteScenario("regression_tight",
                              kScenario + motion + "regression: {max_position_error: 1e-12}\n") +
                " --no-figures --out " + dir + "/tight");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("check regression.max_position_error failed"), std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("check max_position_error failed"), std::string::npos) << r.output;
  ExpectExit2("regression_reflexes", kScenario + "regression: {allow_reflexes: [non_finite]}\n",
              "regression.allow_reflexes: unknown key; expected one of max_position_error");
  std::filesystem::remove_all(dir);
}

TEST(RunCommand, AnUnwritableOutputExitsTwoWithoutASummary) {
  const std::string scenario = WriteScenario("fine", kScenario);
  const CommandResult r = RunHrisim("run " + scenario + " --no-figures --out /proc/hrisim-out");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("/proc/hrisim-out"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists("/proc/hrisim-out/summary.json"));
}

TEST(RunCommand, APassingScenarioExitsZeroAndAFailingOneExitsOne) {
  const std::filesystem::path out = std::filesystem::temp_directory_path() / "hrisim_run_ok";
  const CommandResult ok = RunHrisim(
      "run " + WriteScenario("passes", kScenario + "expect:\n  max_position_error: 0.01\n") +
      " --no-figures --out " + out.string());
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_TRUE(std::filesystem::exists(out / "summary.json"));
  EXPECT_TRUE(std::filesystem::exists(out / "log.csv"));
  const std::string strict =
      kScenario +
      "pushes:\n  - {start: 0.5, duration: 1, link: link_4, force: [0, 0, 30]}\n"
      "expect:\n  max_position_error: 1.0e-9\n";
  const CommandResult fail =
      RunHrisim("run " + WriteScenario("fails", strict) + " --no-figures --out " + out.string());
  EXPECT_EQ(fail.exit_code, 1) << fail.output;
  EXPECT_NE(fail.output.find("check max_position_error failed"), std::string::npos) << fail.output;
}

// A reflex fails the run (exit 1, named in summary.json) unless `expect.allow_reflexes` names it.
TEST(RunCommand, AReflexFailsTheRunUnlessTheScenarioAllowsIt) {
  const std::filesystem::path out = std::filesystem::temp_directory_path() / "hrisim_run_reflex";
  // A 0.3 m move in 0.3 s asks joint 1 for more than its 1.92 rad/s.
  const std::string spun = kScenario +
                           "trajectory:\n  position: {delta: [0, 0.3, 0], start: 0.2, "
                           "acceleration: 20, duration: 0.3}\n";
  const CommandResult fail =
      RunHrisim("run " + WriteScenario("reflex", spun) + " --no-figures --out " + out.string());
  EXPECT_EQ(fail.exit_code, 1) << fail.output;
  EXPECT_NE(fail.output.find("check reflexes failed"), std::string::npos) << fail.output;
  std::ifstream summary(out / "summary.json");
  const std::string text((std::istreambuf_iterator<char>(summary)),
                         std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"name\": \"joint_velocity\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"joint\": 1"), std::string::npos) << text;
  const CommandResult allowed = RunHrisim(
      "run " +
      WriteScenario("reflex_allowed", spun + "expect:\n  allow_reflexes: [joint_velocity]\n") +
      " --no-figures --out " + out.string());
  EXPECT_EQ(allowed.exit_code, 0) << allowed.output;
}

}  // namespace

namespace {

TEST(DemoCommand, BadPictureSizeExitsTwoNamingTheArgument) {
  for (const char* size : {"99x9", "640", "x480", "640x480x2", "abcxdef", "99999x480"}) {
    const CommandResult r = RunHrisim(std::string("demo --size ") + size + " --domain 96");
    EXPECT_EQ(r.exit_code, 2) << size << "\n" << r.output;
    EXPECT_NE(r.output.find("--size"), std::string::npos) << size << "\n" << r.output;
  }
}

}  // namespace

TEST(Cli, BareVersionAndUnknownCommands) {
  CommandResult r = RunHrisim("");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("Subcommands:"), std::string::npos) << r.output;  // the usage
  r = RunHrisim("--version");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("hrisim " HRISIM_TEST_VERSION), std::string::npos) << r.output;
  r = RunHrisim("foo");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(
                "unknown command 'foo'; the commands are model, run, demo, replay, push, target"),
            std::string::npos)
      << r.output;
  r = RunHrisim("replay /nonexistent/bag");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("hrisim replay: /nonexistent/bag: not a folder"), std::string::npos)
      << r.output;
  r = RunHrisim("run case1 --video /tmp/x.mp4 --fps 500");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--fps: 500 is not in 1..120"), std::string::npos) << r.output;
  r = RunHrisim("run case1 --video /tmp/x.mp4 --size 641x360");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--size: '641x360' is not WIDTHxHEIGHT"), std::string::npos) << r.output;
  r = RunHrisim("run case1 --video /tmp/x.mp4 --video-quality best");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--video-quality: 'best' is not full, fast or msaa"), std::string::npos)
      << r.output;
  r = RunHrisim("demoo");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("unknown command 'demoo' (did you mean 'demo'?)"), std::string::npos)
      << r.output;
}

TEST(Cli, AMissingScenarioIsNamedOnceWithTheShippedOnes) {
  CommandResult r = RunHrisim("run /nonexistent.yaml --no-figures");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("hrisim run: /nonexistent.yaml: no such file, and no shipped scenario"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("/nonexistent.yaml: /nonexistent.yaml"), std::string::npos) << r.output;
  r = RunHrisim("run case_1 --no-figures");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("(did you mean 'case1'?); shipped: case1, case2, case3"),
            std::string::npos)
      << r.output;
}

TEST(Cli, AnUnreachableTargetIsExplainedInMetres) {
  // 1.5 m along x from A (0.63, 0, 0.13): about 2.1 m from the shoulder, beyond the arm's reach.
  ExpectExit2("far_target",
              kScenario +
                  "trajectory:\n  position: {delta: [1.5, 0, 0], start: 0.0, acceleration: "
                  "4.0, duration: 1.5}\n",
              "m from the shoulder (joint 2); the arm reaches");
}

TEST(Cli, PushChecksTheLinkBeforeSending) {
  // Refused locally (exit 2, no DDS participant needed): the valid links are listed.
  CommandResult r = RunHrisim("push --link link_9 --force 0 0 5 --duration 1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--link: unknown link 'link_9'; expected one of link_1, link_2, link_3, "
                          "link_4, link_5, link_6, link_7, tool"),
            std::string::npos)
      << r.output;
  r = RunHrisim("push --link lnik_4 --force 0 0 5 --duration 1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("(did you mean 'link_4'?)"), std::string::npos) << r.output;
  // Too few values: the option's values and meaning are named, not only CLI11's count.
  r = RunHrisim("push --link link_4 --force 1 2");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("hrisim push: --force FX FY FZ (force, N, world frame): At least 3 "
                          "required but received 2"),
            std::string::npos)
      << r.output;
  r = RunHrisim("push --link tool --force 0 0 5 --duration 9");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--duration: 9 s is outside (0, 5] s"), std::string::npos) << r.output;
}

TEST(Cli, HelpNamesEachValue) {
  const CommandResult r = RunHrisim("push --help");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("Usage: hrisim push"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--force FX FY FZ (required)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--duration S"), std::string::npos) << r.output;
  const CommandResult demo = RunHrisim("demo --help");
  EXPECT_NE(demo.output.find("--domain N"), std::string::npos) << demo.output;
  for (const char* noise : {"TEXT x 3", "INT:INT", "TEXT"}) {
    EXPECT_EQ(r.output.find(noise), std::string::npos) << noise << " in\n" << r.output;
    EXPECT_EQ(demo.output.find(noise), std::string::npos) << noise << " in\n" << demo.output;
  }
}

// One ulp of one push's force, changed in the recording (the scenario text the bag holds): the
// replay is another trajectory, with another hash, and `hrisim replay` exits 1 saying so.
TEST(ReplayCommand, OneUlpOfAForceChangedGivesAnotherHashAndExitOne) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "hrisim_replay_ulp";
  fs::remove_all(dir);
  // 12 and the next double up, written with the same number of characters.
  const std::string written = "12.000000000000000", one_ulp_up = "12.000000000000002";
  ASSERT_EQ(std::strtod(one_ulp_up.c_str(), nullptr), std::nextafter(12.0, 13.0));
  const std::string scenario = WriteScenario(
      "replay_ulp", kScenario +
                        "pushes:\n  - {start: 0.5, duration: 1.0, link: link_4, force: [0, " +
                        written + ", 0]}\n");
  CommandResult r = RunHrisim("run " + scenario + " --no-figures --out " + (dir / "run").string() +
                              " --record " + (dir / "bag").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = RunHrisim("replay " + (dir / "bag").string() + " --no-figures --out " +
                (dir / "same").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("identical to the recording"), std::string::npos) << r.output;
  int patched = 0;
  for (const auto& entry : fs::directory_iterator(dir / "bag")) {
    if (entry.path().extension() != ".db3") continue;
    std::fstream f(entry.path(), std::ios::in | std::ios::out | std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    for (std::size_t at = bytes.find(written); at != std::string::npos;
         at = bytes.find(written, at + 1)) {
      f.seekp(static_cast<std::streamoff>(at));
      f.write(one_ulp_up.data(), static_cast<std::streamsize>(one_ulp_up.size()));
      ++patched;
    }
  }
  ASSERT_EQ(patched, 1) << "the force is written once in the database";
  r = RunHrisim("replay " + (dir / "bag").string() + " --no-figures --out " +
                (dir / "changed").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("the recording has "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("identical to the recording"), std::string::npos) << r.output;
  std::ifstream a(dir / "same" / "summary.json"), b(dir / "changed" / "summary.json");
  const std::string same((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
  const std::string changed((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>());
  const auto hash_of = [](const std::string& json) {
    const std::size_t at = json.find("\"trajectory_hash\": \"");
    return at == std::string::npos ? std::string() : json.substr(at + 20, 16);
  };
  std::printf("one ulp of 12 N: hash %s, recorded %s\n", hash_of(changed).c_str(),
              hash_of(same).c_str());
  EXPECT_EQ(hash_of(same).size(), 16u);
  EXPECT_NE(hash_of(changed), hash_of(same));
  fs::remove_all(dir);
}

TEST(ReplayCommand, ARunBagReplaysInRealTimeAndABrokenOneExitsTwo) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "hrisim_replay_cli";
  fs::remove_all(dir);
  const std::string scenario = WriteScenario("replay_cli", kScenario);
  CommandResult r = RunHrisim("run " + scenario + " --no-figures --out " + (dir / "run").string() +
                              " --record " + (dir / "bag").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto start = std::chrono::steady_clock::now();
  r = RunHrisim("replay " + (dir / "bag").string() + " --realtime --no-figures --out " +
                (dir / "replay").string());
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("identical to the recording"), std::string::npos) << r.output;
  EXPECT_GE(wall, 1.9) << "2 s of sim time paced to the wall clock";
  // The log of the replay is the run's, row for row.
  std::ifstream run_log(dir / "run" / "log.csv"), replay_log(dir / "replay" / "log.csv");
  const std::string a((std::istreambuf_iterator<char>(run_log)), std::istreambuf_iterator<char>());
  const std::string b((std::istreambuf_iterator<char>(replay_log)),
                      std::istreambuf_iterator<char>());
  EXPECT_GT(a.size(), 100000u);
  EXPECT_TRUE(a == b) << "log.csv of the replay differs from the run's";

  for (const auto& entry : fs::directory_iterator(dir / "bag")) {
    if (entry.path().extension() == ".db3") fs::resize_file(entry.path(), fs::file_size(entry) / 2);
  }
  r = RunHrisim("replay " + (dir / "bag").string() + " --out " + (dir / "replay2").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("database disk image is malformed"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "replay2"));
  fs::remove_all(dir);
}

namespace {

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The number after `key: ` in a text, NaN when absent.
double ValueAfter(const std::string& text, const std::string& key) {
  const std::size_t at = text.find(key + ": ");
  return at == std::string::npos ? std::nan("")
                                 : std::strtod(text.c_str() + at + key.size() + 2, nullptr);
}

}  // namespace

// README: `--to-scenario` writes recorded session N with an `expect` block of the replay's maxima
// plus `--margin` per cent, and `hrisim run FILE.yaml` reproduces that session with the same
// trajectory_hash; a session beyond the recorded ones is refused (exit 2) before anything runs.
TEST(ReplayCommand, ToScenarioWritesTheSessionWithItsMarginAndItRunsWithTheSameHash) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "hrisim_replay_to_scenario";
  fs::remove_all(dir);
  const std::string scenario = WriteScenario(
      "to_scenario", kScenario +
                         "trajectory:\n  position: {delta: [0, 0.1, 0], start: 0.2, acceleration: "
                         "1.0, duration: 1.0}\npushes:\n  - {start: 0.5, duration: 0.5, link: "
                         "link_4, force: [0, 0, 20]}\n");
  CommandResult r = RunHrisim("run " + scenario + " --no-figures --out " + (dir / "run").string() +
                              " --record " + (dir / "bag").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string bag = (dir / "bag").string();
  r = RunHrisim("replay " + bag + " --no-figures --out " + (dir / "r0").string() +
                " --to-scenario " + (dir / "m0.yaml").string() + " --margin 0");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = RunHrisim("replay " + bag + " --no-figures --out " + (dir / "r100").string() +
                " --to-scenario " + (dir / "m100.yaml").string() + " --margin 100 --segment 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string m0 = ReadText(dir / "m0.yaml"), m100 = ReadText(dir / "m100.yaml");
  for (const char* key :
       {"max_position_error", "max_final_joint_error", "max_observer_error_rms"}) {
    const double a = ValueAfter(m0, key), b = ValueAfter(m100, key);
    ASSERT_TRUE(std::isfinite(a) && a > 1e-6) << key << " in\n" << m0;
    EXPECT_NEAR(b, 2.0 * a, 2.0 * a * 1e-5) << key;  // each written to 6 digits
  }
  r = RunHrisim("run " + (dir / "m100.yaml").string() + " --no-figures --out " +
                (dir / "rerun").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;  // its own expect block, 100 % above the replay, passes
  const auto hash_of = [](const std::string& json) {
    const std::size_t at = json.find("\"trajectory_hash\": \"");
    return at == std::string::npos ? std::string() : json.substr(at + 20, 16);
  };
  const std::string recorded = hash_of(ReadText(dir / "run" / "summary.json"));
  EXPECT_EQ(recorded.size(), 16u);
  EXPECT_EQ(hash_of(ReadText(dir / "rerun" / "summary.json")), recorded);
  r = RunHrisim("replay " + bag + " --no-figures --out " + (dir / "r2").string() +
                " --to-scenario " + (dir / "m2.yaml").string() + " --segment 2");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--segment: 2 is not in 1..1 (the recorded sessions)"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "r2"));
  EXPECT_FALSE(fs::exists(dir / "m2.yaml"));
  fs::remove_all(dir);
}

// README, "Run outputs": log.csv's header row names exactly the documented columns, in their
// order, then one row per control tick; summary.json holds exactly the documented keys.
TEST(RunCommand, TheLogAndTheSummaryHaveTheDocumentedColumnsAndKeys) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "hrisim_run_outputs";
  fs::remove_all(dir);
  const CommandResult r = RunHrisim("run " + WriteScenario("outputs", kScenario) +
                                    " --no-figures --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::string expected = "t";
  auto seven = [&expected](const std::string& name) {
    for (int i = 1; i <= 7; ++i) expected += "," + name + std::to_string(i);
  };
  seven("q");
  seven("dq");
  seven("qd");
  seven("tau");
  expected +=
      ",p_x,p_y,p_z,pd_x,pd_y,pd_z,quat_w,quat_x,quat_y,quat_z,e_p_x,e_p_y,e_p_z,e_o_geodesic";
  seven("e_q");
  seven("gamma");
  seven("tau_ext");
  expected += ",push_fx,push_fy,push_fz,contact";
  std::ifstream log(dir / "log.csv");
  std::string header, row;
  std::getline(log, header);
  EXPECT_EQ(header, expected);
  long rows = 0;
  while (std::getline(log, row)) ++rows;
  const std::string summary = ReadText(dir / "summary.json");
  EXPECT_EQ(rows, static_cast<long>(ValueAfter(summary, "\"control_ticks\""))) << summary;
  std::set<std::string> keys;  // the top-level keys: at two spaces of indentation
  std::istringstream lines(summary);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("  \"", 0) == 0) keys.insert(line.substr(3, line.find('"', 3) - 3));
  }
  const std::set<std::string> documented = {"scenario",
                                            "passed",
                                            "sim_time_s",
                                            "wall_time_s",
                                            "realtime_factor",
                                            "control_ticks",
                                            "max_position_error_m",
                                            "rms_position_error_m",
                                            "max_orientation_error_deg",
                                            "final_position_error_m",
                                            "final_orientation_error_deg",
                                            "final_joint_error_norm_rad",
                                            "observer_error_rms_nm",
                                            "max_push_force_n",
                                            "pushes_applied",
                                            "pushes_rejected",
                                            "pushes_rejected_by_reason",
                                            "pushes_force_clamped",
                                            "contact_ticks",
                                            "tool_contact_ticks",
                                            "contact_pairs",
                                            "saturated_ticks",
                                            "dls_ticks",
                                            "safe_mode_ticks",
                                            "reflexes",
                                            "plant",
                                            "controller",
                                            "trajectory_hash",
                                            "checks"};
  EXPECT_EQ(keys, documented) << summary;
  fs::remove_all(dir);
}
