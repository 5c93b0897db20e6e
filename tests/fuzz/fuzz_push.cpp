// libFuzzer: pushes from the network to the arbiter. The input is either a stream of DDS samples
// (rt/hrisim/push, rt/hrisim/wrench and raw pushes, decoded with FuzzedDataProvider) or JSON
// bodies of POST /api/push, one a line. Each becomes a push exactly as the bridge or the viewer
// makes it (net/src/dds_samples.h, ParsePushRequest) and goes to a fresh arbiter and to one that
// lives for the whole input (rate limit, client limit, expiry). Checked: the conversion copies the
// fields; a push is accepted only when it is finite and within the limits (README, Limits) and is
// then clamped to them; whatever the arbiter applies is finite and within the limits.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "dds_samples.h"
#include "fuzzed_number.h"
#include "hrisim/control/robot_model.h"
#include "hrisim/hri/simulation/push.h"
#include "viewer_core.h"

namespace {

using hrisim::hri::ActiveWrench;
using hrisim::hri::Push;
using hrisim::hri::PushArbiter;
using hrisim::hri::PushLimits;
using hrisim::hri::PushSource;
using hrisim::hri::PushVerdict;
using hrisim::hri::SubmitResult;

void Require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz_push: invariant violated: %s\n", what);
    std::abort();
  }
}

const hrisim::control::RobotModel& Model() {
  static const hrisim::control::RobotModel model =
      hrisim::control::RobotModel::FromUrdfFile(HRISIM_ASSETS_DIR "/lwr4/lwr4.urdf");
  return model;
}

const std::vector<std::string>& LinkNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& joint : Model().joints()) n.push_back(joint.link_name);
    return n;
  }();
  return names;
}

// Doubles as a network peer may send them: any bit pattern, the edges of the limits, or plain.
double Number(FuzzedDataProvider& in) {
  static const double kSpecial[] = {0.0,
                                    -0.0,
                                    std::numeric_limits<double>::quiet_NaN(),
                                    std::numeric_limits<double>::infinity(),
                                    -std::numeric_limits<double>::infinity(),
                                    std::numeric_limits<double>::max(),
                                    std::numeric_limits<double>::lowest(),
                                    std::numeric_limits<double>::denorm_min(),
                                    std::numeric_limits<double>::min(),
                                    1e154,
                                    150.0,
                                    150.00000001,
                                    20.0,
                                    0.3,
                                    0.30000001,
                                    5.0,
                                    5.0000001,
                                    1.0};
  return hrisim::fuzz::FuzzedNumber(in, kSpecial, 1000.0);
}

std::string Name(FuzzedDataProvider& in) {
  static const char* kNames[] = {"link_1", "link_4", "link_7", "tool", "", "link_0", "base"};
  if (in.ConsumeBool()) return in.PickValueInArray(kNames);
  return in.ConsumeRandomLengthString(80);
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool SameVector(const Eigen::Vector3d& a, double x, double y, double z) {
  return SameBits(a.x(), x) && SameBits(a.y(), y) && SameBits(a.z(), z);
}

bool WithinLimits(const Eigen::Vector3d& v, double limit) {
  return v.allFinite() && v.norm() <= limit * (1.0 + 1e-12);
}

// Submits `push` at `now` to a fresh arbiter and checks the verdict against the limits, then
// what that arbiter applies. Returns the verdict.
PushVerdict CheckOne(const Push& push, double now) {
  const PushLimits limits;
  PushArbiter arbiter(Model(), limits);
  const SubmitResult r = arbiter.Submit(push, now);
  const bool finite = push.point.allFinite() && push.force.allFinite() && push.torque.allFinite() &&
                      std::isfinite(push.start) && std::isfinite(push.duration);
  const bool short_strings = push.link.size() <= limits.max_string_length &&
                             push.client_id.size() <= limits.max_string_length;
  const bool valid = finite && short_strings &&
                     hrisim::hri::PushableLinkIndex(Model(), push.link) >= 0 &&
                     push.point.norm() <= limits.max_point_distance && push.duration > 0.0 &&
                     push.duration <= limits.max_duration;
  Require((r.verdict == PushVerdict::kAccepted) == valid, "accepted exactly the valid pushes");
  if (r.verdict != PushVerdict::kAccepted) {
    Require(!r.message.empty() && r.id == 0, "a rejection says why");
    Require(r.verdict != PushVerdict::kRateLimited && r.verdict != PushVerdict::kTooManyClients,
            "a fresh arbiter has room");
    return r.verdict;
  }
  Require(r.id == 1, "first id");
  // The flags say whether the push was longer than the limit (either answer within rounding).
  auto longer = [](const Eigen::Vector3d& v, double limit, bool flag) {
    const double norm = v.stableNorm();
    return std::abs(norm - limit) <= 1e-12 * limit || flag == (norm > limit);
  };
  Require(longer(push.force, limits.max_force, r.force_clamped), "force clamp flag");
  Require(longer(push.torque, limits.max_torque, r.torque_clamped), "torque clamp flag");
  // Half way through the push every profile is at (or within rounding of) its full value.
  const double start = push.start < 0.0 ? now : push.start;
  std::vector<ActiveWrench> wrenches;
  arbiter.Collect(start + 0.5 * push.duration, wrenches);
  Require(wrenches.size() <= 1, "one push, at most one wrench");
  for (const ActiveWrench& w : wrenches) {
    Require(w.link_index >= 0 && w.link_index < hrisim::control::kDof, "link index");
    Require(WithinLimits(w.force, limits.max_force), "applied force <= 150 N, finite");
    Require(WithinLimits(w.torque, limits.max_torque), "applied torque <= 20 N m, finite");
    Require(WithinLimits(w.point, limits.max_point_distance), "point <= 0.3 m, finite");
    if (push.profile == hrisim::hri::PushProfile::kStep) {
      if (!r.force_clamped) {
        Require(w.force == push.force, "an unclamped step force is applied unchanged");
      } else {  // clamped to the limit along the push's own direction
        Require(std::abs(w.force.norm() - limits.max_force) <= 1e-9 * limits.max_force,
                "a clamped force has the limit's size");
        const Eigen::Vector3d direction =
            (push.force / push.force.cwiseAbs().maxCoeff()).normalized();
        Require(w.force.normalized().dot(direction) > 1.0 - 1e-9,
                "a clamped force keeps its direction");
      }
      if (r.torque_clamped) {
        Require(std::abs(w.torque.norm() - limits.max_torque) <= 1e-9 * limits.max_torque,
                "a clamped torque has the limit's size");
      }
    }
  }
  arbiter.Collect(start + push.duration, wrenches);
  Require(wrenches.empty(), "expired at start + duration");
  return r.verdict;
}

// The arbiter that lives for the whole input: whatever it applies stays within the limits.
struct Feed {
  PushArbiter arbiter{Model()};
  double now = 0.0;
  std::uint64_t submitted = 0;
  std::vector<ActiveWrench> wrenches;

  void Submit(const Push& push) {
    const PushVerdict fresh = CheckOne(push, now);
    const SubmitResult r = arbiter.Submit(push, now);
    ++submitted;
    Require(r.verdict == fresh || r.verdict == PushVerdict::kRateLimited ||
                r.verdict == PushVerdict::kTooManyClients,
            "the same verdict unless rate or client limits apply");
    const hrisim::hri::PushCounters c = arbiter.counters();
    Require(c.accepted + c.rejected_total() == submitted, "every push counted once");
  }
  void EndClient(const std::string& client) { arbiter.EndClient(client); }
  void Advance(double dt) {
    now += dt;
    arbiter.Collect(now, wrenches);
    Require(wrenches.size() <= arbiter.active_count(), "wrenches of active pushes");
    for (const ActiveWrench& w : wrenches) {
      Require(w.link_index >= 0 && w.link_index < hrisim::control::kDof, "link index");
      Require(WithinLimits(w.force, 150.0) && WithinLimits(w.torque, 20.0), "applied wrench");
      Require(WithinLimits(w.point, 0.3), "applied point");
    }
  }
};

void FuzzSamples(FuzzedDataProvider& in) {
  Feed session;
  hrisim::hri::Snapshot snapshot;
  for (int i = 0; i < hrisim::control::kDof; ++i) {
    snapshot.link_poses[static_cast<std::size_t>(i)] = Eigen::Isometry3d::Identity();
  }
  for (int n = 0; n < 64 && in.remaining_bytes() > 0; ++n) {
    switch (in.ConsumeIntegralInRange<int>(0, 4)) {
      case 0: {  // rt/hrisim/push
        std::string client = Name(in), link = Name(in);
        hrisim_msgs_msg_dds__Push_ s{};
        s.client_id = in.ConsumeBool() ? client.data() : nullptr;
        s.link = in.ConsumeBool() ? link.data() : nullptr;
        s.point = {Number(in), Number(in), Number(in)};
        s.force = {Number(in), Number(in), Number(in)};
        s.torque = {Number(in), Number(in), Number(in)};
        s.duration = Number(in);
        s.seq = in.ConsumeIntegral<std::uint32_t>();
        const Push push = hrisim::net::detail::PushFromSample(s);
        Require(push.link == (s.link ? s.link : ""), "link copied");
        Require(push.client_id == (s.client_id ? s.client_id : ""), "client id copied");
        Require(SameVector(push.point, s.point.x, s.point.y, s.point.z), "point copied");
        Require(SameVector(push.force, s.force.x, s.force.y, s.force.z), "force copied");
        Require(SameVector(push.torque, s.torque.x, s.torque.y, s.torque.z), "torque copied");
        Require(SameBits(push.duration, s.duration) && push.start < 0.0, "timing copied");
        Require(push.source == PushSource::kDds, "source dds");
        session.Submit(push);
        break;
      }
      case 1: {  // rt/hrisim/wrench (the bridge names the client after the writer)
        std::string frame = Name(in);
        geometry_msgs_msg_dds__WrenchStamped_ s{};
        s.header.frame_id = in.ConsumeBool() ? frame.data() : nullptr;
        s.wrench.force = {Number(in), Number(in), Number(in)};
        s.wrench.torque = {Number(in), Number(in), Number(in)};
        const std::string client = "wrench-" + std::to_string(in.ConsumeIntegral<std::uint8_t>());
        const bool with_snapshot = in.ConsumeBool();
        const Push push = hrisim::net::detail::PushFromWrench(s, client, LinkNames(),
                                                              with_snapshot ? &snapshot : nullptr);
        Require(push.duration == hrisim::net::detail::kWrenchHold, "wrench hold");
        Require(push.client_id == client && push.source == PushSource::kDds, "wrench client");
        session.EndClient(client);
        session.Submit(push);
        break;
      }
      case 2: {  // any push, as a script or a future source could make it
        Push push;
        push.link = Name(in);
        push.client_id = Name(in);
        push.source = static_cast<PushSource>(in.ConsumeIntegralInRange<int>(0, 4));
        push.point = {Number(in), Number(in), Number(in)};
        push.force = {Number(in), Number(in), Number(in)};
        push.torque = {Number(in), Number(in), Number(in)};
        push.start = Number(in);
        push.duration = Number(in);
        push.profile = static_cast<hrisim::hri::PushProfile>(in.ConsumeIntegralInRange(0, 2));
        session.Submit(push);
        break;
      }
      case 3: {  // a link pose turns the wrench (any rotation)
        const int link = in.ConsumeIntegralInRange(0, hrisim::control::kDof - 1);
        const Eigen::Vector3d axis(Number(in), Number(in), Number(in));
        const double angle = in.ConsumeFloatingPointInRange<double>(-10.0, 10.0);
        if (axis.allFinite() && axis.norm() > 1e-6 && axis.norm() < 1e100) {
          snapshot.link_poses[static_cast<std::size_t>(link)].linear() =
              Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
        }
        break;
      }
      default:  // time passes; some clients end
        session.Advance(in.ConsumeFloatingPointInRange<double>(0.0, 2.0));
        if (in.ConsumeBool()) session.EndClient(Name(in));
        break;
    }
  }
  session.Advance(10.0);
}

void FuzzJson(std::string_view text) {
  Feed session;
  for (int n = 0; n < 64 && !text.empty(); ++n) {
    const std::size_t end = text.find('\n');
    const std::string_view line = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view() : text.substr(end + 1);
    Push push;
    const std::string error = hrisim::net::detail::ParsePushRequest(line, "http", push);
    if (!error.empty()) continue;  // a 400 with the reason
    Require(push.source == PushSource::kHttp && push.start < 0.0, "http push");
    session.Submit(push);
    session.Advance(0.004);
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  Model();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  if (data[0] == '{' || data[0] == '[' || data[0] == ' ') {
    FuzzJson(std::string_view(reinterpret_cast<const char*>(data), size));
  } else {
    FuzzedDataProvider in(data + 1, size - 1);
    FuzzSamples(in);
  }
  return 0;
}
