// hrisim's bags against the strict rosbag2 reader (tests/support/rosbag2_strict.h: the rules of
// rosbag2's Humble, Iron and Jazzy sources, docs/ROS2.md): a run's bag and a live session's pass
// with storage schema version 4 and metadata version 6, every message in play order; and each rule
// the reader checks fails a bag that breaks it.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "hrisim/hri/reports/bag.h"
#include "hrisim/hri/reports/recorder.h"
#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/hri/simulation/topics.h"
#include "rosbag2_strict.h"

namespace hrisim::hri {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

fs::path TempDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("hrisim_bag_format_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

std::string Joined(const std::vector<std::string>& problems) {
  std::string out;
  for (const std::string& p : problems) out += "\n  " + p;
  return out;
}

// The bag of a whole `hrisim run` of ideal_tracking (14 s), through RunBag.
fs::path RunRecording(const std::string& name, long& ticks, double& period) {
  const fs::path dir = TempDir(name);
  const Scenario scenario = LoadScenarioFile(ResolveAssetPath("scenarios/ideal_tracking.yaml"));
  RunBag bag(dir.string(), false, "test", scenario);
  Session session(scenario);
  RunMetrics metrics(scenario);
  while (!session.done()) {
    session.Tick();
    metrics.Add(session.last());
    bag.Record(session.last());
  }
  bag.Close(metrics.ticks, metrics.trajectory_hash_value());
  ticks = metrics.ticks;
  period = scenario.control_period;
  return dir;
}

bool Has(const test::StrictBag& bag, const std::string& text) {
  for (const std::string& p : bag.problems) {
    if (p.find(text) != std::string::npos) return true;
  }
  return false;
}

std::string DbOf(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".db3") return e.path().string();
  }
  return "";
}

void Sql(const fs::path& dir, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(DbOf(dir).c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
  const std::string why = error ? error : "";
  sqlite3_free(error);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << sql << ": " << why;
}

void EditMetadata(const fs::path& dir, const std::string& from, const std::string& to) {
  std::ifstream in(dir / "metadata.yaml");
  std::stringstream text;
  text << in.rdbuf();
  in.close();
  const std::string edited = std::regex_replace(text.str(), std::regex(from), to);
  ASSERT_NE(edited, text.str()) << from;
  std::ofstream(dir / "metadata.yaml") << edited;
}

TEST(BagFormat, ARunsBagPassesTheStrictReaderWithItsEndPlayedLast) {
  long ticks = 0;
  double period = 0.0;
  const fs::path dir = RunRecording("run", ticks, period);
  const test::StrictBag bag = test::ReadStrictRosbag2(dir.string());
  EXPECT_TRUE(bag.problems.empty()) << Joined(bag.problems);
  EXPECT_EQ(bag.schema_version, kBagStorageSchemaVersion);
  EXPECT_EQ(bag.metadata_version, kBagMetadataVersion);
  EXPECT_EQ(bag.custom_data.at("ticks"), std::to_string(ticks));
  EXPECT_EQ(bag.custom_data.at("exact"), "true");
  // 14 s at 100 Hz from t = 0: 1401 joint states, the session first, the end last, at the sim
  // time of the last tick (not the tick count as nanoseconds).
  ASSERT_EQ(bag.messages.size(), 1403u);
  EXPECT_EQ(bag.messages.front().topic, topics::kSession.ros);
  EXPECT_EQ(bag.messages.back().topic, topics::kInputs.ros);
  const RecordedInput end = cdr::DecodeInput(bag.messages.back().data, "end");
  EXPECT_EQ(end.entry.input.kind, SessionInput::Kind::kEnd);
  EXPECT_EQ(end.entry.tick, ticks);
  EXPECT_EQ(bag.messages.back().timestamp,
            std::llround(static_cast<double>(ticks - 1) * period * 1e9));
  EXPECT_EQ(bag.messages.back().timestamp, bag.messages[bag.messages.size() - 2].timestamp);
  EXPECT_EQ(bag.messages.back().timestamp, 14000000000);
  fs::remove_all(dir);
}

TEST(BagFormat, ALiveSessionsBagPassesTheStrictReaderInPlayOrder) {
  const fs::path dir = TempDir("live");
  {
    LiveSession live(LoadScenarioFile(ResolveAssetPath("scenarios/case1.yaml")));
    LiveBag bag(live, dir.string(), false, "test");
    live.Start(/*realtime=*/false);
    auto wait_sim = [&](double t) {
      for (int i = 0; i < 60000 && live.Latest()->sim_time < t; ++i)
        std::this_thread::sleep_for(1ms);
    };
    wait_sim(0.5);
    Push p;
    p.link = "link_4";
    p.force = Eigen::Vector3d(0, 0, -10);
    p.duration = 0.3;
    p.start = -1.0;
    p.source = PushSource::kDds;
    p.client_id = "dds/a";
    EXPECT_EQ(live.SubmitPush(p).verdict, PushVerdict::kAccepted);
    live.SetPaused(true);
    std::this_thread::sleep_for(30ms);
    live.SetPaused(false);
    wait_sim(1.0);
    live.Reset();
    for (int i = 0; i < 30000 && live.Latest()->segment != 1; ++i) std::this_thread::sleep_for(1ms);
    wait_sim(0.2);
    live.Stop();
    bag.Stop();
  }
  const test::StrictBag bag = test::ReadStrictRosbag2(dir.string());
  EXPECT_TRUE(bag.problems.empty()) << Joined(bag.problems);
  for (const auto& topic : {topics::kJointStates, topics::kToolWrench, topics::kStatus,
                            topics::kInputs, topics::kSession}) {
    EXPECT_EQ(bag.topic_types.at(topic.ros), topic.type);
  }
  // The inputs in play order: their (segment, tick) never go back, and the end comes last.
  std::vector<std::pair<std::uint64_t, long>> order;
  std::string last_kind;
  for (const test::StrictMessage& m : bag.messages) {
    if (m.topic != topics::kInputs.ros) continue;
    const RecordedInput in = cdr::DecodeInput(m.data, "input");
    order.emplace_back(in.entry.segment, in.entry.tick);
    last_kind = SessionInputKindName(in.entry.input.kind);
  }
  ASSERT_GE(order.size(), 5u);  // push, pause, resume, swap, end
  EXPECT_TRUE(std::is_sorted(order.begin(), order.end()));
  EXPECT_EQ(last_kind, "end");
  EXPECT_EQ(bag.custom_data.at("segments"), "2");
  fs::remove_all(dir);
}

// Each rule fails a bag that breaks it, with the rule named.
TEST(BagFormat, TheStrictReaderRefusesWhatRosbag2WouldNotReadWhole) {
  long ticks = 0;
  double period = 0.0;
  const fs::path dir = RunRecording("rules", ticks, period);
  const fs::path copy = TempDir("rules_copy");
  auto fresh = [&] {
    fs::remove_all(copy);
    fs::copy(dir, copy);
  };
  fresh();
  Sql(copy, "DROP TABLE schema");
  EXPECT_TRUE(Has(test::ReadStrictRosbag2(copy.string()), "reads the file as schema version 2"));
  fresh();
  Sql(copy, "UPDATE schema SET schema_version = 3");
  EXPECT_TRUE(Has(test::ReadStrictRosbag2(copy.string()), "schema version 3, expected 4"));
  fresh();
  Sql(copy, "DROP TABLE metadata");
  EXPECT_TRUE(Has(test::ReadStrictRosbag2(copy.string()), "table metadata missing"));
  fresh();
  Sql(copy, "ALTER TABLE topics DROP COLUMN type_description_hash");
  EXPECT_TRUE(Has(test::ReadStrictRosbag2(copy.string()), "topics.type_description_hash missing"));
  fresh();
  Sql(copy, "DELETE FROM message_definitions WHERE topic_type = 'hrisim_msgs/msg/SessionInput'");
  EXPECT_TRUE(Has(test::ReadStrictRosbag2(copy.string()), "0 message_definitions rows"));
  fresh();
  Sql(copy,
      "UPDATE message_definitions SET encoded_message_definition = 'std_msgs/Header header\n"
      "string[] name' WHERE topic_type = 'sensor_msgs/msg/JointState'");
  EXPECT_TRUE(Has(test::ReadStrictRosbag2(copy.string()), "which has no MSG: section"));
  fresh();
  // The end stamped with the tick count as nanoseconds: a player would play it first.
  Sql(copy, "UPDATE messages SET timestamp = " + std::to_string(ticks) +
                " WHERE id = (SELECT max(id) FROM messages)");
  EXPECT_TRUE(Has(test::ReadStrictRosbag2(copy.string()), "plays before message"));
  fresh();
  EditMetadata(copy, "  version: 6", "  version: 5");
  EXPECT_TRUE(Has(test::ReadStrictRosbag2(copy.string()), "custom_data is read from version 6"));
  fresh();
  EditMetadata(copy, "  custom_data:\n(    .*\n)*", "");
  EXPECT_TRUE(Has(test::ReadStrictRosbag2(copy.string()), "custom_data missing"));
  fresh();
  EditMetadata(copy, "  message_count: 1403", "  message_count: 1402");
  EXPECT_TRUE(Has(test::ReadStrictRosbag2(copy.string()), "message_count 1402"));
  fs::remove_all(copy);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace hrisim::hri
