// libFuzzer: the bag reader of `hrisim replay` (BagReader, LoadRecording and the CDR decoders of
// hri/src/reports/bag_cdr.cpp) on untrusted bags. Two kinds of input:
// - a bag's files, parts separated by kSeparator: metadata.yaml's text, then messages, each a tag
//   byte and its CDR payload ('s' /hrisim/session, 'i' /hrisim/inputs, 'j' /hrisim/joint_states,
//   'T' "name<TAB>type" adds a topic of any type first), written into a database of rosbag2's
//   layout (the bag writer's tables); or 'D' and a whole .db3 file's bytes, written as they are.
//   Only a BagError may come out (what `hrisim replay` catches: exit 2). Every payload also goes to
//   the decoders directly. A recording that is accepted has its sessions in order, inputs within
//   the bounds of live inputs, and each session becomes a scenario (`--to-scenario`) that parses
//   back to the same inputs.
// - 'R' and a stream of live inputs (pushes and teleoperation samples through their admissions,
//   as a live session takes them, and the other kinds): each admitted input must encode and decode
//   unchanged and the session must become a scenario that parses back to the same inputs, since a
//   replay and `hrisim run` of that scenario take exactly what the live session took.
// HRISIM_FUZZ_VERBOSE=1 prints why each refused bag was refused.
#include <fuzzer/FuzzedDataProvider.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "fuzzed_number.h"
#include "hrisim/hri/reports/bag.h"
#include "hrisim/hri/reports/recorder.h"
#include "hrisim/hri/reports/replay.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/push.h"
#include "hrisim/hri/simulation/teleop_input.h"

namespace {

namespace fs = std::filesystem;
using hrisim::hri::AdmittedPush;
using hrisim::hri::BagError;
using hrisim::hri::JournalEntry;
using hrisim::hri::SessionInput;
using Kind = hrisim::hri::SessionInput::Kind;

constexpr std::string_view kSeparator = "\n--8<--\n";

void Require(bool ok, const char* what, const std::string& detail = {}) {
  if (!ok) {
    std::fprintf(stderr, "fuzz_bag: invariant violated: %s %s\n", what, detail.c_str());
    std::abort();
  }
}

// A folder of this process for the bag (tmpfs when there is one), removed at exit.
const fs::path& Scratch() {
  static const fs::path dir = [] {
    const fs::path base = fs::is_directory("/dev/shm") ? "/dev/shm" : fs::temp_directory_path();
    const fs::path d = base / ("hrisim-fuzz-bag-" + std::to_string(getpid()));
    fs::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(Scratch(), ec);
    });
    return d;
  }();
  return dir;
}

// A small scenario on the ideal plant with the shipped robot; its text is what a bag would hold.
const hrisim::hri::Scenario& TinyScenario() {
  static const hrisim::hri::Scenario s = hrisim::hri::ParseScenario(R"(name: fuzz_bag
duration: 1.0
plant: ideal
robot:
  initial_q: [0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0]
controller:
  Kgamma: 1.0e7
)");
  return s;
}

const hrisim::control::RobotModel& Model() {
  static const hrisim::control::RobotModel model =
      hrisim::control::RobotModel::FromUrdfFile(HRISIM_ASSETS_DIR "/lwr4/lwr4.urdf");
  return model;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <std::size_t N>
bool SameArray(const std::array<double, N>& a, const std::array<double, N>& b) {
  for (std::size_t i = 0; i < N; ++i) {
    if (!SameBits(a[i], b[i])) return false;
  }
  return true;
}

// The norms the readers take (Eigen's).
double Norm(const double* v, int n) {
  return n == 3 ? Eigen::Map<const Eigen::Vector3d>(v).norm()
                : Eigen::Map<const Eigen::Vector4d>(v).norm();
}

bool AllFinite(const double* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

// The bounds of live inputs (README, Limits), written out here on their own.
void CheckLiveBounds(const SessionInput& in, const std::string& where) {
  const double* v = in.values.data();
  switch (in.kind) {
    case Kind::kPush: {
      const AdmittedPush& p = in.push;
      Require(p.link_index >= 0 && p.link_index <= 6, "push link index 0..6", where);
      Require(AllFinite(p.point.data(), 3) && AllFinite(p.force.data(), 3) &&
                  AllFinite(p.torque.data(), 3) && std::isfinite(p.start) &&
                  std::isfinite(p.duration),
              "push values finite", where);
      Require(Norm(p.point.data(), 3) <= 0.3, "push point <= 0.3 m", where);
      Require(Norm(p.force.data(), 3) <= 150.0, "push force <= 150 N", where);
      Require(Norm(p.torque.data(), 3) <= 20.0, "push torque <= 20 N m", where);
      Require(p.duration > 0.0 && p.duration <= 5.0, "push duration in (0, 5] s", where);
      break;
    }
    case Kind::kTarget: {
      Require(AllFinite(v, 7), "target values finite", where);
      Require(Norm(v, 3) <= 3.0, "target within 3 m", where);
      const bool keep = v[3] == 0.0 && v[4] == 0.0 && v[5] == 0.0 && v[6] == 0.0;
      Require(keep || std::abs(Norm(v + 3, 4) - 1.0) <= 0.01, "target orientation unit or zero",
              where);
      break;
    }
    case Kind::kTwist:
      Require(AllFinite(v, 6) && std::isfinite(in.hold), "twist values finite", where);
      Require(Norm(v, 3) <= 2.0, "twist linear <= 2 m/s", where);
      Require(Norm(v + 3, 3) <= 2.0 * 3.14159265358979323846 * (1.0 + 1e-15),
              "twist angular <= 2 pi rad/s", where);
      Require(in.hold > 0.0 && in.hold <= 5.0, "twist hold in (0, 5] s", where);
      break;
    default:
      break;
  }
}

// What a scenario's `inputs` entry keeps of a recorded input (pause and resume are not kept).
bool SameInput(const SessionInput& a, const SessionInput& b) {
  if (a.kind != b.kind) return false;
  switch (a.kind) {
    case Kind::kPush: {
      const AdmittedPush &p = a.push, &q = b.push;
      const bool same_start = p.start < 0.0 ? q.start < 0.0 : SameBits(p.start, q.start);
      return p.id == q.id && p.client == q.client && p.link_index == q.link_index &&
             SameArray(p.point, q.point) && SameArray(p.force, q.force) &&
             SameArray(p.torque, q.torque) && same_start && SameBits(p.duration, q.duration) &&
             p.profile == q.profile && p.force_clamped == q.force_clamped &&
             p.torque_clamped == q.torque_clamped;
    }
    case Kind::kEndClient:
      return a.client == b.client;
    case Kind::kTarget: {
      // -0.0 in every orientation component reads as "keep the orientation", written without one.
      bool same = a.teleop_id == b.teleop_id;
      for (int i = 0; i < 3; ++i) same = same && SameBits(a.values[i], b.values[i]);
      const bool keep =
          a.values[3] == 0.0 && a.values[4] == 0.0 && a.values[5] == 0.0 && a.values[6] == 0.0;
      for (int i = 3; i < 7; ++i) {
        same = same && (keep ? b.values[i] == 0.0 : SameBits(a.values[i], b.values[i]));
      }
      return same;
    }
    case Kind::kTwist: {
      bool same =
          a.teleop_id == b.teleop_id && a.tool_frame == b.tool_frame && SameBits(a.hold, b.hold);
      for (int i = 0; i < 6; ++i) same = same && SameBits(a.values[i], b.values[i]);
      return same;
    }
    default:
      return true;
  }
}

// A recorded session written as a scenario (`hrisim replay --to-scenario`) parses, and its
// `inputs` are the session's inputs before its last tick, unchanged.
void CheckScenarioFromSegment(const hrisim::hri::RecordedSegment& segment) {
  const hrisim::hri::Scenario& scenario = *segment.scenario;
  // The format bounds a session's length (run_until <= duration + 3600 s); beyond, the written
  // scenario is refused by name, as it should be.
  const double run_time = static_cast<double>(segment.ticks) * scenario.control_period;
  if (!(run_time < scenario.duration + 3000.0)) return;
  const hrisim::hri::RunMetrics metrics(scenario);
  const std::string text = hrisim::hri::ScenarioFromSegment(segment, metrics, 0.1, "fuzz");
  hrisim::hri::Scenario back;
  try {
    back = hrisim::hri::ParseScenario(text);
  } catch (const hrisim::hri::ScenarioError& e) {
    Require(false, "a recorded session written as a scenario does not parse:", e.what());
  }
  // The recorded inputs that acted (before the last tick) and the scenario's own, merged by tick,
  // the recorded first within a tick (the live session applied them before the tick).
  const double dt = scenario.control_period;
  std::vector<const SessionInput*> kept;
  std::size_t j = 0;
  auto own_tick = [&](std::size_t k) { return std::lround(scenario.inputs[k].t / dt); };
  auto add_own_until = [&](long tick) {
    for (; j < scenario.inputs.size() && own_tick(j) < tick; ++j) {
      if (own_tick(j) < segment.ticks) kept.push_back(&scenario.inputs[j].input);
    }
  };
  for (const JournalEntry& e : segment.inputs) {
    if (e.tick >= segment.ticks || e.input.kind == Kind::kPause || e.input.kind == Kind::kResume) {
      continue;
    }
    add_own_until(e.tick);
    kept.push_back(&e.input);
  }
  add_own_until(std::numeric_limits<long>::max());
  Require(back.inputs.size() == kept.size(), "the scenario keeps every input",
          std::to_string(back.inputs.size()) + " of " + std::to_string(kept.size()));
  for (std::size_t i = 0; i < kept.size(); ++i) {
    Require(SameInput(*kept[i], back.inputs[i].input), "the scenario's input reads back unchanged",
            std::to_string(i));
    Require(std::lround(back.inputs[i].t / dt) < segment.ticks, "inputs before the last tick");
  }
}

void CheckRecording(const hrisim::hri::Recording& rec) {
  Require(!rec.segments.empty(), "a recording has a session");
  Require(rec.format >= 1 && rec.format <= hrisim::hri::kRecordingFormat, "format in range");
  Require(!rec.exact || rec.trajectory_hash.has_value(), "exact recordings have an end");
  for (std::size_t k = 0; k < rec.segments.size(); ++k) {
    const hrisim::hri::RecordedSegment& s = rec.segments[k];
    Require(s.scenario != nullptr && s.ticks >= 0, "session scenario, ticks");
    long last = 0;
    for (const JournalEntry& e : s.inputs) {
      Require(e.segment == k, "input of its session");
      Require(e.tick >= last && e.tick <= s.ticks, "inputs in tick order within the session");
      last = e.tick;
      Require(
          e.input.kind != Kind::kSwap && e.input.kind != Kind::kEnd && e.input.kind < Kind::kCount,
          "a session's inputs hold no swap or end");
      CheckLiveBounds(e.input, "(recorded)");
    }
    CheckScenarioFromSegment(s);
  }
}

std::vector<std::uint8_t> Bytes(std::string_view s) {
  return std::vector<std::uint8_t>(s.begin(), s.end());
}

void WriteFile(const fs::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Runs one SQL statement of the harness's own (aborts on failure: not the code under test).
void Exec(sqlite3* db, const char* sql) {
  Require(sqlite3_exec(db, sql, nullptr, nullptr, nullptr) == SQLITE_OK, "harness SQL:", sql);
}

// A .db3 file of rosbag2's layout (as BagWriter makes it) with the parts' topics and messages,
// made in memory: the reader's input without the writer's thread and journal.
std::string Database(const std::vector<std::string_view>& parts) {
  sqlite3* db = nullptr;
  Require(sqlite3_open(":memory:", &db) == SQLITE_OK, "harness database");
  Exec(db,
       "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
       "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
       "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp "
       "INTEGER NOT NULL, data BLOB NOT NULL);"
       "CREATE INDEX timestamp_idx ON messages (timestamp ASC);"
       "CREATE TABLE message_definitions(id INTEGER PRIMARY KEY, topic_type TEXT NOT NULL, "
       "encoding TEXT NOT NULL, encoded_message_definition TEXT NOT NULL, "
       "type_description_hash TEXT NOT NULL);");
  std::map<std::string, int> topics;
  auto topic = [&](const std::string& name, const std::string& type) {
    const auto found = topics.find(name);
    if (found != topics.end()) return found->second;
    const int id = static_cast<int>(topics.size()) + 1;
    sqlite3_stmt* stmt = nullptr;
    sqlite3_prepare_v2(db,
                       "INSERT INTO topics (id, name, type, serialization_format, "
                       "offered_qos_profiles) VALUES (?, ?, ?, 'cdr', '')",
                       -1, &stmt, nullptr);
    sqlite3_bind_int(stmt, 1, id);
    sqlite3_bind_text(stmt, 2, name.data(), static_cast<int>(name.size()), SQLITE_TRANSIENT);
    sqlite3_bind_text(stmt, 3, type.data(), static_cast<int>(type.size()), SQLITE_TRANSIENT);
    Require(sqlite3_step(stmt) == SQLITE_DONE, "harness topic");
    sqlite3_finalize(stmt);
    return topics[name] = id;
  };
  sqlite3_stmt* insert = nullptr;
  sqlite3_prepare_v2(db, "INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)", -1,
                     &insert, nullptr);
  for (std::size_t i = 1; i < parts.size(); ++i) {
    if (parts[i].empty()) continue;
    const std::string_view payload = parts[i].substr(1);
    int id = 0;
    switch (parts[i][0]) {
      case 's':
        id = topic("/hrisim/session", "std_msgs/msg/String");
        break;
      case 'i':
        id = topic("/hrisim/inputs", "hrisim_msgs/msg/SessionInput");
        break;
      case 'j':
        id = topic("/hrisim/joint_states", "sensor_msgs/msg/JointState");
        break;
      case 'T': {
        const std::size_t tab = payload.find('\t');
        if (tab != std::string_view::npos) {
          topic(std::string(payload.substr(0, tab)), std::string(payload.substr(tab + 1)));
        }
        break;
      }
      default:
        break;
    }
    if (id == 0) continue;
    sqlite3_reset(insert);
    sqlite3_bind_int(insert, 1, id);
    sqlite3_bind_int64(insert, 2, static_cast<sqlite3_int64>(i));
    sqlite3_bind_blob(insert, 3, payload.data(), static_cast<int>(payload.size()), SQLITE_STATIC);
    Require(sqlite3_step(insert) == SQLITE_DONE, "harness message");
  }
  sqlite3_finalize(insert);
  sqlite3_int64 size = 0;
  unsigned char* bytes = sqlite3_serialize(db, "main", &size, 0);
  Require(bytes != nullptr, "harness serialize");
  std::string file(reinterpret_cast<const char*>(bytes), static_cast<std::size_t>(size));
  sqlite3_free(bytes);
  sqlite3_close(db);
  return file;
}

void FuzzFiles(std::string_view data) {
  std::vector<std::string_view> parts;
  while (true) {
    const std::size_t at = data.find(kSeparator);
    parts.push_back(data.substr(0, at));
    if (at == std::string_view::npos) break;
    data.remove_prefix(at + kSeparator.size());
  }
  // The decoders alone, on every payload.
  for (std::size_t i = 1; i < parts.size(); ++i) {
    if (parts[i].empty()) continue;
    const std::vector<std::uint8_t> payload = Bytes(parts[i].substr(1));
    try {
      if (parts[i][0] == 'i') {
        const hrisim::hri::RecordedInput in = hrisim::hri::cdr::DecodeInput(payload, "input");
        Require(in.entry.input.kind < Kind::kCount && in.entry.tick >= 0, "decoded kind, tick");
        CheckLiveBounds(in.entry.input, "(decoded)");
      } else if (parts[i][0] == 's') {
        hrisim::hri::cdr::DecodeString(payload, "session");
      }
    } catch (const BagError&) {
    }
  }
  // The bag's files: the database and metadata.yaml.
  const fs::path dir = Scratch() / "bag";
  std::error_code ec;
  fs::remove_all(dir, ec);
  std::string_view raw;
  bool has_raw = false;
  for (std::size_t i = 1; i < parts.size(); ++i) {
    if (!parts[i].empty() && parts[i][0] == 'D') {
      raw = parts[i].substr(1);
      has_raw = true;
    }
  }
  fs::create_directories(dir);
  WriteFile(dir / "bag_0.db3", has_raw ? raw : Database(parts));
  if (parts[0] != "-") WriteFile(dir / "metadata.yaml", parts[0]);  // "-": none
  try {
    CheckRecording(hrisim::hri::LoadRecording(dir.string()));
  } catch (const BagError& e) {
    Require(std::strlen(e.what()) > 0, "a BagError says what is wrong");
    if (std::getenv("HRISIM_FUZZ_VERBOSE")) std::fprintf(stderr, "refused: %s\n", e.what());
  }
}

// Doubles as a peer may send them: any bit pattern, the edges of the limits, or plain.
double Number(FuzzedDataProvider& in) {
  static const double kSpecial[] = {0.0,
                                    -0.0,
                                    std::numeric_limits<double>::quiet_NaN(),
                                    1e154,
                                    150.0,
                                    150.00000001,
                                    20.0,
                                    0.3,
                                    0.30000001,
                                    5.0,
                                    3.0,
                                    2.0,
                                    1.0,
                                    0.995,
                                    1.005,
                                    6.283185307179586};
  return hrisim::fuzz::FuzzedNumber(in, kSpecial, 400.0);
}

Eigen::Vector3d Vector(FuzzedDataProvider& in) { return {Number(in), Number(in), Number(in)}; }

// A live session's inputs, through the admissions as LiveSession takes them.
void FuzzLiveInputs(FuzzedDataProvider& in) {
  static const char* kLinks[] = {"link_1", "link_4", "link_7", "tool", "link_0"};
  static const char* kClients[] = {"a", "b", "dds/1", "browser-1"};
  hrisim::hri::PushAdmission pushes(Model());
  hrisim::hri::TeleopAdmission teleop;
  hrisim::hri::RecordedSegment segment;
  segment.scenario = std::make_shared<const hrisim::hri::Scenario>(TinyScenario());
  long tick = 0;
  double now = 0.0;  // s, the admissions' clock
  for (int n = 0; n < 48 && in.remaining_bytes() > 0; ++n) {
    JournalEntry e;
    e.tick = tick;
    SessionInput& input = e.input;
    switch (in.ConsumeIntegralInRange<int>(0, 5)) {
      case 0: {  // a push from any source
        hrisim::hri::Push push;
        push.link = in.PickValueInArray(kLinks);
        push.client_id = in.PickValueInArray(kClients);
        push.point = Vector(in);
        push.force = Vector(in);
        push.torque = Vector(in);
        push.start = in.ConsumeBool() ? -1.0 : Number(in);
        push.duration = Number(in);
        push.profile = static_cast<hrisim::hri::PushProfile>(in.ConsumeIntegralInRange(0, 3));
        if (pushes.Admit(push, now, input.push).verdict != hrisim::hri::PushVerdict::kAccepted) {
          continue;
        }
        input.kind = Kind::kPush;
        break;
      }
      case 1: {  // a teleoperation sample, as LiveSession::SubmitTeleop journals it
        hrisim::hri::TeleopSample sample;
        sample.kind = static_cast<hrisim::hri::TeleopSample::Kind>(in.ConsumeIntegralInRange(0, 2));
        sample.client_id = in.PickValueInArray(kClients);
        sample.position = Vector(in);
        if (in.ConsumeBool()) {
          sample.orientation = {Number(in), Number(in), Number(in), Number(in)};
        }
        sample.linear = Vector(in);
        sample.angular = Vector(in);
        sample.tool_frame = in.ConsumeBool();
        const hrisim::hri::TeleopResult r = teleop.Admit(sample, now);
        if (r.verdict != hrisim::hri::TeleopVerdict::kAccepted) continue;
        if (sample.kind == hrisim::hri::TeleopSample::Kind::kTakeControl) {
          input.kind = Kind::kTakeControl;
        } else if (sample.kind == hrisim::hri::TeleopSample::Kind::kTarget) {
          input.kind = Kind::kTarget;
          for (int i = 0; i < 3; ++i) input.values[i] = sample.position[i];
          for (int i = 0; i < 4; ++i) input.values[3 + i] = sample.orientation[i];
        } else {
          input.kind = Kind::kTwist;
          for (int i = 0; i < 3; ++i) input.values[i] = sample.linear[i];
          for (int i = 0; i < 3; ++i) input.values[3 + i] = sample.angular[i];
        }
        input.teleop_id = r.id;
        input.tool_frame = sample.tool_frame;
        input.hold = teleop.limits().twist_hold;
        break;
      }
      case 2:
        input.kind = Kind::kEndClient;
        input.client = pushes.Forget(in.PickValueInArray(kClients));
        break;
      case 3:
        input.kind = in.ConsumeBool() ? Kind::kPause : Kind::kResume;
        break;
      case 4:
        input.kind = Kind::kTeleopStop;
        break;
      default:  // time passes
        tick += in.ConsumeIntegralInRange<long>(0, 60);
        now = static_cast<double>(tick) * 0.002;
        continue;
    }
    CheckLiveBounds(input, "(admitted)");
    const std::vector<std::uint8_t> bytes = hrisim::hri::cdr::Input(e, "");
    hrisim::hri::RecordedInput back;
    try {
      back = hrisim::hri::cdr::DecodeInput(bytes, "input");
    } catch (const BagError& err) {
      Require(false, "an admitted input does not read back:", err.what());
    }
    Require(back.entry.tick == e.tick && back.entry.segment == e.segment, "tick, segment back");
    Require(SameInput(input, back.entry.input), "an admitted input reads back unchanged");
    segment.inputs.push_back(back.entry);
  }
  segment.ticks = tick + 1;
  CheckScenarioFromSegment(segment);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  Model();
  TinyScenario();
  Scratch();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 0 && data[0] == 'R') {
    FuzzedDataProvider in(data + 1, size - 1);
    FuzzLiveInputs(in);
  } else {
    FuzzFiles(std::string_view(reinterpret_cast<const char*>(data), size));
  }
  return 0;
}
