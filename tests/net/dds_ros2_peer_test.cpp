// A ROS 2 node pushes the arm (domain 75): the peer process (ros2_peer/ros2_push_peer.cpp) writes
// rt/hrisim/push with a keyless type built from an IDL of its own and rmw_cyclonedds's writer QoS,
// as `ros2 topic pub` or an rclcpp node with hrisim_msgs does. The bridge must match it, apply the
// push (the elbow moves, rt/hrisim/status acknowledges it as accepted and applied), and end it when
// the peer's participant goes away, before the push's own end.
#include <signal.h>

#include <cstdio>
#include <string>

#include "net_test_util.h"
#include "process_util.h"

namespace hrisim::net::test {
namespace {

constexpr int kDomain = HRISIM_NET_DOMAIN;

// The newest rt/hrisim/status acknowledgement of (client, seq): its verdict ("" when none) and
// whether a tick applied it.
struct AckSeen {
  std::string verdict;
  bool applied = false;
};

class StatusReader {
 public:
  explicit StatusReader(Participant& p) {
    const dds_entity_t topic = dds_create_topic(p.get(), &hrisim_msgs_msg_dds__Status__desc,
                                                "rt/hrisim/status", nullptr, nullptr);
    reader_ = dds_create_reader(p.get(), topic, nullptr, nullptr);
    if (topic < 0 || reader_ < 0) throw DdsError("status reader");
  }
  /// Takes what arrived; returns the newest ack of (client, seq) seen so far.
  const AckSeen& Take(const std::string& client, std::uint32_t seq) {
    void* samples[16] = {};
    dds_sample_info_t infos[16];
    const dds_return_t n = dds_take(reader_, samples, infos, 16, 16);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* s = static_cast<const hrisim_msgs_msg_dds__Status_*>(samples[i]);
      for (std::uint32_t k = 0; k < s->recent_acks._length; ++k) {
        const hrisim_msgs_msg_dds__PushAck_& a = s->recent_acks._buffer[k];
        if (a.client_id != nullptr && client == a.client_id && a.seq == seq) {
          seen_.verdict = a.verdict != nullptr ? a.verdict : "";
          seen_.applied = seen_.applied || a.applied;
        }
      }
    }
    if (n > 0) dds_return_loan(reader_, samples, n);
    return seen_;
  }

 private:
  dds_entity_t reader_ = 0;
  AckSeen seen_;
};

TEST(DdsRos2PeerTest, AKeylessPushOfARos2NodeMovesTheArm) {
  // The bridge's own type is keyless too: one type on the wire for hrisim's clients and ROS 2's.
  EXPECT_EQ(hrisim_msgs_msg_dds__Push__desc.m_nkeys, 0u);
  hri::Scenario scenario = TestScenario();
  hri::LiveSession session(scenario);
  TickWatch watch;
  watch.Attach(session, scenario);
  DdsOptions options;
  options.domain = kDomain;
  auto bridge = std::make_unique<DdsBridge>(session, options);
  session.Start(true);
  Participant observer(kDomain);
  StatusReader status(observer);

  // 20 N down on link_4 for 5 s.
  Child peer({HRISIM_ROS2_PUSH_PEER, std::to_string(kDomain), "-20", "5"});
  ASSERT_TRUE(peer.WaitOutput("sent", 20.0)) << peer.Output();
  ASSERT_TRUE(WaitFor([&] { return session.Latest()->pushes.size() == 1; }, 5.0))
      << "the bridge took no push of the keyless writer";
  const std::shared_ptr<const hri::Snapshot> first = session.Latest();
  const double applied = first->sim_time;
  EXPECT_NEAR(first->pushes[0].force_world.z(), -20.0, 1e-9);
  EXPECT_EQ(first->push_counters.accepted, 1u);
  // The status acknowledges it: accepted, then applied by a tick.
  ASSERT_TRUE(WaitFor(
      [&] {
        const AckSeen& a = status.Take("ros2-peer", 1);
        return a.verdict == "accepted" && a.applied;
      },
      5.0))
      << "verdict '" << status.Take("ros2-peer", 1).verdict << "'";
  // The elbow gives way: 0.5 s of sim time under the push.
  ASSERT_TRUE(WaitFor([&] { return session.Latest()->sim_time >= applied + 0.5; }, 30.0));
  const double moved = watch.max_elbow_move.load();
  EXPECT_GT(moved, 0.01) << "|q_d - q| rad: the elbow did not move";
  EXPECT_EQ(session.Latest()->pushes.size(), 1u);

  // The node shuts down (its participant deleted, no dispose, as rmw_cyclonedds): the push ends
  // well before its own end (5 s after it began).
  const double before_end = watch.last_push_end.load();
  ASSERT_EQ(kill(peer.pid(), SIGTERM), 0);
  ASSERT_EQ(peer.Wait(10.0), 0) << peer.Output();
  ASSERT_TRUE(WaitFor([&] { return watch.last_push_end.load() != before_end; }, 47.0));
  const double ended_sim = watch.last_push_end.load();
  EXPECT_LT(ended_sim, applied + 4.7);
  EXPECT_TRUE(session.Latest()->pushes.empty());
  EXPECT_EQ(session.Latest()->push_counters.rejected_total(), 0u);
  EXPECT_EQ(session.Latest()->push_counters.accepted, 1u) << "one seq, applied once";
  EXPECT_GT(bridge->stats().duplicates, 0u);
  std::printf("ros2 peer: elbow moved %.4f rad; the push ended %.2f s of sim time before its end\n",
              moved, applied + 5.0 - ended_sim);
  session.Stop();
  bridge.reset();
}

}  // namespace
}  // namespace hrisim::net::test
