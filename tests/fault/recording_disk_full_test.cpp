// `hrisim demo --record` into a folder that fills up: a real tmpfs of 128 KiB (mount(2), as root;
// skipped otherwise). The recording stops with the reason in the status ("stopped: ... full"),
// the live session goes on (sim time keeps growing, the demo stops cleanly with exit 0), and the
// bag's database file is readable, intact and holds the messages of its complete transactions.
#include <sqlite3.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "demo_util.h"

namespace hrisim::fault {
namespace {

namespace fs = std::filesystem;

TEST(RecordingDiskFull, TheRecordingStopsWithItsReasonAndTheSessionGoesOn) {
  char name[] = "/tmp/hrisim_bag_full_XXXXXX";
  ASSERT_NE(mkdtemp(name), nullptr) << std::strerror(errno);
  const fs::path dir = name;
  if (mount("tmpfs", dir.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, "size=131072") != 0) {
    const std::string why = std::strerror(errno);
    fs::remove_all(dir);
    GTEST_SKIP() << "mount -t tmpfs not permitted: " << why;
  }
  const fs::path bag = dir / "bag";
  {
    Demo demo(74, {"case1", "--no-render", "--record", bag.string()});
    ASSERT_TRUE(demo.started()) << demo.Output();
    std::string recording;
    double sim_at_failure = 0.0;
    const auto start = Clock::now();
    while (Seconds(start) < 90.0) {
      const std::optional<json> status = demo.Status();
      if (status && status->contains("recording")) {
        recording = (*status)["recording"].get<std::string>();
        if (recording.rfind("stopped:", 0) == 0) {
          sim_at_failure = (*status)["sim_time"].get<double>();
          break;
        }
      }
      Sleep(0.1);
    }
    std::printf("after %.1f s, at sim time %.3f s: recording \"%s\"\n", Seconds(start),
                sim_at_failure, recording.c_str());
    ASSERT_EQ(recording.rfind("stopped:", 0), 0u) << recording;
    EXPECT_NE(recording.find("full"), std::string::npos) << recording;
    Sleep(1.0);
    const std::optional<json> later = demo.Status();
    ASSERT_TRUE(later);
    const double sim_later = (*later)["sim_time"].get<double>();
    std::printf("1 s later: sim time %.3f s, mode %s\n", sim_later,
                (*later)["mode"].get<std::string>().c_str());
    // 1.0 s measured in the second after the failure; a stalled session gives 0.
    EXPECT_GT(sim_later, sim_at_failure + 0.3) << "the session stalled with its recording";
    EXPECT_EQ((*later)["mode"], "running");
    EXPECT_EQ(demo.Stop(), 0) << demo.Output();
    std::printf("%s", demo.Output().c_str());
  }
  // The database: intact, with what its complete transactions hold.
  std::string db_path;
  for (const auto& entry : fs::directory_iterator(bag)) {
    if (entry.path().extension() == ".db3") db_path = entry.path().string();
  }
  ASSERT_FALSE(db_path.empty());
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  auto scalar = [db](const char* sql) {
    sqlite3_stmt* stmt = nullptr;
    std::string value;
    if (sqlite3_prepare_v2(db, sql, -1, &stmt, nullptr) == SQLITE_OK &&
        sqlite3_step(stmt) == SQLITE_ROW && sqlite3_column_text(stmt, 0) != nullptr) {
      value = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
    }
    sqlite3_finalize(stmt);
    return value;
  };
  EXPECT_EQ(scalar("PRAGMA integrity_check"), "ok");
  const std::string messages = scalar("SELECT COUNT(*) FROM messages");
  const std::string joint_states = scalar(
      "SELECT COUNT(*) FROM messages m JOIN topics t ON m.topic_id = t.id WHERE t.name = "
      "'/hrisim/joint_states'");
  std::printf("the full bag's database: %s messages, %s joint states, %ju bytes\n",
              messages.c_str(), joint_states.c_str(),
              static_cast<std::uintmax_t>(fs::file_size(db_path)));
  EXPECT_GT(std::stol(joint_states), 50);
  sqlite3_close(db);
  EXPECT_EQ(umount2(dir.c_str(), MNT_DETACH), 0) << std::strerror(errno);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace hrisim::fault
