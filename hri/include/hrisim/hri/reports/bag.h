// Recording a run as a ROS 2 bag (rosbag2, SQLite3 storage): DIR/metadata.yaml and DIR/<name>_0.db3
// with rosbag2's `topics` and `messages` tables, CDR-serialised payloads under the ROS 2 names and
// types of the DDS contract (README, "Recording"), the message definitions of the recorded types
// (a message_definitions table, as rosbag2's newer SQLite3 storage keeps them), and every input
// of a live session with the tick that took it (hrisim_msgs/msg/SessionInput): what `hrisim
// replay` runs again.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "hrisim/control/error.h"
#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/hri/simulation/session.h"
#include "hrisim/hri/simulation/session_input.h"
#include "hrisim/hri/simulation/session_status.h"

namespace hrisim::hri {

/// A bag cannot be written (an existing folder without force, a failing SQLite call); the message
/// names the path and the reason.
class BagError : public hrisim::Error {
 public:
  using hrisim::Error::Error;
};

/// The recording format hrisim writes and reads (metadata.yaml custom_data hrisim_recording).
/// Format 2: the hashes (trajectory, URDF) start from FNV-1a's basis; format 1's from
/// kFormat1HashBasis.
constexpr int kRecordingFormat = 2;

/// A recorded input and, for a swap, the new session's scenario text.
struct RecordedInput {
  JournalEntry entry;
  std::string scenario_text;
};

/// CDR encoders (encapsulation CDR_LE, XCDR1 alignment) of the recorded message types, and the
/// decoders `hrisim replay` needs (they throw BagError naming `what` and the fault).
namespace cdr {
/// sensor_msgs/msg/JointState: joint_1..joint_7, position (rad), velocity (rad/s), effort (N m).
std::vector<std::uint8_t> JointState(std::int64_t stamp_ns, const control::Vector7& position,
                                     const control::Vector7& velocity,
                                     const control::Vector7& effort);
/// std_msgs/msg/String.
std::vector<std::uint8_t> String(const std::string& text);
/// geometry_msgs/msg/WrenchStamped: force (N) and torque (N m) in `frame_id`.
std::vector<std::uint8_t> WrenchStamped(std::int64_t stamp_ns, const std::string& frame_id,
                                        const Eigen::Vector3d& force,
                                        const Eigen::Vector3d& torque);
/// hrisim_msgs/msg/SessionInput: one journal entry (scenario_text: a swap's new scenario).
std::vector<std::uint8_t> Input(const JournalEntry& entry, const std::string& scenario_text);
RecordedInput DecodeInput(const std::vector<std::uint8_t>& data, const std::string& what);
std::string DecodeString(const std::vector<std::uint8_t>& data, const std::string& what);
/// hrisim_msgs/msg/Status as rt/hrisim/status carries it: every field of `status`.
std::vector<std::uint8_t> Status(const SessionStatus& status);
/// The .msg definition of a recorded type with the types it uses ("" when unknown).
const std::string& Definition(const std::string& type);
}  // namespace cdr

/// FNV-1a (64 bit, hex) of a file's bytes: which robot a recording was made with; "" when the
/// file cannot be read.
std::string FileHash(const std::string& path, std::uint64_t basis = kFnv1aBasis);

/// The rosbag2 layout a BagWriter writes (docs/ROS2.md): the SQLite3 storage of schema version 4
/// (Iron's and Jazzy's: tables schema, metadata, topics with type_description_hash,
/// message_definitions, messages) and metadata.yaml version 6 (the first with custom_data).
constexpr int kBagStorageSchemaVersion = 4;
constexpr int kBagMetadataVersion = 6;

/// Writes one bag: topics are added first, then messages; a message stamped before the one
/// written before it takes that one's stamp, so that the play order (by stamp, then id) is the
/// order of writing. A thread of its own does the SQLite work, one transaction per batch, so a bag
/// cut short is readable up to its last complete batch. Not thread-safe (one producer).
class BagWriter {
 public:
  /// Creates `dir` (refused when it exists, unless `force`: then its bag files are replaced).
  BagWriter(const std::string& dir, bool force);
  ~BagWriter();  ///< closes, ignoring errors (call Close to see them)
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  /// Adds a topic (ROS 2 name and type, e.g. /hrisim/joint_states, sensor_msgs/msg/JointState);
  /// returns its id for Write.
  int AddTopic(const std::string& name, const std::string& type);
  /// Queues one message at `timestamp_ns` (its payload in CDR); dropped once writing has failed.
  void Write(int topic, std::int64_t timestamp_ns, std::vector<std::uint8_t> data);
  /// The first failure of the writing thread ("" while all is well; any thread).
  std::string error() const;
  /// Writes what is queued and metadata.yaml (`custom_data` holds `custom`, keys and values
  /// plain words); throws BagError.
  void Close(const std::vector<std::pair<std::string, std::string>>& custom = {});
  const std::string& dir() const { return dir_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string dir_;
};

/// Records a run's outputs into a bag: joint states at 100 Hz of sim time and, once, the session
/// (`/hrisim/session`, std_msgs/msg/String: the hrisim version and the scenario's text).
class RunBag {
 public:
  /// Throws BagError.
  RunBag(const std::string& dir, bool force, const std::string& version, const Scenario& scenario);
  /// Takes one tick (cheap: a copy every 10 ms of sim time; the writing is on the bag's thread).
  void Record(const TickRecord& record);
  /// Finishes the bag with the run's end (its ticks and trajectory hash), stamped with the sim
  /// time of its last tick; throws BagError.
  void Close(long ticks, std::uint64_t trajectory_hash);
  std::uint64_t joint_states() const { return joint_states_; }

 private:
  BagWriter writer_;
  std::vector<std::pair<std::string, std::string>> custom_;
  int joint_topic_ = 0, input_topic_ = 0;
  double control_period_ = 0.0;    // s
  double next_joint_state_ = 0.0;  // s
  std::uint64_t joint_states_ = 0;
};

/// What a live recording writes besides the inputs.
struct LiveBagOptions {
  double joint_state_rate_hz = 100.0;  ///< joint states and tool wrench, Hz of wall time
  double status_rate_hz = 20.0;        ///< status, Hz of wall time
};

/// Records a live session into a bag from a thread of its own (it reads snapshots and the
/// session's journal, never waits on the sim thread): every input with its tick, the joint states,
/// tool wrench (world frame) and status at their rates, stamped with the wall clock
/// (CLOCK_REALTIME, ns, as a live ROS 2 recording), and the session at the start. When writing
/// fails (a full disk) the recording stops, says why in the session's recording status, and the
/// session goes on; the bag keeps what its last complete transaction holds.
class LiveBag {
 public:
  /// Keeps the session's journal (call before the session starts); throws BagError.
  LiveBag(LiveSession& session, const std::string& dir, bool force, const std::string& version,
          const LiveBagOptions& options = {});
  ~LiveBag();  ///< stops, ignoring errors (call Stop to see them)
  LiveBag(const LiveBag&) = delete;
  LiveBag& operator=(const LiveBag&) = delete;
  /// Stops the thread (after the session has stopped, so that the journal's end is recorded) and
  /// finishes the bag; throws BagError.
  void Stop();
  const std::string& dir() const { return writer_.dir(); }

 private:
  void Loop();
  // Takes the journal's entries and writes them (only takes them once the writing has failed).
  void DrainJournal(std::int64_t now);
  void Fail(const std::string& why);
  LiveSession& session_;
  BagWriter writer_;
  LiveBagOptions options_;
  std::vector<std::pair<std::string, std::string>> custom_;
  int joint_topic_ = 0, wrench_topic_ = 0, status_topic_ = 0, input_topic_ = 0;
  bool failed_ = false;  // bag thread, then Stop
  bool ended_ = false;   // the journal's end was recorded
  std::uint64_t end_hash_ = 0;
  long end_tick_ = 0;
  std::uint64_t end_segment_ = 0, inputs_ = 0;
  // Held by the bag's thread through each round. Lock order: first; under it the thread takes
  // the live session's callers' lock (ownership, recording state) and the writer's lock.
  std::mutex mutex_;
  std::condition_variable stop_cv_;
  bool stopping_ = false, stopped_ = false;
  std::thread thread_;
};

/// A bag read back: its metadata and messages (read-only SQLite; every fault is a BagError that
/// names the file and what is wrong).
class BagReader {
 public:
  /// Opens DIR/metadata.yaml and its database file, checks both (truncated or corrupt files,
  /// missing tables); throws BagError.
  explicit BagReader(const std::string& dir);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;
  /// custom_data of metadata.yaml (empty when it has none).
  const std::map<std::string, std::string>& custom() const { return custom_; }
  /// Topic names and their types.
  const std::map<std::string, std::string>& topics() const { return topics_; }
  /// Every message of a topic in the order recorded (payloads in CDR); throws BagError.
  std::vector<std::vector<std::uint8_t>> Read(const std::string& topic) const;
  const std::string& db_path() const { return db_path_; }

 private:
  struct Db;
  std::unique_ptr<Db> db_;
  std::string dir_, db_path_;
  std::map<std::string, std::string> custom_, topics_;
};

}  // namespace hrisim::hri
