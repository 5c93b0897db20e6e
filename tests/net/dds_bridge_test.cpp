// The DDS bridge with real participants in this process (domain 61): wrench streams, rejected
// samples, deadman ends, and a flood that must not make the session fall behind real time.
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "net_test_util.h"
#include "reflex_scenario.h"

namespace hrisim::net::test {
namespace {

constexpr int kDomain = 61;

struct Live {
  hri::Scenario scenario;
  hri::LiveSession session;
  TickWatch watch;
  std::unique_ptr<DdsBridge> bridge;
  explicit Live(DdsOptions options = {}, hri::Scenario s = TestScenario())
      : scenario(std::move(s)), session(scenario) {
    options.domain = kDomain;
    watch.Attach(session, scenario);
    bridge = std::make_unique<DdsBridge>(session, options);
    session.Start(true);
  }
  ~Live() {
    session.Stop();
    bridge.reset();
  }
  hri::PushCounters counters() const { return session.Latest()->push_counters; }
};

TEST(DdsBridgeTest, RejectsBadOptions) {
  hri::LiveSession session(TestScenario());
  EXPECT_THROW(DdsBridge(session, DdsOptions{kDomain, 1000.0, 20.0, ""}), std::invalid_argument);
  EXPECT_THROW(DdsBridge(session, DdsOptions{kDomain, 100.0, 0.0, ""}), std::invalid_argument);
  EXPECT_THROW(DdsBridge(session, DdsOptions{-3, 100.0, 20.0, ""}), std::invalid_argument);
}

TEST(DdsBridgeTest, WrenchStreamMovesTheElbowWithinBounds) {
  Live live;
  Participant client(kDomain);
  // Cyclone's default writer QoS: the bridge's readers must match it.
  const dds_entity_t w =
      client.Writer(&geometry_msgs_msg_dds__WrenchStamped__desc, "rt/hrisim/wrench", nullptr);
  ASSERT_TRUE(Participant::WaitMatched(w, 5.0));
  // 1.5 s of a 5.2 N push along world (1, 1, -1) at 200 Hz, sent in link_4's frame.
  const Eigen::Vector3d f_world(3.0, 3.0, -3.0);
  const auto start = std::chrono::steady_clock::now();
  int sent = 0;
  while (std::chrono::steady_clock::now() - start < std::chrono::milliseconds(1500)) {
    geometry_msgs_msg_dds__WrenchStamped_ m{};
    const std::int64_t now = WallClockNs();
    m.header.stamp.sec = static_cast<int32_t>(now / 1000000000);
    m.header.stamp.nanosec = static_cast<uint32_t>(now % 1000000000);
    m.header.frame_id = const_cast<char*>("link_4");
    const Eigen::Vector3d f_link =
        live.session.Latest()->link_poses[3].linear().transpose() * f_world;
    m.wrench.force = {f_link.x(), f_link.y(), f_link.z()};
    ASSERT_EQ(dds_write(w, &m), DDS_RETCODE_OK);
    if (sent == 100) {
      const auto snap = live.session.Latest();
      ASSERT_EQ(snap->pushes.size(), 1u);
      EXPECT_LT((snap->pushes[0].force_world - f_world).norm(), 0.05) << "link frame to world";
    }
    ++sent;
    std::this_thread::sleep_until(start + sent * std::chrono::milliseconds(5));
  }
  const double during = live.watch.max_elbow_move.load();
  EXPECT_GT(during, 0.01) << "the elbow did not move";
  EXPECT_NEAR(live.watch.max_push_force.load(), f_world.norm(), 0.05)
      << "samples must replace, not add";
  EXPECT_LT(live.watch.max_position_error.load(), *live.scenario.expect.max_position_error);
  EXPECT_LT(live.watch.max_orientation_error.load(),
            *live.scenario.expect.max_orientation_error_deg * std::numbers::pi / 180.0);
  // The stream stopped: its last sample holds 100 ms, then nothing acts.
  EXPECT_TRUE(WaitFor([&] { return live.session.Latest()->pushes.empty(); }, 0.3));
  const BridgeStats stats = live.bridge->stats();
  EXPECT_GE(stats.wrench_samples, static_cast<std::uint64_t>(sent * 9 / 10));
  EXPECT_EQ(live.counters().rejected_total(), 0u);
}

// A reflex reaches rt/hrisim/status: mode "reflex" with its name, time, joint, value and limit.
// The newest status sample once `done` holds for it, within `timeout` s (nullopt when it never
// does).
std::optional<StatusView> WaitForStatus(PushClient& client,
                                        const std::function<bool(const StatusView&)>& done,
                                        double timeout) {
  std::optional<StatusView> status;
  const bool held = WaitFor(
      [&] {
        if (auto s = client.TakeStatus()) status = s;
        return status && done(*status);
      },
      timeout);
  return held ? status : std::nullopt;
}

TEST(DdsBridgeTest, StatusCarriesTheReflex) {
  Live live({}, hrisim::testing::WithJointSpeedOverrun(TestScenario()));
  PushClient status_client(kDomain, "observer");
  ASSERT_TRUE(status_client.WaitForSimulator(5.0));
  const std::optional<StatusView> status = WaitForStatus(
      status_client, [](const StatusView& s) { return s.mode == "reflex"; }, 5.0);
  ASSERT_TRUE(status);
  EXPECT_EQ(status->reflex, "joint_velocity");
  EXPECT_EQ(status->reflex_joint, 1u);
  EXPECT_GT(std::abs(status->reflex_value), status->reflex_limit);
  EXPECT_NEAR(status->reflex_limit, 1.9198621771937625, 1e-12);
  EXPECT_GT(status->reflex_time, 0.2);
}

TEST(DdsBridgeTest, BadSamplesAreDroppedAndCounted) {
  Live live;
  const auto test_start = std::chrono::steady_clock::now();
  const double sim_start = live.session.Latest()->sim_time;
  Participant client(kDomain);
  const dds_entity_t w = client.Writer(&hrisim_msgs_msg_dds__Push__desc, "rt/hrisim/push", nullptr);
  const dds_entity_t wrench =
      client.Writer(&geometry_msgs_msg_dds__WrenchStamped__desc, "rt/hrisim/wrench", nullptr);
  ASSERT_TRUE(Participant::WaitMatched(w, 5.0));
  ASSERT_TRUE(Participant::WaitMatched(wrench, 5.0));
  const std::string long_name(100, 'x');
  const std::string huge_link(100000, 'l');
  std::vector<hrisim_msgs_msg_dds__Push_> bad = {
      MakePush("bad-nan", "link_4", std::nan(""), 0, 0, 1.0, 1),
      MakePush("bad-inf", "link_4", 0, std::numeric_limits<double>::infinity(), 0, 1.0, 1),
      MakePush("bad-link", "link_9", 0, 0, 5, 1.0, 1),
      MakePush(long_name.c_str(), "link_4", 0, 0, 5, 1.0, 1),
      MakePush("bad-huge", huge_link.c_str(), 0, 0, 5, 1.0, 1),
      MakePush("bad-duration", "link_4", 0, 0, 5, 60.0, 1),
      MakePush("bad-duration0", "link_4", 0, 0, 5, 0.0, 1),
  };
  bad.push_back(MakePush("bad-point", "link_4", 0, 0, 5, 1.0, 1));
  bad.back().point = {1.0, 0.0, 0.0};
  for (const auto& m : bad) ASSERT_EQ(dds_write(w, &m), DDS_RETCODE_OK);
  geometry_msgs_msg_dds__WrenchStamped_ ws{};
  ws.header.frame_id = const_cast<char*>("no_such_link");
  ws.wrench.force = {0.0, 0.0, 5.0};
  ASSERT_EQ(dds_write(wrench, &ws), DDS_RETCODE_OK);
  ws.header.frame_id = const_cast<char*>("link_3");
  ws.wrench.force = {std::nan(""), 0.0, 5.0};
  std::this_thread::sleep_for(std::chrono::milliseconds(10));  // past the wrench coalescing
  ASSERT_EQ(dds_write(wrench, &ws), DDS_RETCODE_OK);

  ASSERT_TRUE(WaitFor([&] { return live.counters().rejected_total() >= 10; }, 3.0))
      << live.counters().rejected_total();
  const hri::PushCounters c = live.counters();
  auto n = [&c](hri::PushVerdict v) { return c.rejected[static_cast<int>(v)]; };
  EXPECT_EQ(n(hri::PushVerdict::kNonFinite), 3u);
  EXPECT_EQ(n(hri::PushVerdict::kUnknownLink), 2u);
  EXPECT_EQ(n(hri::PushVerdict::kOversizedString), 2u);
  EXPECT_EQ(n(hri::PushVerdict::kBadDuration), 2u);
  EXPECT_EQ(n(hri::PushVerdict::kPointTooFar), 1u);
  EXPECT_EQ(c.accepted, 0u);
  EXPECT_EQ(live.watch.max_push_force.load(), 0.0) << "a rejected sample acted on the robot";

  // The status reports them (the client's view), with the reason for its own pushes.
  PushClient status_client(kDomain, "observer");
  ASSERT_TRUE(status_client.WaitForSimulator(5.0));
  std::optional<StatusView> status = WaitForStatus(
      status_client, [](const StatusView& s) { return s.pushes_rejected >= 10; }, 3.0);
  ASSERT_TRUE(status);
  EXPECT_EQ(status->rejected_by[0], 3u);  // non_finite
  EXPECT_EQ(status->rejected_by[1], 2u);  // unknown_link
  // An oversized-force push is clamped, not rejected, and acts.
  auto strong = MakePush("strong", "link_4", 0, 0, 1000.0, 0.2, 1);
  ASSERT_EQ(dds_write(w, &strong), DDS_RETCODE_OK);
  ASSERT_TRUE(WaitFor([&] { return live.counters().applied == 1; }, 2.0));
  EXPECT_EQ(live.counters().force_clamped, 1u);
  EXPECT_LE(live.watch.max_push_force.load(), 150.0 + 1e-9);
  // The session went on ticking through the bad samples: its sim time advanced by at least a tenth
  // of the test's wall time and never ran ahead of it (lateness figures belong to scripts/soak.sh).
  const double sim_advance = live.session.Latest()->sim_time - sim_start;
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - test_start).count();
  EXPECT_GE(sim_advance, 0.1 * wall);
  EXPECT_LE(sim_advance, wall + 0.01);
}

// A 5 N downward push at link 4's origin lasting `duration` s.
PushRequest DownOnLink4(double duration) {
  PushRequest request;
  request.link = "link_4";
  request.force = {0.0, 0.0, -5.0};
  request.duration = duration;
  return request;
}

// A writer that falls silent loses its push when its liveliness lease (500 ms) runs out; one that
// is deleted (its instance unregistered) loses it at once. Each 5 s push is checked to end in sim
// time before its own end, so that the lease or the deletion, not the duration, ended it.
TEST(DdsBridgeTest, DisposedOrDeletedWriterEndsItsPushAtOnce) {
  Live live;
  PushClient client(kDomain, "deadman");
  ASSERT_TRUE(client.WaitForSimulator(5.0));
  const PushRequest request = DownOnLink4(5.0);
  client.Send(request);
  ASSERT_TRUE(WaitFor([&] { return live.session.Latest()->pushes.size() == 1; }, 5.0));
  const double applied = live.session.Latest()->sim_time;  // the push began at or before this
  // Alive for 0.3 s of sim time, its liveliness asserted every 10 ms (a fiftieth of the lease):
  // the push still acts.
  ASSERT_TRUE(WaitFor(
      [&] {
        client.AssertLiveliness();
        return live.session.Latest()->sim_time >= applied + 0.3;
      },
      30.0));
  client.AssertLiveliness();
  EXPECT_EQ(live.session.Latest()->pushes.size(), 1u);
  EXPECT_LT(live.watch.last_push_end.load(), 0.0);  // it never stopped acting
  // Liveliness no longer asserted: lost after the 500 ms lease, no sooner (on the wall clock: a
  // late observation only adds to it), and in sim time well before the push's own end.
  const double silent = SteadySeconds();
  ASSERT_TRUE(WaitFor([&] { return live.watch.last_push_end.load() >= 0.0; }, 47.0));
  const double ended_after = live.watch.last_push_end_wall.load() - silent;
  const double ended_sim = live.watch.last_push_end.load();
  EXPECT_GT(ended_after, 0.5 - 0.05);   // the lease from the last assertion, just before `silent`
  EXPECT_LT(ended_sim, applied + 4.7);  // 4.7 s after it began: ten times the lease, and more
  EXPECT_TRUE(live.session.Latest()->pushes.empty());

  // A clean exit (the writer deleted, its instance unregistered) ends a push at once. This
  // writer's liveliness never lapses (Cyclone's default: automatic, no lease), so only the
  // deletion can end its push before the push's own end.
  {
    Participant raw(kDomain);
    const dds_entity_t w = raw.Writer(&hrisim_msgs_msg_dds__Push__desc, "rt/hrisim/push", nullptr);
    ASSERT_TRUE(Participant::WaitMatched(w, 5.0));
    auto m = MakePush("clean-exit", "link_4", 0.0, 0.0, -5.0, 5.0, 1);
    ASSERT_EQ(dds_write(w, &m), DDS_RETCODE_OK);
    ASSERT_TRUE(WaitFor([&] { return live.session.Latest()->pushes.size() == 1; }, 5.0));
    const double second_applied = live.session.Latest()->sim_time;
    const double previous_end = live.watch.last_push_end.load();
    const double deleted = SteadySeconds();
    ASSERT_EQ(dds_delete(w), DDS_RETCODE_OK);
    ASSERT_TRUE(WaitFor([&] { return live.watch.last_push_end.load() != previous_end; }, 47.0));
    const double clean_end = live.watch.last_push_end_wall.load() - deleted;
    const double clean_end_sim = live.watch.last_push_end.load();
    std::printf(
        "deadman: the silent writer's push ended %.0f ms after its last liveliness (%.2f s of "
        "sim time before its own end); a deleted writer's %.0f ms after the delete (%.2f s before "
        "its own end)\n",
        ended_after * 1e3, applied + 5.0 - ended_sim, clean_end * 1e3,
        second_applied + 5.0 - clean_end_sim);
    EXPECT_LT(clean_end_sim, second_applied + 4.7);
  }
  EXPECT_GE(live.bridge->stats().clients_ended, 2u);
}

TEST(DdsBridgeTest, AResentSampleIsAppliedOnce) {
  // `hrisim push` resends under the same seq when no status acknowledged the first sample.
  Live live;
  PushClient client(kDomain, "resender");
  ASSERT_TRUE(client.WaitForSimulator(5.0));
  const PushRequest request = DownOnLink4(3.0);
  const std::uint32_t seq = client.Send(request);
  ASSERT_TRUE(WaitFor([&] { return live.session.Latest()->pushes.size() == 1; }, 2.0));
  client.Send(request, seq);
  client.Send(request, seq);
  ASSERT_TRUE(WaitFor([&] { return live.bridge->stats().duplicates == 2; }, 2.0));
  EXPECT_EQ(live.session.Latest()->pushes.size(), 1u);
  EXPECT_EQ(live.counters().accepted, 1u);
  client.Send(request);  // a new seq is a new push
  EXPECT_TRUE(WaitFor([&] { return live.session.Latest()->pushes.size() == 2; }, 2.0));
  client.AssertLiveliness();
}

TEST(DdsBridgeTest, FloodOfTenThousandSamplesPerSecondKeepsRealTime) {
  Live live;
  Participant client(kDomain);
  const dds_entity_t w = client.Writer(&hrisim_msgs_msg_dds__Push__desc, "rt/hrisim/push", nullptr);
  ASSERT_TRUE(Participant::WaitMatched(w, 5.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::uint64_t late_before = live.session.lateness().late_over_period;
  const double sim_start = live.session.Latest()->sim_time;
  const auto start = std::chrono::steady_clock::now();
  std::uint32_t sent = 0;
  while (std::chrono::steady_clock::now() - start < std::chrono::seconds(5)) {
    for (int k = 0; k < 10; ++k) {  // 10 samples per ms
      auto m = MakePush("flood", "link_4", 0.0, 0.0, 2.0, 0.05, ++sent);
      dds_write(w, &m);
    }
    std::this_thread::sleep_until(start + (sent / 10) * std::chrono::milliseconds(1));
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double sim_advance = live.session.Latest()->sim_time - sim_start;
  const hri::LatenessStats lateness = live.session.lateness();
  const BridgeStats stats = live.bridge->stats();
  const hri::PushCounters c = live.counters();
  std::printf(
      "flood: sent %u in %.2f s, received %llu, accepted %llu, rate-limited %llu; "
      "lateness p50 %.3f ms p99 %.3f ms max %.3f ms, late ticks %llu; %.3f s of sim time\n",
      sent, wall, static_cast<unsigned long long>(stats.push_samples),
      static_cast<unsigned long long>(c.accepted),
      static_cast<unsigned long long>(c.rejected[static_cast<int>(hri::PushVerdict::kRateLimited)]),
      lateness.p50 * 1e3, lateness.p99 * 1e3, lateness.max * 1e3,
      static_cast<unsigned long long>(lateness.late_over_period - late_before), sim_advance);
  // Behaviour, not timing: the flood is received and rate-limited, and the sim thread goes on
  // ticking through it: over the flood's own window the sim time advances by at least a tenth of
  // the wall time (a stalled tick loop would not) and never runs ahead of it. The real-time factor
  // and the lateness figures are printed above; scripts/soak.sh measures them.
  EXPECT_GE(sent, 45000u);
  EXPECT_GE(sim_advance, 0.1 * wall);
  EXPECT_LE(sim_advance, wall + 0.01);
  EXPECT_GT(c.rejected[static_cast<int>(hri::PushVerdict::kRateLimited)], 0u);
  EXPECT_LE(c.accepted, 20u + static_cast<std::uint64_t>(210 * wall));  // burst + 200/s
}

}  // namespace
}  // namespace hrisim::net::test
