// A ROS 2 node's push, as rmw_cyclonedds writes it: the keyless final type of
// ros2_peer/Ros2Push.idl (nothing of hrisim's own types or code), rmw_cyclonedds's writer QoS
// (reliable, volatile, keep last 10, automatic liveliness, no autodispose).
// Usage: ros2_push_peer DOMAIN FZ DURATION. Once a reader matches, writes one push (client
// "ros2-peer", seq 1, FZ N along world z on link_4 for DURATION s) every 100 ms, prints "sent",
// and exits 0 at SIGTERM, deleting its participant as a ROS 2 node shutting down does.
// Exit 2: bad arguments, 3: no reader within 10 s.
#include <dds/dds.h>
#include <signal.h>
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "Ros2Push.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: ros2_push_peer DOMAIN FZ DURATION\n");
    return 2;
  }
  const long domain = std::strtol(argv[1], nullptr, 10);
  const double fz = std::strtod(argv[2], nullptr);
  const double duration = std::strtod(argv[3], nullptr);
  if (domain < 0 || domain > 232) {
    std::fprintf(stderr, "DOMAIN: %s is outside [0, 232]\n", argv[1]);
    return 2;
  }
  if (hrisim_msgs_msg_dds__Push__desc.m_nkeys != 0) {
    std::fprintf(stderr, "the peer's Push_ has a key: not a ROS 2 type\n");
    return 2;
  }
  sigset_t term;
  sigemptyset(&term);
  sigaddset(&term, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &term, nullptr);

  const dds_entity_t participant =
      dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr);
  const dds_entity_t topic = dds_create_topic(participant, &hrisim_msgs_msg_dds__Push__desc,
                                              "rt/hrisim/push", nullptr, nullptr);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_INFINITY);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);
  dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, DDS_INFINITY);
  dds_qset_writer_data_lifecycle(qos, false);
  const dds_entity_t writer = dds_create_writer(participant, topic, qos, nullptr);
  dds_delete_qos(qos);
  if (participant < 0 || topic < 0 || writer < 0) {
    std::fprintf(stderr, "cannot create the writer\n");
    return 2;
  }
  dds_publication_matched_status_t matched{};
  for (int i = 0; i < 5000 && matched.current_count == 0; ++i) {
    dds_get_publication_matched_status(writer, &matched);
    if (matched.current_count == 0) dds_sleepfor(DDS_MSECS(2));
  }
  if (matched.current_count == 0) {
    std::fprintf(stderr, "no reader of rt/hrisim/push matched\n");
    dds_delete(participant);
    return 3;
  }
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  hrisim_msgs_msg_dds__Push_ m{};
  m.header.stamp.sec = static_cast<int32_t>(now.tv_sec);
  m.header.stamp.nanosec = static_cast<uint32_t>(now.tv_nsec);
  m.header.frame_id = const_cast<char*>("");
  m.client_id = const_cast<char*>("ros2-peer");
  m.link = const_cast<char*>("link_4");
  m.force.z = fz;
  m.duration = duration;
  m.seq = 1;
  // The same sample (seq 1) every 100 ms, as `ros2 topic pub -r 10` does: a best-effort reader may
  // miss the first while it still discovers the writer; the bridge applies one seq once.
  const timespec period{0, 100000000};
  bool printed = false;
  for (;;) {
    if (dds_write(writer, &m) != DDS_RETCODE_OK) {
      std::fprintf(stderr, "dds_write failed\n");
      return 2;
    }
    if (!printed) {
      std::printf("sent\n");
      std::fflush(stdout);
      printed = true;
    }
    if (sigtimedwait(&term, nullptr, &period) == SIGTERM) break;
  }
  dds_delete(participant);
  return 0;
}
