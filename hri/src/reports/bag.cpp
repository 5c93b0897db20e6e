#include "hrisim/hri/reports/bag.h"

#include <sqlite3.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>

namespace hrisim::hri {
namespace fs = std::filesystem;

namespace cdr {
namespace {

// A CDR_LE buffer: the 4-byte encapsulation header, then the data, aligned relative to its start.
class Buffer {
 public:
  Buffer() : bytes_{0x00, 0x01, 0x00, 0x00} {}
  void Align(std::size_t n) {
    while ((bytes_.size() - 4) % n != 0) bytes_.push_back(0);
  }
  template <typename T>
  void Put(T value) {
    Align(sizeof(T));
    std::uint8_t raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));  // little endian (x86-64, aarch64)
    bytes_.insert(bytes_.end(), raw, raw + sizeof(T));
  }
  void PutString(const std::string& s) {
    Put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    bytes_.push_back(0);
  }
  void PutStamp(std::int64_t ns) {
    Put<std::int32_t>(static_cast<std::int32_t>(ns / 1000000000));
    Put<std::uint32_t>(static_cast<std::uint32_t>(ns % 1000000000));
  }
  void PutDoubles(const control::Vector7& v) {
    Put<std::uint32_t>(static_cast<std::uint32_t>(v.size()));
    for (int i = 0; i < v.size(); ++i) Put<double>(v[i]);
  }
  std::vector<std::uint8_t> Take() { return std::move(bytes_); }

 private:
  std::vector<std::uint8_t> bytes_;
};

}  // namespace

std::vector<std::uint8_t> JointState(std::int64_t stamp_ns, const control::Vector7& position,
                                     const control::Vector7& velocity,
                                     const control::Vector7& effort) {
  Buffer b;
  b.PutStamp(stamp_ns);
  b.PutString("");
  b.Put<std::uint32_t>(7);
  for (int i = 1; i <= 7; ++i) b.PutString("joint_" + std::to_string(i));
  b.PutDoubles(position);
  b.PutDoubles(velocity);
  b.PutDoubles(effort);
  return b.Take();
}

std::vector<std::uint8_t> String(const std::string& text) {
  Buffer b;
  b.PutString(text);
  return b.Take();
}

std::vector<std::uint8_t> WrenchStamped(std::int64_t stamp_ns, const std::string& frame_id,
                                        const Eigen::Vector3d& force,
                                        const Eigen::Vector3d& torque) {
  Buffer b;
  b.PutStamp(stamp_ns);
  b.PutString(frame_id);
  for (const Eigen::Vector3d* v : {&force, &torque}) {
    for (int i = 0; i < 3; ++i) b.Put<double>((*v)[i]);
  }
  return b.Take();
}

}  // namespace cdr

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
    impl_->Exec("PRAGMA journal_mode=WAL");
    impl_->Exec("PRAGMA synchronous=NORMAL");
    impl_->Exec(
        "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
        "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL)");
    impl_->Exec(
        "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp "
        "INTEGER NOT NULL, data BLOB NOT NULL)");
    impl_->Exec("CREATE INDEX timestamp_idx ON messages (timestamp ASC)");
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
                     "offered_qos_profiles) VALUES (?, ?, ?, 'cdr', '')",
                     -1, &stmt, nullptr);
  sqlite3_bind_int(stmt, 1, id);
  sqlite3_bind_text(stmt, 2, name.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(stmt, 3, type.c_str(), -1, SQLITE_TRANSIENT);
  std::lock_guard<std::mutex> lock(impl_->mutex);  // the writer thread shares the connection
  const int rc = sqlite3_step(stmt);
  sqlite3_finalize(stmt);
  if (rc != SQLITE_DONE) throw BagError(impl_->db_name + ": " + sqlite3_errmsg(impl_->db));
  impl_->topics.push_back({name, type, 0});
  return id;
}

void BagWriter::Write(int topic, std::int64_t timestamp_ns, std::vector<std::uint8_t> data) {
  if (topic < 1 || topic > static_cast<int>(impl_->topics.size())) return;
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
  const int rc = sqlite3_close(impl_->db);
  impl_->db = nullptr;
  if (!impl_->error.empty()) throw BagError(impl_->error);
  if (rc != SQLITE_OK) throw BagError(impl_->db_name + ": cannot close the database");
  const std::int64_t start = impl_->total > 0 ? impl_->first : 0;
  const std::int64_t duration = impl_->total > 0 ? impl_->last - impl_->first : 0;
  const fs::path meta = fs::path(dir_) / "metadata.yaml";
  std::ofstream out(meta);
  out << "rosbag2_bagfile_information:\n"
      << "  version: 5\n"
      << "  storage_identifier: sqlite3\n"
      << "  duration:\n    nanoseconds: " << duration << "\n"
      << "  starting_time:\n    nanoseconds_since_epoch: " << start << "\n"
      << "  message_count: " << impl_->total << "\n"
      << "  topics_with_message_count:\n";
  for (const Impl::Topic& t : impl_->topics) {
    out << "    - topic_metadata:\n"
        << "        name: " << t.name << "\n"
        << "        type: " << t.type << "\n"
        << "        serialization_format: cdr\n"
        << "        offered_qos_profiles: \"\"\n"
        << "      message_count: " << t.count << "\n";
  }
  out << "  compression_format: \"\"\n"
      << "  compression_mode: \"\"\n"
      << "  relative_file_paths:\n    - " << impl_->db_name << "\n"
      << "  files:\n    - path: " << impl_->db_name << "\n"
      << "      starting_time:\n        nanoseconds_since_epoch: " << start << "\n"
      << "      duration:\n        nanoseconds: " << duration << "\n"
      << "      message_count: " << impl_->total << "\n";
  if (!custom.empty()) {
    out << "  custom_data:\n";
    for (const auto& [key, value] : custom) out << "    " << key << ": \"" << value << "\"\n";
  }
  out.close();
  if (!out) throw BagError(meta.string() + ": cannot be written");
}

RunBag::RunBag(const std::string& dir, bool force, const std::string& version,
               const std::string& scenario_text)
    : writer_(dir, force), version_(version) {
  joint_topic_ = writer_.AddTopic("/hrisim/joint_states", "sensor_msgs/msg/JointState");
  const int session = writer_.AddTopic("/hrisim/session", "std_msgs/msg/String");
  writer_.Write(session, 0, cdr::String("hrisim " + version + "\n" + scenario_text));
}

void RunBag::Record(const TickRecord& r) {
  if (r.t + 1e-9 < next_joint_state_) return;
  next_joint_state_ += 0.01;  // 100 Hz, as rt/hrisim/joint_states
  const std::int64_t ns = static_cast<std::int64_t>(std::llround(r.t * 1e9));
  writer_.Write(joint_topic_, ns, cdr::JointState(ns, r.q, r.dq, r.tau));
  ++joint_states_;
}

void RunBag::Close() { writer_.Close({{"hrisim_version", version_}}); }

namespace {
std::int64_t WallNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}
}  // namespace

LiveBag::LiveBag(const LiveSession& session, const std::string& dir, bool force,
                 const std::string& version, const std::string& scenario_text)
    : session_(session), writer_(dir, force), version_(version) {
  joint_topic_ = writer_.AddTopic("/hrisim/joint_states", "sensor_msgs/msg/JointState");
  wrench_topic_ = writer_.AddTopic("/hrisim/tool_wrench", "geometry_msgs/msg/WrenchStamped");
  const int session_topic = writer_.AddTopic("/hrisim/session", "std_msgs/msg/String");
  writer_.Write(session_topic, WallNs(), cdr::String("hrisim " + version + "\n" + scenario_text));
  thread_ = std::thread([this] { Loop(); });
}

LiveBag::~LiveBag() {
  try {
    Stop();
  } catch (const BagError&) {
  }
}

void LiveBag::Loop() {
  using Clock = std::chrono::steady_clock;
  const auto period = std::chrono::milliseconds(10);
  auto next = Clock::now();
  std::uint64_t written = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    next += period;
    if (stop_cv_.wait_until(lock, next, [this] { return stopping_; })) break;
    if (Clock::now() - next > 10 * period) next = Clock::now();  // resync after a stall
    const std::shared_ptr<const Snapshot> s = session_.Latest();
    if (!s || s->sequence == written) continue;
    written = s->sequence;
    const std::int64_t now = WallNs();
    writer_.Write(joint_topic_, now, cdr::JointState(now, s->q, s->dq, s->tau));
    const ToolWrench w = EstimatedToolWrench(*s, *session_.model());
    writer_.Write(wrench_topic_, now, cdr::WrenchStamped(now, "world", w.force, w.torque));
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
  writer_.Close({{"hrisim_version", version_}});
}

}  // namespace hrisim::hri
