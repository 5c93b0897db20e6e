// Soak of rt/hrisim/joint_states on loopback: a live session with the DDS bridge in this process,
// a separate subscriber participant counting samples and gaps. Not a ctest test (60 s).
// Usage: joint_states_soak [SECONDS=60] [RATE_HZ=100] [DOMAIN=64]
#include <dds/dds.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <thread>
#include <vector>

#include "JointState.h"
#include "hrisim/hri/simulation/live_session.h"
#include "hrisim/net/dds_bridge.h"
#include "hrisim/net/dds_client.h"

namespace {

struct Receiver {
  std::mutex mutex;
  std::vector<std::int64_t> arrivals;  // CLOCK_REALTIME ns
  std::vector<std::int64_t> stamps;
};

void OnData(dds_entity_t reader, void* arg) {
  auto* r = static_cast<Receiver*>(arg);
  void* samples[16] = {};
  dds_sample_info_t infos[16];
  dds_return_t n;
  while ((n = dds_take(reader, samples, infos, 16, 16)) > 0) {
    const std::int64_t now = hrisim::net::WallClockNs();
    std::lock_guard<std::mutex> lock(r->mutex);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* m = static_cast<const sensor_msgs_msg_dds__JointState_*>(samples[i]);
      r->arrivals.push_back(now);
      r->stamps.push_back(static_cast<std::int64_t>(m->header.stamp.sec) * 1000000000 +
                          m->header.stamp.nanosec);
    }
    dds_return_loan(reader, samples, n);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 60.0;
  const double rate = argc > 2 ? std::atof(argv[2]) : 100.0;
  const int domain = argc > 3 ? std::atoi(argv[3]) : 64;
  if (std::getenv("CYCLONEDDS_URI") == nullptr) {
    setenv("CYCLONEDDS_URI", "file://" HRISIM_CYCLONEDDS_LOOPBACK, 1);
  }
  const hrisim::hri::Scenario scenario =
      hrisim::hri::LoadScenarioFile(std::string(HRISIM_NET_TEST_DIR) + "/push_test.yaml");
  hrisim::hri::LiveSession session(scenario);
  hrisim::net::DdsBridge bridge(session, {domain, rate, 20.0, ""});
  session.Start(true);

  Receiver receiver;
  const dds_entity_t participant = dds_create_participant(domain, nullptr, nullptr);
  const dds_entity_t topic = dds_create_topic(participant, &sensor_msgs_msg_dds__JointState__desc,
                                              "rt/hrisim/joint_states", nullptr, nullptr);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));  // as a ROS 2 subscriber
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);
  dds_listener_t* listener = dds_create_listener(&receiver);
  dds_lset_data_available(listener, OnData);
  const dds_entity_t reader = dds_create_reader(participant, topic, qos, listener);
  dds_delete_listener(listener);
  dds_delete_qos(qos);
  if (reader < 0) {
    std::fprintf(stderr, "reader: %s\n", dds_strretcode(reader));
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));  // discovery
  {
    std::lock_guard<std::mutex> lock(receiver.mutex);
    receiver.arrivals.clear();
    receiver.stamps.clear();
  }
  const std::uint64_t published_before = bridge.stats().joint_states_published;
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  std::vector<std::int64_t> arrivals, stamps;
  {
    std::lock_guard<std::mutex> lock(receiver.mutex);
    arrivals = receiver.arrivals;
    stamps = receiver.stamps;
  }
  const std::uint64_t published = bridge.stats().joint_states_published - published_before;
  dds_delete(participant);
  session.Stop();
  const hrisim::hri::LatenessStats lateness = session.lateness();

  const double period = 1.0 / rate;
  std::size_t gaps = 0;
  double max_interval = 0.0;
  std::vector<double> intervals;
  for (std::size_t i = 1; i < stamps.size(); ++i) {
    const double dt = 1e-9 * static_cast<double>(stamps[i] - stamps[i - 1]);
    intervals.push_back(dt);
    max_interval = std::max(max_interval, dt);
    gaps += dt > 1.5 * period;  // a late (or missing) sample
  }
  double max_arrival = 0.0;
  for (std::size_t i = 1; i < arrivals.size(); ++i) {
    max_arrival = std::max(max_arrival, 1e-9 * static_cast<double>(arrivals[i] - arrivals[i - 1]));
  }
  std::sort(intervals.begin(), intervals.end());
  const double p99 = intervals.empty() ? 0.0 : intervals[intervals.size() * 99 / 100];
  const double received_rate = static_cast<double>(stamps.size()) / seconds;
  const long lost = static_cast<long>(published) - static_cast<long>(stamps.size());
  std::printf(
      "joint_states soak: %.0f s at %.0f Hz: published %llu, received %zu (%.2f Hz), expected "
      "%.0f; lost %ld; late intervals (> 1.5 periods) %zu; stamp interval p99 %.2f ms, max "
      "%.2f ms; arrival interval max %.2f ms; session lateness p99 %.3f ms, max %.3f ms\n",
      seconds, rate, static_cast<unsigned long long>(published), stamps.size(), received_rate,
      seconds * rate, lost, gaps, p99 * 1e3, max_interval * 1e3, max_arrival * 1e3,
      lateness.p99 * 1e3, lateness.max * 1e3);
  // Lost samples fail; late intervals come from the machine's scheduling (see the lateness).
  return lost <= 1 && received_rate > 0.99 * rate ? 0 : 1;
}
