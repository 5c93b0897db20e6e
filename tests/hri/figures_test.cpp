// WriteFigures: five valid PNGs from a synthetic log.csv (10 s at 2 ms, a push between 2 and 4 s,
// contact between 5 and 6 s), columns found by name in any order, and errors that name the file,
// the column or the line. Set HRISIM_KEEP_FIGURES=1 to keep the output under the temp dir.
#include "hrisim/hri/reports/figures.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using hrisim::hri::FigureOptions;
using hrisim::hri::WriteFigures;

std::vector<std::string> Header() {
  std::vector<std::string> h = {"t"};
  for (const char* prefix : {"q", "dq", "qd", "tau"}) {
    for (int j = 1; j <= 7; ++j) h.push_back(prefix + std::to_string(j));
  }
  for (const char* name : {"p_x", "p_y", "p_z", "pd_x", "pd_y", "pd_z", "quat_w", "quat_x",
                           "quat_y", "quat_z", "e_p_x", "e_p_y", "e_p_z", "e_o_geodesic"}) {
    h.push_back(name);
  }
  for (const char* prefix : {"e_q", "gamma", "tau_ext"}) {
    for (int j = 1; j <= 7; ++j) h.push_back(prefix + std::to_string(j));
  }
  for (const char* name : {"push_fx", "push_fy", "push_fz", "contact"}) h.push_back(name);
  return h;
}

// The value of column `name` at time t: sines, a push of 2 to 4 s, contact from 5 to 6 s.
double Value(const std::string& name, double t) {
  const bool push = t >= 2.0 && t < 4.0;
  const bool contact = t >= 5.0 && t < 6.0;
  if (name == "t") return t;
  if (name == "contact") return contact ? 1.0 : 0.0;
  if (name == "push_fx") return push ? 15.0 * std::sin(1.5707963267948966 * (t - 2.0)) : 0.0;
  if (name == "push_fy") return push ? -8.0 : 0.0;
  if (name == "push_fz") return 0.0;
  // The tool error grows during the push and decays after it.
  const double bump = t < 2.0 ? 0.0 : (t < 4.0 ? (t - 2.0) / 2.0 : std::exp(-3.0 * (t - 4.0)));
  if (name == "e_p_x") return 0.004 * bump + 2e-4 * std::sin(3.0 * t);
  if (name == "e_p_y") return -0.0025 * bump + 1e-4 * std::cos(5.0 * t);
  if (name == "e_p_z") return 1e-5 * std::sin(t);
  if (name == "e_o_geodesic") return 0.01 * bump + 0.001 * std::fabs(std::sin(t));
  for (int j = 1; j <= 7; ++j) {
    const std::string s = std::to_string(j);
    const double tau_ext = push ? -3.0 * std::sin(0.5 * j + t) - j : (contact ? 2.0 : 0.0);
    if (name == "e_q" + s) return 0.02 * bump * std::sin(j + 0.3 * t);
    if (name == "tau_ext" + s) return tau_ext;
    // The observer lags the ground truth: gamma tends to -tau_ext.
    if (name == "gamma" + s) return -tau_ext * (1.0 - std::exp(-20.0 * std::fmod(t, 1.0)));
  }
  return 0.1 * std::sin(t + static_cast<double>(name.size()));
}

// Writes DIR/log.csv with `columns` in that order, 10 s at 2 ms.
void WriteLog(const fs::path& dir, const std::vector<std::string>& columns) {
  fs::create_directories(dir);
  std::ofstream out(dir / "log.csv");
  for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i];
  out << "\n";
  for (int k = 0; k <= 5000; ++k) {
    const double t = 0.002 * k;
    for (std::size_t i = 0; i < columns.size(); ++i) {
      out << (i ? "," : "") << Value(columns[i], t);
    }
    out << "\n";
  }
}

class FiguresTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("hrisim_figures_test_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
  }
  void TearDown() override {
    if (std::getenv("HRISIM_KEEP_FIGURES") == nullptr) fs::remove_all(dir_);
  }
  static bool HaveGnuplot() { return std::system("gnuplot --version > /dev/null 2>&1") == 0; }

  // The message of the runtime_error WriteFigures throws, or "" when it does not throw.
  std::string ErrorOf() {
    try {
      WriteFigures(dir_.string(), FigureOptions{});
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  }

  void ExpectValidPngs(const std::vector<std::string>& files) {
    const std::vector<std::string> expected = {"position_error.png", "orientation_error.png",
                                               "joint_error.png", "observer.png", "push_force.png"};
    ASSERT_EQ(files.size(), expected.size());
    for (std::size_t i = 0; i < files.size(); ++i) {
      const fs::path png = files[i];
      EXPECT_EQ(png.filename().string(), expected[i]);
      EXPECT_EQ(png.parent_path(), dir_ / "figures");
      ASSERT_TRUE(fs::is_regular_file(png)) << png;
      EXPECT_GT(fs::file_size(png), 5000u) << png;
      std::ifstream in(png, std::ios::binary);
      std::string magic(8, '\0');
      in.read(magic.data(), 8);
      EXPECT_EQ(magic, std::string("\x89PNG\r\n\x1a\n", 8)) << png;
    }
  }

  fs::path dir_;
};

TEST_F(FiguresTest, WritesFivePngs) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  WriteLog(dir_, Header());
  FigureOptions options;
  options.title = "figures_test (push 2-4 s, contact 5-6 s)";
  const std::vector<std::string> files = WriteFigures(dir_.string(), options);
  ExpectValidPngs(files);
  // The script shades one push and one contact interval, at their times.
  std::ifstream in(dir_ / "figures" / "figures.gp");
  const std::string script((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(script.find("set object 1 rect from 2, graph 0 to 4, graph 1"), std::string::npos);
  EXPECT_NE(script.find("set object 2 rect from 5, graph 0 to 6, graph 1"), std::string::npos);
  EXPECT_EQ(script.find("set object 3 "), std::string::npos);
}

TEST_F(FiguresTest, FindsColumnsByNameInAnyOrder) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  std::vector<std::string> columns = Header();
  std::reverse(columns.begin(), columns.end());
  columns.push_back("extra_column");
  WriteLog(dir_, columns);
  FigureOptions options;
  options.position_rows[2] = true;
  ExpectValidPngs(WriteFigures(dir_.string(), options));
}

TEST_F(FiguresTest, MissingLogIsAnErrorNamingTheFile) {
  fs::create_directories(dir_);
  const std::string message = ErrorOf();
  EXPECT_NE(message.find((dir_ / "log.csv").string()), std::string::npos) << message;
}

TEST_F(FiguresTest, MissingColumnIsAnErrorNamingIt) {
  std::vector<std::string> columns = Header();
  columns.erase(std::find(columns.begin(), columns.end(), "gamma3"));
  WriteLog(dir_, columns);
  const std::string message = ErrorOf();
  EXPECT_NE(message.find("log.csv"), std::string::npos) << message;
  EXPECT_NE(message.find("'gamma3'"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(dir_ / "figures" / "position_error.png"));
}

TEST_F(FiguresTest, MalformedRowsAreErrorsNamingTheLine) {
  WriteLog(dir_, Header());
  {
    std::ofstream out(dir_ / "log.csv", std::ios::app);
    out << "10.002,1,2,3\n";
  }
  std::string message = ErrorOf();
  EXPECT_NE(message.find("log.csv line 5003"), std::string::npos) << message;

  const std::vector<std::string> columns = Header();
  std::ofstream out(dir_ / "log.csv", std::ios::trunc);
  for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i];
  out << "\n";
  for (std::size_t i = 0; i < columns.size(); ++i) {
    out << (i ? "," : "") << (columns[i] == "e_o_geodesic" ? "abc" : "0");
  }
  out << "\n";
  out.close();
  message = ErrorOf();
  EXPECT_NE(message.find("line 2, column 'e_o_geodesic'"), std::string::npos) << message;

  std::ofstream(dir_ / "log.csv", std::ios::trunc) << "t,e_p_x\n";
  EXPECT_NE(ErrorOf().find("log.csv"), std::string::npos);
}

TEST_F(FiguresTest, EmptyLogIsAnError) {
  const std::vector<std::string> columns = Header();
  fs::create_directories(dir_);
  std::ofstream out(dir_ / "log.csv");
  for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i];
  out << "\n";
  out.close();
  EXPECT_NE(ErrorOf().find("no data rows"), std::string::npos);
}

}  // namespace
