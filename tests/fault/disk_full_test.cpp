// `hrisim run` into an output folder that fills up: a real tmpfs of a chosen size (mount(2), as
// root), full while log.csv is written, while summary.json is written, while the figures are
// written. Each time: exit 2, a message naming the file and "No space left on device", and no
// summary.json (it is written last, atomically). With room enough the same run passes.
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "fault_util.h"

namespace hrisim::fault {
namespace {

namespace fs = std::filesystem;

const std::string kScenario = std::string(HRISIM_ASSETS_DIR) + "/scenarios/case1.yaml";

struct RunResult {
  int code = -1;
  std::string output;
};

RunResult HrisimRun(const fs::path& out, bool figures) {
  std::vector<std::string> argv = {HRISIM_BINARY, "run", kScenario, "--out", out.string()};
  if (!figures) argv.push_back("--no-figures");
  net::test::Child child(argv);
  RunResult run;
  run.code = child.Wait(120.0);
  run.output = child.Output();
  return run;
}

std::uintmax_t Pages(std::uintmax_t bytes) {
  const auto page = static_cast<std::uintmax_t>(sysconf(_SC_PAGESIZE));
  return (bytes + page - 1) / page;
}

class DiskFullTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char name[] = "/tmp/hrisim_disk_full_XXXXXX";
    ASSERT_NE(mkdtemp(name), nullptr) << std::strerror(errno);
    dir_ = name;
  }
  void TearDown() override {
    Unmount();
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  /// Mounts a tmpfs of `pages` pages on the folder (skips the test when not permitted).
  bool Mount(std::uintmax_t pages) {
    Unmount();
    const std::string options =
        "size=" + std::to_string(pages * static_cast<std::uintmax_t>(sysconf(_SC_PAGESIZE)));
    if (mount("tmpfs", dir_.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, options.c_str()) != 0) {
      error_ = std::strerror(errno);
      return false;
    }
    mounted_ = true;
    return true;
  }
  void Unmount() {
    if (mounted_ && umount2(dir_.c_str(), MNT_DETACH) != 0) {
      ADD_FAILURE() << "umount " << dir_ << ": " << std::strerror(errno);
    }
    mounted_ = false;
  }
  /// Checks the outcome of a run into a full folder.
  void ExpectRefused(const RunResult& run, const std::string& file) {
    EXPECT_EQ(run.code, 2) << run.output;
    EXPECT_NE(run.output.find("No space left on device"), std::string::npos) << run.output;
    EXPECT_NE(run.output.find(file), std::string::npos) << run.output;
    EXPECT_FALSE(fs::exists(out() / "summary.json")) << "a summary after a failed write";
    EXPECT_FALSE(fs::exists(out() / ".summary.json.tmp"));
    std::printf("%s\n", run.output.c_str());
  }
  fs::path out() const { return dir_ / "run"; }

  fs::path dir_;
  bool mounted_ = false;
  std::string error_;
};

TEST_F(DiskFullTest, FullWhileWritingTheLog) {
  if (!Mount(Pages(256 * 1024))) GTEST_SKIP() << "mount -t tmpfs not permitted: " << error_;
  ExpectRefused(HrisimRun(out(), true), "log.csv");
  EXPECT_LE(fs::file_size(out() / "log.csv"), 256u * 1024u);
}

TEST_F(DiskFullTest, FullAtTheSummaryOrTheFigures) {
  // The sizes of a complete run (the run is deterministic: the same log every time).
  const fs::path reference = dir_ / "reference";
  const RunResult ok = HrisimRun(reference, true);
  ASSERT_EQ(ok.code, 0) << ok.output;
  const std::uintmax_t log_pages = Pages(fs::file_size(reference / "log.csv"));
  const std::uintmax_t summary_pages = Pages(fs::file_size(reference / "summary.json"));
  std::uintmax_t total_pages = 0;
  for (const auto& entry : fs::recursive_directory_iterator(reference)) {
    if (entry.is_regular_file()) total_pages += Pages(entry.file_size());
  }
  const bool figures = fs::exists(reference / "figures" / "figures.gp");
  std::printf("complete run: log.csv %ju pages, summary.json %ju, all files %ju\n", log_pages,
              summary_pages, total_pages);
  fs::remove_all(reference);

  // Room for the log only: summary.json cannot be written.
  if (!Mount(log_pages)) GTEST_SKIP() << "mount -t tmpfs not permitted: " << error_;
  ExpectRefused(HrisimRun(out(), false), "summary.json");

  if (figures) {
    // Room for the log and a summary: the figures' data file cannot be written.
    ASSERT_TRUE(Mount(log_pages + summary_pages));
    ExpectRefused(HrisimRun(out(), true), "figures.gp");
    // Room for the log, the figures' data file and most of the pictures (8 pages short): gnuplot
    // fills the disk.
    ASSERT_TRUE(Mount(total_pages - 8));
    ExpectRefused(HrisimRun(out(), true), "figures");
  }

  // With room for everything the same run passes and writes its summary.
  ASSERT_TRUE(Mount(total_pages + 64));
  const RunResult fits = HrisimRun(out(), true);
  EXPECT_EQ(fits.code, 0) << fits.output;
  std::ifstream in(out() / "summary.json");
  const json summary = json::parse(in, nullptr, false);
  ASSERT_FALSE(summary.is_discarded());
  EXPECT_TRUE(summary["passed"].get<bool>());
}

}  // namespace
}  // namespace hrisim::fault
