// Recording a run as a ROS 2 bag (rosbag2, SQLite3 storage): DIR/metadata.yaml and DIR/<name>_0.db3
// with rosbag2's `topics` and `messages` tables, CDR-serialised payloads under the ROS 2 names and
// types of the DDS contract (README, "Recording"). Timestamps are simulation time in ns.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/hri/simulation/session.h"

namespace hrisim::hri {

/// A bag cannot be written (an existing folder without force, a failing SQLite call); the message
/// names the path and the reason.
class BagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// CDR encoders (encapsulation CDR_LE, XCDR1 alignment) of the recorded message types.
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
}  // namespace cdr

/// Writes one bag: topics are added first, then messages in any order; a thread of its own does
/// the SQLite work, one transaction per batch, so a bag cut short is readable up to its last
/// complete batch. Not thread-safe (one producer).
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
  /// Queues one message at `timestamp_ns` (its payload in CDR).
  void Write(int topic, std::int64_t timestamp_ns, std::vector<std::uint8_t> data);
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
  RunBag(const std::string& dir, bool force, const std::string& version,
         const std::string& scenario_text);
  /// Takes one tick (cheap: a copy every 10 ms of sim time; the writing is on the bag's thread).
  void Record(const TickRecord& record);
  /// Finishes the bag; throws BagError.
  void Close();
  std::uint64_t joint_states() const { return joint_states_; }

 private:
  BagWriter writer_;
  std::string version_;
  int joint_topic_ = 0;
  double next_joint_state_ = 0.0;  // s
  std::uint64_t joint_states_ = 0;
};

/// Records a live session's outputs into a bag from a thread of its own (it reads snapshots, never
/// the sim thread): joint states and the tool wrench (world frame) at 100 Hz of wall time, stamped
/// with the wall clock (CLOCK_REALTIME, ns, as a live ROS 2 recording), and the session at the
/// start.
class LiveBag {
 public:
  /// Throws BagError; starts recording at once.
  LiveBag(const LiveSession& session, const std::string& dir, bool force,
          const std::string& version, const std::string& scenario_text);
  ~LiveBag();  ///< stops, ignoring errors (call Stop to see them)
  LiveBag(const LiveBag&) = delete;
  LiveBag& operator=(const LiveBag&) = delete;
  /// Stops the thread and finishes the bag; throws BagError.
  void Stop();
  const std::string& dir() const { return writer_.dir(); }

 private:
  void Loop();
  const LiveSession& session_;
  BagWriter writer_;
  std::string version_;
  int joint_topic_ = 0, wrench_topic_ = 0;
  std::mutex mutex_;
  std::condition_variable stop_cv_;
  bool stopping_ = false, stopped_ = false;
  std::thread thread_;
};

}  // namespace hrisim::hri
