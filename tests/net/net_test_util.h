// Helpers of the DDS tests: a live session on the test scenario, waiting, raw DDS writers.
#pragma once

#include <dds/dds.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "Geometry.h"
#include "HrisimMsgs.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/net/dds_bridge.h"
#include "hrisim/net/dds_client.h"

namespace hrisim::net::test {

inline hri::Scenario TestScenario() {
  return hri::LoadScenarioFile(std::string(HRISIM_NET_TEST_DIR) + "/push_test.yaml");
}

/// Polls `done` every 2 ms until it holds or `timeout` s pass; returns whether it held.
inline bool WaitFor(const std::function<bool()>& done, double timeout) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return done();
}

/// The steady clock's time, s since its epoch.
inline double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// What the sim thread saw, recorded by a tick observer (atomics: read from the test thread).
struct TickWatch {
  std::atomic<double> max_position_error{0.0};
  std::atomic<double> max_orientation_error{0.0};
  std::atomic<double> max_elbow_move{0.0};  ///< |q_d - q|: how far the arm was pushed, rad
  std::atomic<double> max_push_force{0.0};
  std::atomic<long> ticks{0};
  /// The last tick whose push force fell to zero: its sim time (s) and the steady clock's time
  /// then (s since its epoch); -1 before any.
  std::atomic<double> last_push_end{-1.0};
  std::atomic<double> last_push_end_wall{-1.0};
  double q4_0 = 0.0;
  double previous_force = 0.0;  // the sim thread's own

  void Attach(hri::LiveSession& session, const hri::Scenario& scenario) {
    q4_0 = scenario.robot.initial_q[3];
    session.AddTickObserver([this](const hri::Session& s) {
      const hri::TickRecord& r = s.last();
      double e = 0.0;
      for (int i = 0; i < 3; ++i) {
        if (s.scenario().task.position[i]) e += r.position_error[i] * r.position_error[i];
      }
      Max(max_position_error, std::sqrt(e));
      Max(max_orientation_error, r.orientation_error);
      Max(max_elbow_move, r.joint_error.norm());
      Max(max_push_force, r.push_force.norm());
      const double force = r.push_force.norm();
      if (previous_force > 0.0 && force == 0.0) {
        last_push_end_wall.store(SteadySeconds(), std::memory_order_relaxed);
        last_push_end.store(r.t, std::memory_order_release);
      }
      previous_force = force;
      ticks.fetch_add(1, std::memory_order_relaxed);
    });
  }
  static void Max(std::atomic<double>& a, double v) {
    if (v > a.load(std::memory_order_relaxed)) a.store(v, std::memory_order_relaxed);
  }
};

/// A DDS participant of the test itself (a separate participant from the bridge's).
class Participant {
 public:
  explicit Participant(int domain)
      : participant_(dds_create_participant(domain, nullptr, nullptr)) {
    if (participant_ < 0) throw DdsError("dds_create_participant");
  }
  ~Participant() { dds_delete(participant_); }
  dds_entity_t get() const { return participant_; }
  /// A writer with the given QoS (nullptr: Cyclone's defaults) on a topic of type `desc`.
  dds_entity_t Writer(const dds_topic_descriptor_t* desc, const char* topic, const dds_qos_t* qos) {
    const dds_entity_t t = dds_create_topic(participant_, desc, topic, nullptr, nullptr);
    const dds_entity_t w = dds_create_writer(participant_, t, qos, nullptr);
    if (t < 0 || w < 0) throw DdsError("writer on " + std::string(topic));
    return w;
  }
  /// Waits until `writer` is matched by a reader.
  static bool WaitMatched(dds_entity_t writer, double timeout) {
    return WaitFor(
        [writer] {
          dds_publication_matched_status_t st{};
          dds_get_publication_matched_status(writer, &st);
          return st.current_count > 0;
        },
        timeout);
  }

 private:
  dds_entity_t participant_;
};

inline hrisim_msgs_msg_dds__Push_ MakePush(const char* client, const char* link, double fx,
                                           double fy, double fz, double duration,
                                           std::uint32_t seq) {
  hrisim_msgs_msg_dds__Push_ m{};
  const std::int64_t now = WallClockNs();
  m.header.stamp.sec = static_cast<int32_t>(now / 1000000000);
  m.header.stamp.nanosec = static_cast<uint32_t>(now % 1000000000);
  m.header.frame_id = const_cast<char*>("world");
  m.client_id = const_cast<char*>(client);
  m.link = const_cast<char*>(link);
  m.force = {fx, fy, fz};
  m.duration = duration;
  m.seq = seq;
  return m;
}

}  // namespace hrisim::net::test
