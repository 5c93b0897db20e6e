// Recording and replay: a live session on the Bullet plant, driven from this thread with pushes
// (two clients, one ended early), a pause, a teleoperation take-over with targets and twists, the
// operator leaving, and a reset, recorded by LiveBag; the bag read back replays bit-identically
// (the recording's trajectory hash), each recorded session turned into a scenario reproduces its
// own hash when run, and bags that are cut short, corrupt, from another robot or of a newer
// format are refused with what is wrong. Also the journal's loss count when its reader falls
// behind.
#include "hrisim/hri/reports/replay.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "hrisim/hri/reports/bag.h"
#include "hrisim/hri/simulation/live_session.h"
#include "run_command.h"

namespace hrisim::hri {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

fs::path TempDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("hrisim_replay_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

Scenario Case1() { return LoadScenarioFile(ResolveAssetPath("scenarios/case1.yaml")); }

bool WaitFor(const std::function<bool()>& done, double timeout) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(1ms);
  }
  return done();
}

// Waits until the live session has simulated `t` s (sim time of its current session).
void WaitSim(const LiveSession& live, double t) {
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->sim_time >= t; }, 60.0)) << "sim time " << t;
}

Push LivePush(const std::string& client, const std::string& link, const Eigen::Vector3d& force,
              double duration) {
  Push p;
  p.link = link;
  p.force = force;
  p.duration = duration;
  p.start = -1.0;
  p.source = PushSource::kDds;
  p.client_id = client;
  return p;
}

// Records a live session of case1 as fast as the sim thread goes, with every kind of input.
fs::path RecordLiveSession(const std::string& name) {
  const fs::path bag_dir = TempDir(name);
  LiveSession live(Case1());
  LiveBag bag(live, bag_dir.string(), false, "test");
  live.Start(/*realtime=*/false);
  WaitSim(live, 1.5);
  EXPECT_EQ(live.SubmitPush(LivePush("dds/a", "link_4", {0, 12, 0}, 1.0)).verdict,
            PushVerdict::kAccepted);
  EXPECT_EQ(live.SubmitPush(LivePush("viewer/b", "link_3", {0, 0, 8}, 3.0)).verdict,
            PushVerdict::kAccepted);
  WaitSim(live, 2.0);
  live.EndClient("viewer/b");  // the drag released early
  live.SetPaused(true);
  std::this_thread::sleep_for(50ms);
  live.SetPaused(false);
  WaitSim(live, 2.5);
  TeleopSample target;
  target.kind = TeleopSample::Kind::kTarget;
  target.client_id = "dds/op";
  target.source = PushSource::kDds;
  target.position = live.Latest()->tool_pose.translation() + Eigen::Vector3d(0.03, 0.02, 0.02);
  EXPECT_EQ(live.SubmitTeleop(target).verdict, TeleopVerdict::kAccepted);
  WaitSim(live, 3.0);
  TeleopSample twist;
  twist.kind = TeleopSample::Kind::kTwist;
  twist.client_id = "dds/op";
  twist.source = PushSource::kDds;
  twist.linear = Eigen::Vector3d(0.0, -0.05, 0.0);
  twist.angular = Eigen::Vector3d(0.0, 0.0, 0.1);
  twist.tool_frame = true;
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(live.SubmitTeleop(twist).verdict, TeleopVerdict::kAccepted);
    std::this_thread::sleep_for(5ms);
  }
  WaitSim(live, 3.5);
  live.EndTeleopClient("dds/op");
  WaitSim(live, 4.0);
  live.Reset();
  EXPECT_TRUE(WaitFor([&] { return live.Latest()->segment == 1; }, 30.0));
  WaitSim(live, 0.5);
  EXPECT_EQ(live.SubmitPush(LivePush("dds/a", "tool", {5, 0, 0}, 0.2)).verdict,
            PushVerdict::kAccepted);
  WaitSim(live, 1.0);
  live.Stop();
  bag.Stop();
  return bag_dir;
}

// Each recorded session of `rec`, written as a scenario and run as `hrisim run` runs it, gives
// that session's hash and passes its expect block.
void ExpectSessionsBecomeScenarios(const Recording& rec) {
  std::vector<RunMetrics> metrics;
  Replayer replayer(rec);
  replayer.Run([&](const Session& s, std::size_t) { metrics.emplace_back(s.scenario()); },
               [&](const Session& s, std::size_t k) { metrics[k].Add(s.last()); }, nullptr);
  ASSERT_TRUE(rec.trajectory_hash.has_value());
  EXPECT_EQ(TrajectoryHash::Hex(replayer.trajectory_hash()),
            TrajectoryHash::Hex(*rec.trajectory_hash));
  for (std::size_t k = 0; k < rec.segments.size(); ++k) {
    const std::string yaml = ScenarioFromSegment(rec.segments[k], metrics[k], 0.1, "test");
    const Scenario scenario = ParseScenario(yaml);
    Session session(scenario);
    RunMetrics run(scenario);
    while (!session.done()) {
      session.Tick();
      run.Add(session.last());
    }
    std::printf("  session %zu: %ld ticks (%.3f s of a %.0f s scenario), hash %s, run %s\n", k,
                rec.segments[k].ticks, static_cast<double>(rec.segments[k].ticks - 1) * 0.002,
                scenario.duration, metrics[k].trajectory_hash().c_str(),
                run.trajectory_hash().c_str());
    EXPECT_EQ(run.ticks, rec.segments[k].ticks) << "session " << k;
    EXPECT_EQ(run.trajectory_hash(), metrics[k].trajectory_hash()) << "session " << k << "\n"
                                                                   << yaml;
    for (const Check& c : run.Checks()) {
      EXPECT_TRUE(c.passed) << "session " << k << ": " << c.name << " " << c.value;
    }
  }
}

// FNV-1a against its published test vectors, the trajectory hash against FNV-1a over the same
// bytes laid out by hand, and one ulp of any of a tick's 14 numbers gives another hash.
TEST(TrajectoryHash, KnownAnswersAndOneUlpChangesIt) {
  EXPECT_EQ(Fnv1a(nullptr, 0), 0xcbf29ce484222325ull);
  EXPECT_EQ(Fnv1a("a", 1), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(Fnv1a("foobar", 6), 0x85944171f73967e8ull);
  EXPECT_EQ(TrajectoryHash::Hex(0xcbf29ce484222325ull), "cbf29ce484222325");
  EXPECT_EQ(TrajectoryHash::Hex(0x1ull), "0000000000000001");

  control::Vector7 q, dq;
  for (int i = 0; i < 7; ++i) {
    q[i] = 0.1 * (i + 1);
    dq[i] = -0.01 * (i + 1);
  }
  TrajectoryHash hash;
  hash.Add(q, dq);
  hash.Add(dq, q);
  unsigned char bytes[4 * 56];
  std::memcpy(bytes, q.data(), 56);
  std::memcpy(bytes + 56, dq.data(), 56);
  std::memcpy(bytes + 112, dq.data(), 56);
  std::memcpy(bytes + 168, q.data(), 56);
  EXPECT_EQ(hash.value(), Fnv1a(bytes, sizeof bytes));

  std::set<std::uint64_t> seen{hash.value()};
  for (int k = 0; k < 14; ++k) {
    control::Vector7 q1 = q, dq1 = dq;
    double& x = k < 7 ? q1[k] : dq1[k - 7];
    x = std::nextafter(x, 1e300);
    TrajectoryHash changed;
    changed.Add(q1, dq1);
    changed.Add(dq, q);
    EXPECT_TRUE(seen.insert(changed.value()).second) << "number " << k;
  }
  TrajectoryHash swapped;  // the order of the ticks counts
  swapped.Add(dq, q);
  swapped.Add(q, dq);
  EXPECT_NE(swapped.value(), hash.value());
}

TEST(Replay, ALiveSessionReplaysBitIdenticallyAndItsSessionsBecomeScenarios) {
  const fs::path bag_dir = RecordLiveSession("live");
  const Recording rec = LoadRecording(bag_dir.string());
  ASSERT_EQ(rec.segments.size(), 2u);
  ASSERT_TRUE(rec.trajectory_hash.has_value());
  EXPECT_TRUE(rec.exact);
  std::map<std::string, int> kinds;
  for (const RecordedSegment& s : rec.segments) {
    for (const JournalEntry& e : s.inputs) ++kinds[SessionInputKindName(e.input.kind)];
  }
  for (const char* kind :
       {"push", "end_client", "pause", "resume", "target", "twist", "teleop_stop"}) {
    EXPECT_GE(kinds[kind], 1) << kind;
  }
  EXPECT_EQ(kinds["push"], 3);
  EXPECT_EQ(kinds["twist"], 5);

  std::vector<RunMetrics> metrics;
  Replayer replayer(rec);
  replayer.Run([&](const Session& s, std::size_t) { metrics.emplace_back(s.scenario()); },
               [&](const Session& s, std::size_t k) { metrics[k].Add(s.last()); }, nullptr);
  EXPECT_EQ(TrajectoryHash::Hex(replayer.trajectory_hash()),
            TrajectoryHash::Hex(*rec.trajectory_hash));
  long ticks = 0;
  for (const RecordedSegment& s : rec.segments) ticks += s.ticks;
  EXPECT_EQ(replayer.ticks(), ticks);
  std::printf(
      "live recording: %ld ticks in %zu sessions, %d pushes, %d twists; replay hash %s = "
      "recorded %s\n",
      replayer.ticks(), rec.segments.size(), kinds["push"], kinds["twist"],
      TrajectoryHash::Hex(replayer.trajectory_hash()).c_str(),
      TrajectoryHash::Hex(*rec.trajectory_hash).c_str());
  // The pushes moved the arm: the replay is not the scripted run.
  EXPECT_GT(metrics[0].max_push_force, 11.9);

  ExpectSessionsBecomeScenarios(rec);
  fs::remove_all(bag_dir);
}

// Sessions that cross their scenario's end, in every phase a live session can end in: case 1 (its
// drives folded) paused, then holding after its end with a push, restarted by the loop; the restart
// driven into the middle box by two elbow pushes until a reflex stops it, and recorded on in the
// reflex; after a reset, taken over by a target, still under teleoperation past the scenario's end,
// and paused when the recording stops.
TEST(Replay, SessionsThatCrossTheirEndInAnyPhaseBecomeScenarios) {
  const fs::path bag_dir = TempDir("phases");
  // With the rotors folded into their links (the heavier arm) the task law's compensation against
  // the box saturates joint 3; the geared arm rides the same pushes out (touch_test).
  std::string text = Case1().source_text;
  text.replace(text.find("\nrobot:\n"), 8, "\nrobot:\n  drive_model: folded\n");
  Scenario scenario = ParseScenario(text);
  ASSERT_EQ(scenario.robot.drive_model, hrisim::control::DriveModel::kFolded);
  LiveSession live(scenario);
  live.SetLoop(true, 0.5);
  LiveBag bag(live, bag_dir.string(), false, "test");
  live.Start(/*realtime=*/false);
  WaitSim(live, 1.5);
  live.SetPaused(true);
  std::this_thread::sleep_for(50ms);
  live.SetPaused(false);
  WaitSim(live, 26.1);  // past the end: holding
  EXPECT_TRUE(live.Latest()->finished);
  EXPECT_EQ(live.SubmitPush(LivePush("dds/a", "link_4", {0, 12, 0}, 0.2)).verdict,
            PushVerdict::kAccepted);
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->segment == 1; }, 60.0));  // the loop restarted
  WaitSim(live, 6.0);
  EXPECT_EQ(live.SubmitPush(LivePush("dds/b", "link_4", {40, 0, 0}, 2.5)).verdict,
            PushVerdict::kAccepted);
  WaitSim(live, 9.5);
  EXPECT_EQ(live.SubmitPush(LivePush("dds/b", "link_4", {40, 0, 0}, 2.0)).verdict,
            PushVerdict::kAccepted);
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->reflex.has_value(); }, 60.0));
  const double reflex_time = live.Latest()->reflex->t;
  WaitSim(live, reflex_time + 0.5);  // recorded on in the reflex
  live.Reset();
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->segment == 2; }, 30.0));
  WaitSim(live, 1.0);
  TeleopSample target;
  target.kind = TeleopSample::Kind::kTarget;
  target.client_id = "dds/op";
  target.source = PushSource::kDds;
  target.position = Eigen::Vector3d(0.5, 0.0, 0.35);
  EXPECT_EQ(live.SubmitTeleop(target).verdict, TeleopVerdict::kAccepted);
  WaitSim(live, 26.5);  // past the end under teleoperation (it never finishes)
  EXPECT_FALSE(live.Latest()->finished);
  live.SetPaused(true);  // and it ends paused
  ASSERT_TRUE(WaitFor([&] { return live.Latest()->mode == SessionMode::kPaused; }, 10.0));
  live.Stop();
  bag.Stop();
  // A clean stop leaves the database and its metadata, no SQLite journal.
  std::vector<std::string> files;
  for (const fs::directory_entry& e : fs::directory_iterator(bag_dir)) {
    files.push_back(e.path().extension() == ".db3" ? "*.db3" : e.path().filename().string());
  }
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, (std::vector<std::string>{"*.db3", "metadata.yaml"}));

  const Recording rec = LoadRecording(bag_dir.string());
  ASSERT_EQ(rec.segments.size(), 3u);
  std::printf(
      "recording with a pause, a hold after the end, a loop restart, a reflex at %.3f s "
      "and teleoperation past the end:\n",
      reflex_time);
  EXPECT_GT(static_cast<double>(rec.segments[0].ticks) * scenario.control_period, 26.1);
  EXPECT_GT(static_cast<double>(rec.segments[2].ticks) * scenario.control_period, 26.5);
  ExpectSessionsBecomeScenarios(rec);
  fs::remove_all(bag_dir);
}

// A recording of `hrisim run`-like ticks: a short ideal scenario through RunBag.
fs::path RunRecording(const std::string& name) {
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
  return dir;
}

std::string DbFile(const fs::path& dir) {
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == ".db3") return entry.path().string();
  }
  return "";
}

std::string LoadError(const fs::path& dir) {
  try {
    LoadRecording(dir.string());
  } catch (const BagError& e) {
    return e.what();
  }
  return "";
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

// A recording of format 1 carries hashes from the older basis (kFormat1HashBasis): it is still
// read as made with this robot, and its replay is hashed from that basis, while the hashes of
// format 2 differ.
TEST(Replay, AFormat1RecordingIsCheckedWithItsOwnHashBasis) {
  const fs::path dir = RunRecording("format1");
  const Recording now = LoadRecording(dir.string());
  EXPECT_EQ(now.format, kRecordingFormat);
  TrajectoryHash old(kFormat1HashBasis);
  Replayer replayer(now);
  replayer.Run(
      nullptr, [&](const Session& s, std::size_t) { old.Add(s.last().q, s.last().dq); }, nullptr);
  ASSERT_EQ(replayer.trajectory_hash(), *now.trajectory_hash);
  EXPECT_NE(old.value(), *now.trajectory_hash);
  const std::string urdf = now.segments[0].scenario->robot.urdf;
  EXPECT_NE(FileHash(urdf, kFormat1HashBasis), FileHash(urdf));
  // The same run as format 1 wrote it.
  EditMetadata(dir, "hrisim_recording: \"[0-9]+\"", "hrisim_recording: \"1\"");
  EditMetadata(dir, "robot_urdf_hash: \"[0-9a-f]+\"",
               "robot_urdf_hash: \"" + FileHash(urdf, kFormat1HashBasis) + "\"");
  const Recording format1 = LoadRecording(dir.string());  // the robot check takes the old basis
  EXPECT_EQ(format1.format, 1);
  Replayer again(format1);  // and so does the replay's hash, compared with the recorded one
  again.Run(nullptr, nullptr, nullptr);
  EXPECT_EQ(again.trajectory_hash(), old.value());
  fs::remove_all(dir);
}

TEST(Replay, BadRecordingsAreRefusedWithWhatIsWrong) {
  const fs::path good = RunRecording("good");
  const Recording rec = LoadRecording(good.string());
  ASSERT_EQ(rec.segments.size(), 1u);
  Replayer replayer(rec);
  replayer.Run(nullptr, nullptr, nullptr);
  EXPECT_EQ(replayer.trajectory_hash(), *rec.trajectory_hash);

  auto copy = [&good](const std::string& name) {
    const fs::path dir = TempDir(name);
    fs::create_directories(dir);
    for (const auto& entry : fs::directory_iterator(good)) {
      fs::copy_file(entry.path(), dir / entry.path().filename());
    }
    return dir;
  };
  struct Case {
    std::string name;
    std::function<void(const fs::path&)> damage;
    std::string expected;  // in the message
  };
  const std::vector<Case> cases = {
      {"truncated",
       [](const fs::path& dir) {
         const std::string db = DbFile(dir);
         fs::resize_file(db, fs::file_size(db) / 2);
       },
       "corrupt|malformed|not a database"},
      {"corrupt",
       [](const fs::path& dir) {
         std::fstream f(DbFile(dir), std::ios::in | std::ios::out | std::ios::binary);
         f.seekp(static_cast<std::streamoff>(fs::file_size(DbFile(dir)) / 3));
         const std::string junk(4096, '\x5a');
         f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
       },
       "corrupt|malformed|not a database|cut short|not a little-endian"},
      {"not_sqlite",
       [](const fs::path& dir) { std::ofstream(DbFile(dir), std::ios::trunc) << "hello"; },
       "not a database|corrupt"},
      {"other_robot",
       [](const fs::path& dir) {
         EditMetadata(dir, "robot_urdf_hash: \"[0-9a-f]+\"",
                      "robot_urdf_hash: \"0123456789abcdef\"");
       },
       "recorded with another robot: lwr4.urdf with URDF hash 0123456789abcdef"},
      {"newer",
       [](const fs::path& dir) {
         EditMetadata(dir, "hrisim_recording: \"2\"", "hrisim_recording: \"3\"");
       },
       "recorded in format 3 by hrisim test, newer than the formats this hrisim reads \\(1..2\\)"},
      {"no_metadata", [](const fs::path& dir) { fs::remove(dir / "metadata.yaml"); },
       "metadata.yaml: missing"},
      {"not_hrisim",
       [](const fs::path& dir) { EditMetadata(dir, "  custom_data:\n(    .*\n)*", ""); },
       "not an hrisim recording"},
  };
  for (const Case& c : cases) {
    const fs::path dir = copy(c.name);
    c.damage(dir);
    const std::string error = LoadError(dir);
    std::printf("%s: %s\n", c.name.c_str(), error.c_str());
    EXPECT_TRUE(std::regex_search(error, std::regex(c.expected))) << c.name << ": " << error;
    fs::remove_all(dir);
  }
  EXPECT_TRUE(std::regex_search(LoadError(good / "nowhere"), std::regex("not a folder")));
  fs::remove_all(good);
}

// The replay's report of a recording: replay.json as `hrisim replay` writes it, and its exit code.
struct ReplayReport {
  int exit_code = -1;
  std::string output, json;
};
ReplayReport ReplayCommand(const fs::path& bag, const std::string& name) {
  const fs::path out = TempDir(name);
  ReplayReport r;
  const hrisim::testing::CommandResult c = hrisim::testing::RunHrisim(
      "replay " + bag.string() + " --out " + out.string() + " --no-figures");
  r.exit_code = c.exit_code;
  r.output = c.output;
  std::ifstream in(out / "replay.json");
  std::stringstream text;
  text << in.rdbuf();
  r.json = text.str();
  fs::remove_all(out);
  return r;
}

// A recording whose journal lost inputs is marked `exact: false` in its metadata, and the replay
// reports it (`recording_exact`): here 41 pauses and resumes at one tick, into a journal that
// holds 8. They change no tick, so the replay is still identical; only the flag tells.
TEST(Replay, ARecordingThatLostInputsIsNotExact) {
  const fs::path bag_dir = TempDir("lost");
  {
    LiveSession live(LoadScenarioFile(ResolveAssetPath("scenarios/ideal_tracking.yaml")));
    live.EnableJournal(8);  // LiveBag's own (32768) is not made once a journal exists
    LiveBag bag(live, bag_dir.string(), false, "test");
    for (int i = 0; i < 40; ++i) live.SetPaused(i % 2 == 0);
    live.SetPaused(false);  // all queued before the sim thread starts: its first tick takes them
    live.Start(/*realtime=*/false);
    ASSERT_TRUE(
        WaitFor([&] { return live.journal_lost() > 0 && live.Latest()->sim_time > 0.5; }, 30.0));
    live.Stop();
    std::printf("journal: %llu inputs lost\n",
                static_cast<unsigned long long>(live.journal_lost()));
    bag.Stop();
  }
  const BagReader reader(bag_dir.string());
  ASSERT_TRUE(reader.custom().count("exact"));
  EXPECT_EQ(reader.custom().at("exact"), "false");
  ASSERT_TRUE(reader.custom().count("inputs"));
  EXPECT_LT(std::stoi(reader.custom().at("inputs")), 41 + 1);  // the 41 and the end: some lost
  const Recording rec = LoadRecording(bag_dir.string());
  EXPECT_FALSE(rec.exact);
  const ReplayReport replay = ReplayCommand(bag_dir, "lost_out");
  std::printf("hrisim replay exited %d:\n%s%s", replay.exit_code, replay.output.c_str(),
              replay.json.c_str());
  EXPECT_NE(replay.json.find("\"recording_exact\": false"), std::string::npos) << replay.json;
  fs::remove_all(bag_dir);
}

// A bag stopped while its session still runs has no end: `exact: false` and no trajectory hash;
// the replay reports it, cannot compare, and exits 1 saying why.
TEST(Replay, ARecordingStoppedBeforeItsSessionIsNotExact) {
  const fs::path bag_dir = TempDir("unended");
  {
    LiveSession live(LoadScenarioFile(ResolveAssetPath("scenarios/ideal_tracking.yaml")));
    LiveBag bag(live, bag_dir.string(), false, "test");
    live.Start(/*realtime=*/false);
    WaitSim(live, 0.5);
    bag.Stop();  // before the session's end reaches the journal
    live.Stop();
  }
  const BagReader reader(bag_dir.string());
  EXPECT_EQ(reader.custom().at("exact"), "false");
  EXPECT_EQ(reader.custom().count("trajectory_hash"), 0u);
  const Recording rec = LoadRecording(bag_dir.string());
  EXPECT_FALSE(rec.exact);
  EXPECT_FALSE(rec.trajectory_hash.has_value());
  const ReplayReport replay = ReplayCommand(bag_dir, "unended_out");
  EXPECT_EQ(replay.exit_code, 1) << replay.output;
  EXPECT_NE(replay.output.find("the recording has no hash (it did not end normally)"),
            std::string::npos)
      << replay.output;
  EXPECT_NE(replay.json.find("\"recording_exact\": false"), std::string::npos) << replay.json;
  EXPECT_NE(replay.json.find("\"identical\": false"), std::string::npos) << replay.json;
  fs::remove_all(bag_dir);
}

// An input of a bag beyond the bounds of live inputs is refused naming its field: a replay (and
// the scenario it becomes) never applies what no live session admits.
TEST(Replay, InputsBeyondTheLiveBoundsAreRefusedByField) {
  auto error = [](const SessionInput& in) {
    JournalEntry e;
    e.tick = 5;
    e.input = in;
    try {
      cdr::DecodeInput(cdr::Input(e, ""), "m");
    } catch (const BagError& err) {
      return std::string(err.what());
    }
    return std::string();
  };
  SessionInput push;
  push.kind = SessionInput::Kind::kPush;
  push.push.duration = 1.0;
  push.push.force = {90.0, 120.0, 0.0};  // 150 N: the clamp's limit
  EXPECT_EQ(error(push), "");
  push.push.force = {90.0, 120.0, 1.0};
  EXPECT_EQ(error(push).rfind("m: push_force: norm 150.003 N is above 150 N", 0), 0u)
      << error(push);
  push.push.force = {0.0, 0.0, 0.0};
  push.push.point = {0.0, 0.0, 0.31};
  EXPECT_EQ(error(push).rfind("m: push_point: norm 0.31 m is above 0.3 m", 0), 0u);
  push.push.point = {0.0, 0.0, 0.0};
  push.push.duration = 0.0;
  EXPECT_EQ(error(push).rfind("m: push_duration: 0 s is outside (0, 5] s", 0), 0u);
  push.push.duration = 1.0;
  push.push.start = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(error(push).rfind("m: push_start: must be finite", 0), 0u);

  SessionInput target;
  target.kind = SessionInput::Kind::kTarget;
  target.values = {0.5, 0.0, 0.4, 0.0, 0.0, 0.0, 0.0};  // (0, 0, 0, 0): keep the orientation
  EXPECT_EQ(error(target), "");
  target.values[3] = 1e-300;  // no rotation, though its norm underflows to 0
  EXPECT_NE(error(target).find("values: the orientation (w, x, y, z) must be all zero (keep it) "
                               "or of norm within 0.01 of 1; its norm is 0"),
            std::string::npos)
      << error(target);
  target.values = {3.5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0};
  EXPECT_NE(error(target).find("values: norm 3.5 m is above 3 m"), std::string::npos);

  SessionInput twist;
  twist.kind = SessionInput::Kind::kTwist;
  twist.values = {0.1, 0.0, 0.0, 0.0, 0.0, 7.0, 0.0};
  EXPECT_NE(error(twist).find("values: norm 7 rad/s is above 6.28319 rad/s"), std::string::npos)
      << error(twist);
  twist.values[5] = 0.1;
  twist.hold = -0.1;
  EXPECT_NE(error(twist).find("hold: -0.1 s is outside (0, 5] s"), std::string::npos);
}

// A session of a scenario that has `inputs` of its own (one written by --to-scenario, run live
// again) becomes a scenario with both: the recorded inputs of a tick before the scenario's own of
// that tick, as the live session applied them, and none past the last tick.
TEST(Replay, AScenariosOwnInputsStayInTheScenarioItsSessionBecomes) {
  const std::string text = R"(name: own_inputs
duration: 1.0
plant: ideal
robot:
  initial_q: [0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0]
inputs:
  - {t: 0.0101, take_control: true}
  - {t: 0.02, target: {id: 7, position: [0.5, 0.0, 0.4]}}
  - {t: 0.5, teleop_stop: true}
)";
  RecordedSegment segment;
  segment.scenario = std::make_shared<const Scenario>(ParseScenario(text));
  segment.ticks = 100;  // 0.2 s: the teleop_stop at 0.5 s acted on none
  JournalEntry twist;
  twist.tick = 5;  // the same tick as the scenario's take_control (0.0101 s / 2 ms rounds to 5)
  twist.input.kind = SessionInput::Kind::kTwist;
  twist.input.values = {0.0, 0.05, 0.0, 0.0, 0.0, 0.0, 0.0};
  twist.input.teleop_id = 3;
  segment.inputs.push_back(twist);
  JournalEntry pause = twist;
  pause.tick = 20;
  pause.input = SessionInput{};
  pause.input.kind = SessionInput::Kind::kPause;
  segment.inputs.push_back(pause);
  const RunMetrics metrics(*segment.scenario);
  const Scenario back = ParseScenario(ScenarioFromSegment(segment, metrics, 0.1, "test"));
  ASSERT_EQ(back.inputs.size(), 3u);
  EXPECT_EQ(back.inputs[0].input.kind, SessionInput::Kind::kTwist);
  EXPECT_EQ(back.inputs[0].input.teleop_id, 3u);
  EXPECT_EQ(back.inputs[1].input.kind, SessionInput::Kind::kTakeControl);
  EXPECT_EQ(std::lround(back.inputs[1].t / 0.002), 5);  // at its tick's time, 0.01 s
  EXPECT_EQ(back.inputs[2].input.kind, SessionInput::Kind::kTarget);
  EXPECT_EQ(back.inputs[2].input.teleop_id, 7u);
  EXPECT_DOUBLE_EQ(back.inputs[2].input.values[0], 0.5);
}

TEST(Replay, AJournalWhoseReaderFallsBehindCountsWhatItLost) {
  Scenario scenario = LoadScenarioFile(ResolveAssetPath("scenarios/ideal_tracking.yaml"));
  LiveSession live(scenario);
  live.EnableJournal(8);
  live.Start(/*realtime=*/false);
  for (int i = 0; i < 40; ++i) live.SetPaused(i % 2 == 0);
  live.SetPaused(false);
  ASSERT_TRUE(WaitFor([&] { return live.journal_lost() >= 33; }, 10.0)) << live.journal_lost();
  live.Stop();
  JournalEntry entry;
  int kept = 0;
  while (live.PopJournal(entry)) ++kept;
  EXPECT_EQ(kept, 8);  // the queue's capacity: the end could not be kept either
  EXPECT_EQ(live.journal_lost(), 41u + 1u - 8u);
}

}  // namespace
}  // namespace hrisim::hri
