#include "hrisim/hri/reports/bag.h"

#include <sqlite3.h>
#include <time.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include "hrisim/hri/simulation/topics.h"

namespace hrisim::hri {
namespace fs = std::filesystem;

struct BagWriter::Impl {
  struct Message {
    int topic;
    std::int64_t timestamp;
    std::vector<std::uint8_t> data;
  };
  struct Topic {
    std::string name, type;
    std::uint64_t count = 0;
  };

  sqlite3* db = nullptr;
  sqlite3_stmt* insert = nullptr;
  std::string db_name;
  std::vector<Topic> topics;
  std::int64_t first = std::numeric_limits<std::int64_t>::max(), last = 0;
  std::uint64_t total = 0;

  // Lock order: last (LiveBag's mutex_ may be held when it is taken; nothing is taken under it).
  std::mutex mutex;
  std::condition_variable changed;
  std::deque<Message> queue;
  bool closing = false;
  std::string error;  // the writer thread's first failure
  std::thread thread;

  void Exec(const char* sql) {
    char* message = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &message) != SQLITE_OK) {
      const std::string why = message ? message : sqlite3_errmsg(db);
      sqlite3_free(message);
      throw BagError(db_name + ": " + why);
    }
  }

  // The writer thread: one transaction per batch of queued messages.
  void Loop() {
    std::unique_lock<std::mutex> lock(mutex);
    while (true) {
      changed.wait(lock, [this] { return closing || !queue.empty(); });
      if (queue.empty() && closing) return;
      std::deque<Message> batch;
      batch.swap(queue);
      lock.unlock();
      std::string failed;
      try {
        Exec("BEGIN");
        for (const Message& m : batch) {
          sqlite3_reset(insert);
          sqlite3_bind_int(insert, 1, m.topic);
          sqlite3_bind_int64(insert, 2, m.timestamp);
          sqlite3_bind_blob(insert, 3, m.data.data(), static_cast<int>(m.data.size()),
                            SQLITE_STATIC);
          if (sqlite3_step(insert) != SQLITE_DONE)
            throw BagError(db_name + ": " + sqlite3_errmsg(db));
        }
        Exec("COMMIT");
      } catch (const BagError& e) {
        failed = e.what();
      }
      lock.lock();
      if (!failed.empty() && error.empty()) error = failed;
    }
  }

  // Where a recorded type's definition goes (the layout of rosbag2's newer SQLite3 storage).
  void AddDefinition(const std::string& type) {
    const std::string& definition = cdr::Definition(type);
    if (definition.empty()) return;
    sqlite3_stmt* stmt = nullptr;
    sqlite3_prepare_v2(db,
                       "INSERT INTO message_definitions (topic_type, encoding, "
                       "encoded_message_definition, type_description_hash) VALUES (?, 'ros2msg', "
                       "?, '')",
                       -1, &stmt, nullptr);
    sqlite3_bind_text(stmt, 1, type.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(stmt, 2, definition.c_str(), -1, SQLITE_TRANSIENT);
    const int rc = sqlite3_step(stmt);
    sqlite3_finalize(stmt);
    if (rc != SQLITE_DONE) throw BagError(db_name + ": " + sqlite3_errmsg(db));
  }
};

BagWriter::BagWriter(const std::string& dir, bool force)
    : impl_(std::make_unique<Impl>()), dir_(dir) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!force) {
      throw BagError(dir + ": exists already (give --force to replace its bag)");
    }
    if (!fs::is_directory(dir, ec)) throw BagError(dir + ": exists and is not a folder");
  }
  fs::create_directories(dir, ec);
  if (ec) throw BagError(dir + ": cannot create the folder: " + ec.message());
  const std::string base = fs::path(dir).filename().empty()
                               ? fs::path(dir).parent_path().filename().string()
                               : fs::path(dir).filename().string();
  impl_->db_name = base + "_0.db3";
  const fs::path db_path = fs::path(dir) / impl_->db_name;
  fs::remove(db_path, ec);
  fs::remove(fs::path(dir) / "metadata.yaml", ec);
  if (sqlite3_open(db_path.c_str(), &impl_->db) != SQLITE_OK) {
    const std::string why = impl_->db ? sqlite3_errmsg(impl_->db) : "out of memory";
    sqlite3_close(impl_->db);
    impl_->db = nullptr;
    throw BagError(db_path.string() + ": " + why);
  }
  try {
    // rosbag2's SQLite3 storage: the topics and the messages (with its timestamp index).
    // A rollback journal, not a write-ahead log: every committed batch is in the .db3 file itself,
    // so a bag cut short (a full disk, a killed process) is readable from that file alone.
    impl_->Exec("PRAGMA journal_mode=TRUNCATE");
    impl_->Exec("PRAGMA synchronous=OFF");
    // Schema version 4 (docs/ROS2.md): rosbag2 reads a file without a `schema` table as version 2
    // and then never reads message_definitions; from version 3 on it reads the `metadata` table.
    impl_->Exec(
        "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL)");
    impl_->Exec(("INSERT INTO schema (schema_version, ros_distro) VALUES (" +
                 std::to_string(kBagStorageSchemaVersion) + ", 'jazzy')")
                    .c_str());
    impl_->Exec(
        "CREATE TABLE metadata(id INTEGER PRIMARY KEY, metadata_version INTEGER NOT NULL, "
        "metadata TEXT NOT NULL)");
    impl_->Exec(
        "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
        "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL, "
        "type_description_hash TEXT NOT NULL)");
    impl_->Exec(
        "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp "
        "INTEGER NOT NULL, data BLOB NOT NULL)");
    impl_->Exec("CREATE INDEX timestamp_idx ON messages (timestamp ASC)");
    impl_->Exec(
        "CREATE TABLE message_definitions(id INTEGER PRIMARY KEY, topic_type TEXT NOT NULL, "
        "encoding TEXT NOT NULL, encoded_message_definition TEXT NOT NULL, "
        "type_description_hash TEXT NOT NULL)");
    if (sqlite3_prepare_v2(impl_->db,
                           "INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)", -1,
                           &impl_->insert, nullptr) != SQLITE_OK) {
      throw BagError(impl_->db_name + ": " + sqlite3_errmsg(impl_->db));
    }
  } catch (...) {
    sqlite3_close(impl_->db);
    impl_->db = nullptr;
    throw;
  }
  impl_->thread = std::thread([this] { impl_->Loop(); });
}

BagWriter::~BagWriter() {
  try {
    Close();
  } catch (const BagError&) {
  }
}

int BagWriter::AddTopic(const std::string& name, const std::string& type) {
  const int id = static_cast<int>(impl_->topics.size()) + 1;
  sqlite3_stmt* stmt = nullptr;
  sqlite3_prepare_v2(impl_->db,
                     "INSERT INTO topics (id, name, type, serialization_format, "
                     "offered_qos_profiles, type_description_hash) VALUES (?, ?, ?, 'cdr', '', '')",
                     -1, &stmt, nullptr);
  sqlite3_bind_int(stmt, 1, id);
  sqlite3_bind_text(stmt, 2, name.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(stmt, 3, type.c_str(), -1, SQLITE_TRANSIENT);
  std::lock_guard<std::mutex> lock(impl_->mutex);  // the writer thread shares the connection
  const int rc = sqlite3_step(stmt);
  sqlite3_finalize(stmt);
  if (rc != SQLITE_DONE) throw BagError(impl_->db_name + ": " + sqlite3_errmsg(impl_->db));
  bool known = false;
  for (const Impl::Topic& t : impl_->topics) known = known || t.type == type;
  if (!known) impl_->AddDefinition(type);
  impl_->topics.push_back({name, type, 0});
  return id;
}

std::string BagWriter::error() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->error;
}

void BagWriter::Write(int topic, std::int64_t timestamp_ns, std::vector<std::uint8_t> data) {
  if (topic < 1 || topic > static_cast<int>(impl_->topics.size())) return;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (!impl_->error.empty()) return;
  }
  if (impl_->total > 0) timestamp_ns = std::max(timestamp_ns, impl_->last);  // the play order
  ++impl_->topics[static_cast<std::size_t>(topic - 1)].count;
  ++impl_->total;
  impl_->first = std::min(impl_->first, timestamp_ns);
  impl_->last = std::max(impl_->last, timestamp_ns);
  std::size_t queued = 0;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->queue.push_back({topic, timestamp_ns, std::move(data)});
    queued = impl_->queue.size();
  }
  if (queued >= 256) impl_->changed.notify_one();  // a batch per transaction
}

namespace {

// The bag's metadata as rosbag2_storage's YAML (metadata version kBagMetadataVersion), each line
// indented by `indent`: metadata.yaml holds it under rosbag2_bagfile_information, the storage's
// metadata table as it is.
std::string MetadataYaml(const std::string& indent, const std::string& db_name,
                         const std::vector<std::pair<std::string, std::uint64_t>>& topics,
                         std::uint64_t total, std::int64_t start, std::int64_t duration,
                         const std::vector<std::pair<std::string, std::string>>& custom,
                         const std::vector<std::string>& types) {
  std::ostringstream out;
  const std::string& i = indent;
  out << i << "version: " << kBagMetadataVersion << "\n"
      << i << "storage_identifier: sqlite3\n"
      << i << "duration:\n"
      << i << "  nanoseconds: " << duration << "\n"
      << i << "starting_time:\n"
      << i << "  nanoseconds_since_epoch: " << start << "\n"
      << i << "message_count: " << total << "\n"
      << i << "topics_with_message_count:\n";
  for (std::size_t k = 0; k < topics.size(); ++k) {
    out << i << "  - topic_metadata:\n"
        << i << "      name: " << topics[k].first << "\n"
        << i << "      type: " << types[k] << "\n"
        << i << "      serialization_format: cdr\n"
        << i << "      offered_qos_profiles: \"\"\n"
        << i << "    message_count: " << topics[k].second << "\n";
  }
  out << i << "compression_format: \"\"\n"
      << i << "compression_mode: \"\"\n"
      << i << "relative_file_paths:\n"
      << i << "  - " << db_name << "\n"
      << i << "files:\n"
      << i << "  - path: " << db_name << "\n"
      << i << "    starting_time:\n"
      << i << "      nanoseconds_since_epoch: " << start << "\n"
      << i << "    duration:\n"
      << i << "      nanoseconds: " << duration << "\n"
      << i << "    message_count: " << total << "\n";
  // Version 6 reads custom_data whenever it reads the file: a map, empty or not.
  if (custom.empty()) {
    out << i << "custom_data: {}\n";
  } else {
    out << i << "custom_data:\n";
    for (const auto& [key, value] : custom) {
      std::string quoted;
      for (char c : value) {
        if (c == '"' || c == '\\') quoted += '\\';
        quoted += c == '\n' ? ' ' : c;
      }
      out << i << "  " << key << ": \"" << quoted << "\"\n";
    }
  }
  return out.str();
}

}  // namespace

void BagWriter::Close(const std::vector<std::pair<std::string, std::string>>& custom) {
  if (impl_->db == nullptr) return;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->closing = true;
  }
  impl_->changed.notify_one();
  if (impl_->thread.joinable()) impl_->thread.join();
  sqlite3_finalize(impl_->insert);
  impl_->insert = nullptr;
  const std::int64_t start = impl_->total > 0 ? impl_->first : 0;
  const std::int64_t duration = impl_->total > 0 ? impl_->last - impl_->first : 0;
  std::vector<std::pair<std::string, std::uint64_t>> topics;
  std::vector<std::string> types;
  for (const Impl::Topic& t : impl_->topics) {
    topics.emplace_back(t.name, t.count);
    types.push_back(t.type);
  }
  // The storage's own copy of the metadata (rosbag2 reads it from schema version 3 on, when the
  // bag has no metadata.yaml), written once the messages are.
  if (impl_->error.empty()) {
    const std::string yaml =
        MetadataYaml("", impl_->db_name, topics, impl_->total, start, duration, custom, types);
    sqlite3_stmt* stmt = nullptr;
    sqlite3_prepare_v2(impl_->db, "INSERT INTO metadata (metadata_version, metadata) VALUES (?, ?)",
                       -1, &stmt, nullptr);
    sqlite3_bind_int(stmt, 1, kBagMetadataVersion);
    sqlite3_bind_text(stmt, 2, yaml.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(stmt) != SQLITE_DONE) {
      impl_->error = impl_->db_name + ": " + sqlite3_errmsg(impl_->db);
    }
    sqlite3_finalize(stmt);
  }
  // The journal truncated to 0 bytes after each transaction (fast while recording) is deleted on
  // a clean close: the bag folder holds the database and metadata.yaml only.
  sqlite3_exec(impl_->db, "PRAGMA journal_mode=DELETE", nullptr, nullptr, nullptr);
  const int rc = sqlite3_close(impl_->db);
  impl_->db = nullptr;
  if (rc != SQLITE_OK && impl_->error.empty()) {
    impl_->error = impl_->db_name + ": cannot close the database";
  }
  // metadata.yaml even after a failure: the messages of the complete transactions are readable.
  const fs::path meta = fs::path(dir_) / "metadata.yaml";
  std::ofstream out(meta);
  out << "rosbag2_bagfile_information:\n"
      << MetadataYaml("  ", impl_->db_name, topics, impl_->total, start, duration, custom, types);
  out.close();
  if (!impl_->error.empty()) throw BagError(impl_->error);
  if (!out) throw BagError(meta.string() + ": cannot be written");
}

std::string FileHash(const std::string& path, std::uint64_t basis) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::uint64_t hash = basis;
  char buffer[4096];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    hash = Fnv1a(buffer, static_cast<std::size_t>(in.gcount()), hash);
  }
  return TrajectoryHash::Hex(hash);
}

namespace {

std::int64_t WallNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// The session topic's text: the version line, then the scenario's YAML.
std::string SessionText(const std::string& version, const Scenario& scenario) {
  return "hrisim " + version + "\n" + scenario.source_text;
}

// What every hrisim bag's metadata.yaml says of itself and its robot.
std::vector<std::pair<std::string, std::string>> Identity(const std::string& version,
                                                          const Scenario& scenario) {
  return {{"hrisim_version", version},
          {"hrisim_recording", std::to_string(kRecordingFormat)},
          {"robot", fs::path(scenario.robot.urdf).filename().string()},
          {"robot_urdf_hash", FileHash(scenario.robot.urdf)},
          {"scenario", scenario.name}};
}

}  // namespace

RunBag::RunBag(const std::string& dir, bool force, const std::string& version,
               const Scenario& scenario)
    : writer_(dir, force), control_period_(scenario.control_period) {
  joint_topic_ = writer_.AddTopic(topics::kJointStates.ros, topics::kJointStates.type);
  const int session = writer_.AddTopic(topics::kSession.ros, topics::kSession.type);
  input_topic_ = writer_.AddTopic(topics::kInputs.ros, topics::kInputs.type);
  writer_.Write(session, 0, cdr::String(SessionText(version, scenario)));
  custom_ = Identity(version, scenario);
}

void RunBag::Record(const TickRecord& r) {
  if (r.t + 1e-9 < next_joint_state_) return;
  next_joint_state_ += 0.01;  // 100 Hz, as rt/hrisim/joint_states
  const std::int64_t ns = static_cast<std::int64_t>(std::llround(r.t * 1e9));
  writer_.Write(joint_topic_, ns, cdr::JointState(ns, r.q, r.dq, r.tau));
  ++joint_states_;
}

void RunBag::Close(long ticks, std::uint64_t trajectory_hash) {
  JournalEntry end;
  end.tick = ticks;
  end.input.kind = SessionInput::Kind::kEnd;
  end.hash = trajectory_hash;
  // The end at the sim time of the last tick (tick 1 at t = 0), after every joint state.
  const double t_end = static_cast<double>(std::max(ticks - 1, 0L)) * control_period_;
  writer_.Write(input_topic_, static_cast<std::int64_t>(std::llround(t_end * 1e9)),
                cdr::Input(end, ""));
  std::vector<std::pair<std::string, std::string>> custom = custom_;
  custom.insert(custom.end(), {{"trajectory_hash", TrajectoryHash::Hex(trajectory_hash)},
                               {"ticks", std::to_string(ticks)},
                               {"segments", "1"},
                               {"exact", "true"}});
  writer_.Close(custom);
}

LiveBag::LiveBag(LiveSession& session, const std::string& dir, bool force,
                 const std::string& version, const LiveBagOptions& options)
    : session_(session), writer_(dir, force), options_(options) {
  if (!(options_.joint_state_rate_hz > 0.0) || !(options_.status_rate_hz > 0.0)) {
    throw BagError("joint_state_rate_hz and status_rate_hz: must be > 0");
  }
  const std::shared_ptr<const Scenario> scenario = session.scenario();
  joint_topic_ = writer_.AddTopic(topics::kJointStates.ros, topics::kJointStates.type);
  wrench_topic_ = writer_.AddTopic(topics::kToolWrench.ros, topics::kToolWrench.type);
  status_topic_ = writer_.AddTopic(topics::kStatus.ros, topics::kStatus.type);
  input_topic_ = writer_.AddTopic(topics::kInputs.ros, topics::kInputs.type);
  const int session_topic = writer_.AddTopic(topics::kSession.ros, topics::kSession.type);
  writer_.Write(session_topic, WallNs(), cdr::String(SessionText(version, *scenario)));
  custom_ = Identity(version, *scenario);
  session_.EnableJournal();
  session_.SetRecordingStatus("recording " + dir);
  thread_ = std::thread([this] { Loop(); });
}

LiveBag::~LiveBag() {
  try {
    Stop();
  } catch (const BagError&) {
  }
}

void LiveBag::Fail(const std::string& why) {
  failed_ = true;
  session_.SetRecordingStatus("stopped: " + why);
}

void LiveBag::DrainJournal(std::int64_t now) {
  JournalEntry entry;
  while (session_.PopJournal(entry)) {
    if (entry.input.kind == SessionInput::Kind::kEnd) {
      ended_ = true;
      end_hash_ = entry.hash;
      end_tick_ = entry.tick;
      end_segment_ = entry.segment;
    }
    if (failed_) continue;  // taken from the queue, so the sim thread never finds it full
    ++inputs_;
    writer_.Write(input_topic_, now,
                  cdr::Input(entry, entry.scenario ? entry.scenario->source_text : ""));
    entry.scenario.reset();  // here, not on the sim thread
  }
}

void LiveBag::Loop() {
  using Clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / options_.joint_state_rate_hz));
  const auto status_period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / options_.status_rate_hz));
  auto next = Clock::now();
  auto next_status = next;
  std::uint64_t written = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    next += period;
    if (stop_cv_.wait_until(lock, next, [this] { return stopping_; })) break;
    if (Clock::now() - next > 10 * period) next = Clock::now();  // resync after a stall
    const std::int64_t now = WallNs();
    DrainJournal(now);
    if (failed_) continue;
    if (const std::string why = writer_.error(); !why.empty()) {
      Fail(why);
      continue;
    }
    const std::shared_ptr<const Snapshot> s = session_.Latest();
    if (!s || s->sequence == written) continue;
    written = s->sequence;
    writer_.Write(joint_topic_, now, cdr::JointState(now, s->q, s->dq, s->tau));
    const ToolWrench w = EstimatedToolWrench(*s, *session_.model());
    writer_.Write(wrench_topic_, now, cdr::WrenchStamped(now, "world", w.force, w.torque));
    if (Clock::now() >= next_status) {
      next_status += status_period;
      if (Clock::now() - next_status > 10 * status_period) next_status = Clock::now();
      writer_.Write(status_topic_, now,
                    cdr::Status(MakeSessionStatus(*s, session_.teleop_ownership(),
                                                  session_.recording_status(), now)));
    }
  }
}

void LiveBag::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopped_) return;
    stopped_ = stopping_ = true;
  }
  stop_cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  DrainJournal(WallNs());  // the end, once the session has stopped
  std::vector<std::pair<std::string, std::string>> custom = custom_;
  const std::uint64_t lost = session_.journal_lost();
  custom.emplace_back("inputs", std::to_string(inputs_));
  if (ended_) {
    custom.insert(custom.end(), {{"trajectory_hash", TrajectoryHash::Hex(end_hash_)},
                                 {"ticks", std::to_string(end_tick_)},
                                 {"segments", std::to_string(end_segment_ + 1)}});
  }
  custom.emplace_back("exact", ended_ && lost == 0 && !failed_ ? "true" : "false");
  if (!failed_) session_.SetRecordingStatus("off");
  writer_.Close(custom);
}

struct BagReader::Db {
  sqlite3* db = nullptr;
  ~Db() { sqlite3_close(db); }
};

BagReader::BagReader(const std::string& dir) : db_(std::make_unique<Db>()), dir_(dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw BagError(dir + ": not a folder");
  const fs::path meta = fs::path(dir) / "metadata.yaml";
  if (!fs::exists(meta, ec)) throw BagError(meta.string() + ": missing (not a rosbag2 bag?)");
  YAML::Node info;
  std::string file;
  try {
    const YAML::Node root = YAML::LoadFile(meta.string());
    info = root["rosbag2_bagfile_information"];
    if (!info || !info.IsMap()) throw BagError(meta.string() + ": no rosbag2_bagfile_information");
    if (!info["version"])
      throw BagError(meta.string() + ": rosbag2_bagfile_information.version missing");
    if (info["version"].as<int>() < 1) {
      throw BagError(meta.string() + ": rosbag2_bagfile_information.version must be 1 or more");
    }
    if (info["storage_identifier"] && info["storage_identifier"].as<std::string>() != "sqlite3") {
      throw BagError(meta.string() + ": storage_identifier '" +
                     info["storage_identifier"].as<std::string>() +
                     "' is not sqlite3 (the storage hrisim reads)");
    }
    const YAML::Node files = info["relative_file_paths"];
    if (!files || !files.IsSequence() || files.size() != 1) {
      throw BagError(meta.string() + ": relative_file_paths must name one database file");
    }
    file = files[0].as<std::string>();
    if (const YAML::Node custom = info["custom_data"]; custom && custom.IsMap()) {
      for (const auto& kv : custom)
        custom_[kv.first.as<std::string>()] = kv.second.as<std::string>();
    }
  } catch (const YAML::Exception& e) {
    throw BagError(meta.string() + ": " + e.what());
  }
  if (file.find('/') != std::string::npos || file.find("..") != std::string::npos) {
    throw BagError(meta.string() + ": relative_file_paths[0] '" + file + "' leaves the folder");
  }
  db_path_ = (fs::path(dir) / file).string();
  if (!fs::is_regular_file(db_path_, ec)) throw BagError(db_path_ + ": missing");
  if (sqlite3_open_v2(db_path_.c_str(), &db_->db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    throw BagError(db_path_ + ": " + sqlite3_errmsg(db_->db));
  }
  auto query = [this](const char* sql, const std::function<void(sqlite3_stmt*)>& row) {
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(db_->db, sql, -1, &stmt, nullptr) != SQLITE_OK) {
      const std::string why = sqlite3_errmsg(db_->db);
      sqlite3_finalize(stmt);
      throw BagError(db_path_ + ": " + why);
    }
    int rc = 0;
    while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) row(stmt);
    const std::string why = sqlite3_errmsg(db_->db);
    sqlite3_finalize(stmt);
    if (rc != SQLITE_DONE) throw BagError(db_path_ + ": " + why);
  };
  std::string check;
  query("PRAGMA quick_check", [&check](sqlite3_stmt* s) {
    const unsigned char* text = sqlite3_column_text(s, 0);
    if (check.empty() && text) check = reinterpret_cast<const char*>(text);
  });
  if (check != "ok") {
    std::string first = check.substr(0, check.find('\n', check.find('\n') + 1));
    std::replace(first.begin(), first.end(), '\n', ' ');
    throw BagError(db_path_ + ": corrupt (" + first + ")");
  }
  query("SELECT name, type FROM topics", [this](sqlite3_stmt* s) {
    const unsigned char* name = sqlite3_column_text(s, 0);
    const unsigned char* type = sqlite3_column_text(s, 1);
    if (name && type) {
      topics_[reinterpret_cast<const char*>(name)] = reinterpret_cast<const char*>(type);
    }
  });
}

BagReader::~BagReader() = default;

std::vector<std::vector<std::uint8_t>> BagReader::Read(const std::string& topic) const {
  std::vector<std::vector<std::uint8_t>> out;
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(db_->db,
                         "SELECT m.data FROM messages m JOIN topics t ON m.topic_id = t.id "
                         "WHERE t.name = ? ORDER BY m.id",
                         -1, &stmt, nullptr) != SQLITE_OK) {
    const std::string why = sqlite3_errmsg(db_->db);
    sqlite3_finalize(stmt);
    throw BagError(db_path_ + ": " + why);
  }
  sqlite3_bind_text(stmt, 1, topic.c_str(), -1, SQLITE_TRANSIENT);
  int rc = 0;
  while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) {
    const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt, 0));
    const int size = sqlite3_column_bytes(stmt, 0);
    out.emplace_back(data, data + size);
  }
  const std::string why = sqlite3_errmsg(db_->db);
  sqlite3_finalize(stmt);
  if (rc != SQLITE_DONE) throw BagError(db_path_ + ": " + why);
  return out;
}

}  // namespace hrisim::hri
