// `hrisim compare` as a user runs it: the table and the CSV of every run, and what they must show
// of the laws (the paper's law yields at the elbow more than a stiff joint PD and keeps the tool
// closer), and bad arguments refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "run_command.h"

namespace {

using hrisim::testing::RunHrisim;

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  return cells;
}

// DIR/comparison.csv: its columns by name and its rows split into cells.
struct ComparisonCsv {
  std::vector<std::string> header;
  std::map<std::string, int> column;
  std::vector<std::vector<std::string>> rows;
};
ComparisonCsv ReadComparison(const std::string& dir) {
  ComparisonCsv out;
  std::ifstream csv(dir + "/comparison.csv");
  std::string line;
  std::getline(csv, line);
  out.header = Split(line);
  for (std::size_t i = 0; i < out.header.size(); ++i) {
    out.column[out.header[i]] = static_cast<int>(i);
  }
  while (std::getline(csv, line)) out.rows.push_back(Split(line));
  return out;
}

TEST(CompareCommand, TwoLawsOnTheIdealPlant) {
  const std::string out = ::testing::TempDir() + "/hrisim_compare_test";
  std::filesystem::remove_all(out);
  const auto result = RunHrisim(
      "compare --plant ideal --law null_space_compliance --law "
      "joint_impedance -j 2 --no-figures --out " +
      out + " 2>&1");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("22 runs (2 laws, 1 plants)"), std::string::npos) << result.output;
  const ComparisonCsv csv = ReadComparison(out);
  ASSERT_FALSE(csv.header.empty());
  ASSERT_EQ(csv.header[0], "plant");
  const std::map<std::string, int>& column = csv.column;
  // run -> law -> row
  std::map<std::string, std::map<std::string, std::vector<std::string>>> rows;
  int count = 0;
  for (const std::vector<std::string>& cells : csv.rows) {
    ASSERT_GE(cells.size(), csv.header.size() - 1);
    EXPECT_EQ(cells[0], "ideal");
    rows[cells[1]][cells[2]] = cells;
    ++count;
  }
  EXPECT_EQ(count, 22);
  ASSERT_EQ(rows.size(), 11u);  // 3 case studies and 8 pushes
  const auto value = [&](const std::string& run, const std::string& law, const std::string& key) {
    return std::stod(rows.at(run).at(law).at(column.at(key)));
  };
  for (const char* run : {"elbow 20 N step", "elbow 50 N step", "elbow 50 N half-sine"}) {
    // Null-space compliance: the elbow gives way (0.7 mm/N measured against 0.28 for the joint
    // PD) while the tool moves a quarter as far (7.6 mm against 27.7 mm at 50 N).
    EXPECT_GT(value(run, "null_space_compliance", "yield_mm_per_n"),
              1.5 * value(run, "joint_impedance", "yield_mm_per_n"))
        << run;
    EXPECT_LT(value(run, "null_space_compliance", "max_error_during_mm"),
              0.5 * value(run, "joint_impedance", "max_error_during_mm"))
        << run;
  }
  // Every case study passes the paper's 20 mm bound under its law on the ideal plant.
  for (const char* run : {"case1", "case2", "case3"}) {
    EXPECT_LT(value(run, "null_space_compliance", "max_error_during_mm"), 20.0) << run;
  }
  std::ifstream md(out + "/comparison.md");
  std::stringstream table;
  table << md.rdbuf();
  EXPECT_NE(table.str().find("**ideal plant**"), std::string::npos);
  EXPECT_NE(table.str().find("| elbow 50 N step |"), std::string::npos);
}

// The shipped external controller, in its own process over DDS in lockstep with the run's matched
// joint gains, computes the same law as the built-in joint impedance: every run on Bullet (the
// case studies and the push set) has the built-in's trajectory, bit for bit.
TEST(CompareCommand, TheExternalExampleReproducesTheBuiltInJointImpedance) {
  const std::string out = ::testing::TempDir() + "/hrisim_compare_external_test";
  std::filesystem::remove_all(out);
  const auto result = RunHrisim(
      "compare --plant bullet --law joint_impedance --law external --domain 98 --no-figures "
      "--out " +
      out + " 2>&1");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("22 runs (2 laws, 1 plants)"), std::string::npos) << result.output;
  const ComparisonCsv csv = ReadComparison(out);
  ASSERT_TRUE(csv.column.count("trajectory_hash"));
  ASSERT_TRUE(csv.column.count("reflex"));
  const std::size_t hash = static_cast<std::size_t>(csv.column.at("trajectory_hash"));
  const std::size_t reflex = static_cast<std::size_t>(csv.column.at("reflex"));
  std::map<std::string, std::map<std::string, std::string>> hashes, reflexes;  // run -> law ->
  for (const std::vector<std::string>& cells : csv.rows) {
    ASSERT_GT(cells.size(), std::max(hash, reflex));
    EXPECT_EQ(cells.back(), "\"\"") << "the run failed: " << cells[1] << ", " << cells[2];
    hashes[cells[1]][cells[2]] = cells[hash];
    reflexes[cells[1]][cells[2]] = cells[reflex];
  }
  ASSERT_EQ(hashes.size(), 11u);
  for (const auto& [run, by_law] : hashes) {
    ASSERT_EQ(by_law.size(), 2u) << run;
    EXPECT_EQ(by_law.at("external").size(), 16u) << run;
    EXPECT_EQ(by_law.at("external"), by_law.at("joint_impedance")) << run;
    // The same reflexes too (the stiff joint PD runs the tool into case 1's and case 2's box).
    EXPECT_EQ(reflexes[run]["external"], reflexes[run]["joint_impedance"]) << run;
  }
}

TEST(CompareCommand, BadArgumentsAreNamed) {
  auto result = RunHrisim("compare --law pid 2>&1");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.output.find("--law"), std::string::npos) << result.output;
  result = RunHrisim("compare --plant mujoco 2>&1");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.output.find("--plant"), std::string::npos) << result.output;
  result = RunHrisim("compare --law external --domain 300 2>&1");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.output.find("--domain"), std::string::npos) << result.output;
  result = RunHrisim("compare -j 0 2>&1");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.output.find("--jobs"), std::string::npos) << result.output;
}

}  // namespace
