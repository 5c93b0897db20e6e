// `hrisim sweep` as a user runs it: -j1 and -j2 give the same results.csv (but the wall times), a
// sweep killed half way and resumed gives the same results, a run past its timeout is a row that
// says so, --show prints a scenario that reproduces its run, and bad sweep files exit 2 naming
// the key.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "run_command.h"

namespace {

namespace fs = std::filesystem;
using hrisim::testing::RunHrisim;

// Case 1's arm held for 0.2 s (100 ticks) with one push on the elbow: short runs.
constexpr const char* kShortBase = R"(base: case1
set:
  duration: 0.2
  trajectory: {}
  regression: {}
  pushes: [{start: 0.02, duration: 0.15, link: link_4, force: [0, 0, 10], profile: half_sine}]
)";

std::string Dir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/hrisim_sweep_test/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string Write(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// results.csv without its last column (wall_s).
std::vector<std::string> WithoutWallTimes(const std::string& csv_path) {
  std::vector<std::string> rows;
  for (const std::string& line : Lines(Read(csv_path)))
    rows.push_back(line.substr(0, line.rfind(',')));
  return rows;
}

std::size_t ResultFiles(const std::string& dir) {
  std::error_code ec;
  std::size_t n = 0;
  for (const auto& entry : fs::directory_iterator(dir + "/runs", ec)) {
    n += entry.path().extension() == ".json";
  }
  return n;
}

// 3 forces x 2 K_q x 2 links: 12 runs.
std::string TwelveRuns() {
  return std::string(kShortBase) + R"(parameters:
  - {path: "pushes[0].force[2]", values: [-20.0, 10.0, 20.0]}
  - {path: controller.Kq, values: [0.0, 5.0]}
  - {path: "pushes[0].link", values: [link_4, link_6]}
collect: [max_position_error_m, final_joint_error_norm_rad]
)";
}

TEST(SweepCommand, OneAndTwoJobsGiveTheSameResults) {
  const std::string dir = Dir("jobs");
  const std::string file = Write(dir, "sweep.yaml", TwelveRuns());
  const auto one = RunHrisim("sweep " + file + " --out " + dir + "/j1 -j 1 --no-figures");
  ASSERT_EQ(one.exit_code, 0) << one.output;
  const auto two = RunHrisim("sweep " + file + " --out " + dir + "/j2 -j 2");
  ASSERT_EQ(two.exit_code, 0) << two.output;
  const std::vector<std::string> a = WithoutWallTimes(dir + "/j1/results.csv");
  const std::vector<std::string> b = WithoutWallTimes(dir + "/j2/results.csv");
  ASSERT_EQ(a.size(), 13u);  // the header and 12 runs
  EXPECT_EQ(a, b);
  EXPECT_EQ(a[0],
            "index,pushes[0].force[2],controller.Kq,pushes[0].link,max_position_error_m,"
            "final_joint_error_norm_rad,passed,failed_checks,reflexes,trajectory_hash,status");
  // Grid order: the first parameter varies slowest; every run ran to its end; the runs differ.
  EXPECT_EQ(a[1].substr(0, 22), "0,-20.0,0.0,link_4,0.0");
  EXPECT_EQ(a[12].substr(0, 19), "11,20.0,5.0,link_6,");
  std::set<std::string> hashes;
  for (std::size_t i = 1; i < a.size(); ++i) {
    EXPECT_NE(a[i].find(",ok"), std::string::npos) << a[i];
    hashes.insert(a[i].substr(a[i].rfind(',', a[i].rfind(',') - 1)));
  }
  EXPECT_EQ(hashes.size(), 12u);
  const std::string summary = Read(dir + "/j2/summary.json");
  EXPECT_NE(summary.find("\"runs\": 12"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"pass_rate\""), std::string::npos);
  EXPECT_NE(summary.find("\"worst_runs\""), std::string::npos);
  // The figures: a heat map and a pass map over force and K_q (by link), a line against force.
  std::size_t pngs = 0;
  for (const auto& entry : fs::directory_iterator(dir + "/j2/figures")) {
    pngs += entry.path().extension() == ".png" && fs::file_size(entry.path()) > 1000;
  }
  EXPECT_EQ(pngs, 3u);
  // A second sweep into the same folder is refused; --resume with nothing left runs nothing.
  const auto again = RunHrisim("sweep " + file + " --out " + dir + "/j1");
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.output.find("already holds a sweep"), std::string::npos) << again.output;
  const auto nothing = RunHrisim("sweep " + file + " --out " + dir + "/j1 --resume --no-figures");
  EXPECT_EQ(nothing.exit_code, 0) << nothing.output;
  EXPECT_NE(nothing.output.find("0 runs on"), std::string::npos) << nothing.output;
}

TEST(SweepCommand, ResumeAfterAKillGivesTheSameResults) {
  const std::string dir = Dir("resume");
  const std::string file = Write(dir, "sweep.yaml", std::string(kShortBase) + R"(parameters:
  - {path: "pushes[0].force[2]", uniform: [-30, 30]}
  - {path: controller.Kq, choice: [0.0, 5.0]}
  - {path: robot.model_mass_error, normal: {mean: 0, sd: 0.05}}
mode: random
count: 40
seed: 11
)");
  const auto whole = RunHrisim("sweep " + file + " --out " + dir + "/whole -j 2 --no-figures");
  ASSERT_EQ(whole.exit_code, 0) << whole.output;
  const std::string cut = dir + "/cut";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(HRISIM_BINARY, HRISIM_BINARY, "sweep", file.c_str(), "--out", cut.c_str(), "-j", "1",
          "--no-figures", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Killed once half of the runs have their result (the 20 left take far longer than a poll).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (ResultFiles(cut) < 20 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  const std::size_t before = ResultFiles(cut);
  ASSERT_GE(before, 20u);
  ASSERT_LT(before, 40u) << "the sweep ended before it was killed";
  // Its worker dies with it (PR_SET_PDEATHSIG): no result appears later.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(ResultFiles(cut), before);
  const auto resumed = RunHrisim("sweep " + file + " --out " + cut + " --resume -j 2 --no-figures");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find(std::to_string(40 - before) + " runs on"), std::string::npos)
      << resumed.output;
  EXPECT_EQ(WithoutWallTimes(cut + "/results.csv"), WithoutWallTimes(dir + "/whole/results.csv"));
  // A random sweep's draws stay in their bounds.
  const std::vector<std::string> rows = Lines(Read(cut + "/results.csv"));
  ASSERT_EQ(rows.size(), 41u);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const std::string force = rows[i].substr(rows[i].find(',') + 1);
    const double f = std::stod(force);
    EXPECT_GE(f, -30.0);
    EXPECT_LT(f, 30.0);
  }
}

TEST(SweepCommand, ShowReproducesTheRun) {
  const std::string dir = Dir("show");
  const std::string file = Write(dir, "sweep.yaml", TwelveRuns());
  const auto sweep = RunHrisim("sweep " + file + " --out " + dir + "/out -j 2 --no-figures");
  ASSERT_EQ(sweep.exit_code, 0) << sweep.output;
  const std::vector<std::string> rows = Lines(Read(dir + "/out/results.csv"));
  const std::string row = rows.at(1 + 7);  // run 7: force 10, K_q 5, link_6
  const std::vector<std::string> cells = [&] {
    std::vector<std::string> c;
    std::istringstream in(row);
    for (std::string cell; std::getline(in, cell, ',');) c.push_back(cell);
    return c;
  }();
  ASSERT_EQ(cells.size(), 12u) << row;
  EXPECT_EQ(cells[1] + " " + cells[2] + " " + cells[3], "10.0 5.0 link_6");
  const auto shown = RunHrisim("sweep " + file + " --show 7 > " + dir + "/run7.yaml");
  ASSERT_EQ(shown.exit_code, 0) << shown.output;
  const auto run = RunHrisim("run " + dir + "/run7.yaml --no-figures --out " + dir + "/run7");
  ASSERT_TRUE(run.exit_code == 0 || run.exit_code == 1) << run.output;
  const std::string summary = Read(dir + "/run7/summary.json");
  EXPECT_NE(summary.find("\"trajectory_hash\": \"" + cells[9] + "\""), std::string::npos)
      << summary << "\nrow: " << row;
  EXPECT_EQ(run.exit_code == 0, cells[6] == "true");
  const auto beyond = RunHrisim("sweep " + file + " --show 12");
  EXPECT_EQ(beyond.exit_code, 2);
  EXPECT_NE(beyond.output.find("run 12 does not exist; the sweep has 12 runs"), std::string::npos)
      << beyond.output;
}

TEST(SweepCommand, ARunPastItsTimeoutIsARow) {
  const std::string dir = Dir("timeout");
  // 2 s of sim time (1000 ticks) take far more than the 0.01 s timeout.
  const std::string file = Write(dir, "sweep.yaml", R"(base: case1
set: {duration: 2.0, trajectory: {}, pushes: []}
parameters:
  - {path: controller.Kq, values: [0.0, 5.0]}
timeout: 0.01
)");
  const auto result = RunHrisim("sweep " + file + " --out " + dir + "/out -j 1 --no-figures");
  EXPECT_EQ(result.exit_code, 1) << result.output;
  const std::vector<std::string> rows = Lines(Read(dir + "/out/results.csv"));
  ASSERT_EQ(rows.size(), 3u);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_NE(rows[i].find(",timeout,"), std::string::npos) << rows[i];
  }
  EXPECT_NE(result.output.find("2 did not run to their end"), std::string::npos) << result.output;
}

TEST(SweepCommand, ACrashedRunIsARowAndTheSweepGoesOn) {
  const std::string dir = Dir("crash");
  const std::string file = Write(dir, "sweep.yaml", std::string(kShortBase) + R"(parameters:
  - {path: controller.Kq, values: [0.0, 1.0, 2.0, 5.0]}
)");
  const std::string out = dir + "/out";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(HRISIM_BINARY, HRISIM_BINARY, "sweep", file.c_str(), "--out", out.c_str(), "-j", "1",
          "--no-figures", static_cast<char*>(nullptr));
    _exit(127);
  }
  // The sweep's first worker, which is handed run 0 as it starts, dies of SIGSEGV.
  const std::string children =
      "/proc/" + std::to_string(pid) + "/task/" + std::to_string(pid) + "/children";
  pid_t worker = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (worker == 0 && std::chrono::steady_clock::now() < deadline) {
    std::ifstream(children) >> worker;
    if (worker == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_GT(worker, 0);
  kill(worker, SIGSEGV);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::vector<std::string> rows = Lines(Read(out + "/results.csv"));
  ASSERT_EQ(rows.size(), 5u);
  // Run 0 crashed (or, on a machine slow enough that the worker finished it before the signal,
  // the run it had then); every other run ran to its end.
  int crashed = 0, ok = 0;
  std::size_t crashed_run = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (rows[i].find(",crashed,") != std::string::npos) {
      ++crashed;
      crashed_run = i - 1;
    }
    ok += rows[i].find(",ok,") != std::string::npos;
  }
  EXPECT_EQ(crashed, 1);
  EXPECT_EQ(ok, 3);
  const std::string run = Read(out + "/runs/00000" + std::to_string(crashed_run) + ".json");
  EXPECT_NE(run.find("its worker died of signal 11"), std::string::npos) << run;
}

TEST(SweepCommand, BadSweepFilesExitTwoNamingTheKey) {
  const std::string dir = Dir("bad");
  const std::string two_pushes = R"(base: case1
set:
  pushes: [{start: 1.0, duration: 1.0, link: link_4, force: [0, 0, 10]},
           {start: 3.0, duration: 1.0, link: link_6, force: [0, 10, 0]}]
parameters:
)";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {two_pushes + R"(  - {path: "pushes[0].force[2]", values: [-20.0, 20.0]}
  - {path: controller.Kq, values: [0.0, 5.0]}
  - {path: "pushes[3].start", values: [1.0]}
)",
       "parameters[2].path: pushes[3] does not exist; the base has 2 pushes"},
      {two_pushes + "  - {path: \"pushes[0].force[3]\", values: [1.0]}\n",
       "parameters[0].path: pushes[0].force[3] does not exist; pushes[0].force has 3 items"},
      {two_pushes + "  - {path: controller.Kq, values: [1.0, -2.0]}\n",
       "parameters[0] (run 1, controller.Kq = -2.0): controller.Kq: -2 must be >= 0"},
      {two_pushes + "  - {path: controller.Kqq, values: [1.0]}\n",
       "controller.Kqq: unknown key (did you mean 'Kq'?)"},
      {two_pushes + "  - {path: \"pushes[0].force[0]\", values: [200.0]}\n",
       "parameters[0] (run 0, pushes[0].force[0] = 200.0): pushes[0].force: norm 200.2"},
      {two_pushes + "  - {path: \"pushes[0.start\", values: [1.0]}\n",
       "parameters[0].path: 'pushes[0.start' is not a key path"},
      {two_pushes + "  - {path: controller.Kq, range: {start: 0, stop: 1}}\n",
       "parameters[0].range: give either 'step' or 'count'"},
      {two_pushes + "  - {path: controller.Kq, uniform: [0, 1]}\n",
       "parameters[0]: a random draw (uniform, normal, choice) needs mode: random"},
      {two_pushes + "  - {path: controller.Kq, values: [1]}\ncollect: [max_error]\n",
       "collect[0]: 'max_error' is not a figure of a run"},
      {two_pushes + "  - {path: controller.Kq, values: [1]}\nmode: random\n",
       "mode: a random sweep needs count and seed"},
      {"base: case7\nparameters:\n  - {path: controller.Kq, values: [1]}\n",
       "base: 'case7' is neither a file next to the sweep file"},
      {"base: case1\nparameters:\n  - {path: duration.x, values: [1]}\n",
       "parameters[0].path: duration is the value '26.0', not a mapping"},
      {"base: case1\nparamters: []\n", "paramters: unknown key (did you mean 'parameters'?)"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string file = Write(dir, "bad" + std::to_string(i) + ".yaml", cases[i].first);
    const auto result = RunHrisim("sweep " + file + " --out " + dir + "/out" + std::to_string(i));
    EXPECT_EQ(result.exit_code, 2) << result.output;
    EXPECT_NE(result.output.find(cases[i].second), std::string::npos)
        << "case " << i << ": " << result.output;
    EXPECT_FALSE(fs::exists(dir + "/out" + std::to_string(i))) << "case " << i;
  }
  const auto missing = RunHrisim("sweep " + dir + "/none.yaml --out " + dir + "/o");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("cannot open"), std::string::npos) << missing.output;
  const auto lonely = RunHrisim("sweep --wait");
  EXPECT_EQ(lonely.exit_code, 2);
  EXPECT_NE(lonely.output.find("--wait goes with --collect"), std::string::npos) << lonely.output;
}

}  // namespace
