// libFuzzer: the clients' reading of rt/hrisim/status, the simulator's answer that `hrisim push`
// and `hrisim target` decide on (a peer on the DDS domain may send anything). A stream of status
// samples, decoded with FuzzedDataProvider into the generated type as Cyclone DDS delivers it,
// goes through StatusFromSample (net/src/dds_samples.h), AnswerOf and one TargetWatch. Checked:
// numbers are copied unchanged and text comes out printable and bounded (the commands print it);
// a push is answered only by an ack of its own (client, seq), a rejection first; a target is
// reached only when the status names this client the owner, with finite values within the
// tolerances and the reference resting on the goal; "busy" only after statuses that named
// another owner, while this client never owned the target.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "dds_samples.h"
#include "hrisim/net/dds_client.h"

namespace {

using hrisim::net::PushAnswer;
using hrisim::net::StatusView;
using hrisim::net::TargetWatch;

constexpr const char* kClient = "dds/0123456789abcdef01234567";  // this client
constexpr std::uint32_t kSeq = 3;

void Require(bool ok, const char* what, const std::string& detail = {}) {
  if (!ok) {
    std::fprintf(stderr, "fuzz_status: invariant violated: %s %s\n", what, detail.c_str());
    std::abort();
  }
}

double Number(FuzzedDataProvider& in) {
  static const double kSpecial[] = {0.0,
                                    -0.0,
                                    std::numeric_limits<double>::quiet_NaN(),
                                    std::numeric_limits<double>::infinity(),
                                    -std::numeric_limits<double>::infinity(),
                                    1.0,
                                    0.5,
                                    0.1,
                                    0.4,
                                    1e300,
                                    0.70710678118654752};
  switch (in.ConsumeIntegralInRange<int>(0, 3)) {
    case 0: {
      const std::uint64_t bits = in.ConsumeIntegral<std::uint64_t>();
      double v;
      std::memcpy(&v, &bits, sizeof v);
      return v;
    }
    case 1:
      return in.PickValueInArray(kSpecial);
    case 2:
      return in.ConsumeFloatingPointInRange<double>(-1.0, 1.0);
    default:
      return in.ConsumeFloatingPointInRange<double>(0.49, 0.51);  // near the target
  }
}

// Text as a peer may send it: the values the commands look for, or any bytes (Cyclone delivers
// NUL-terminated strings; a null pointer reads as empty).
std::string Text(FuzzedDataProvider& in) {
  static const char* kTexts[] = {kClient,
                                 "accepted",
                                 "reflex",
                                 "running",
                                 "unknown_link",
                                 "cli-1",
                                 "dds/ffffffffffffffffffffffff",
                                 "",
                                 "\x1b[2J\x1b]0;x\a"};
  if (in.ConsumeBool()) return in.PickValueInArray(kTexts);
  return in.ConsumeRandomLengthString(2000);
}

struct Texts {  // the strings a sample points to, kept alive while it is read
  std::vector<std::string> values;
  char* Take(FuzzedDataProvider& in) {
    if (in.ConsumeIntegralInRange<int>(0, 15) == 0) return nullptr;
    values.push_back(Text(in));
    return values.back().data();
  }
  Texts() { values.reserve(256); }
};

void Pose(FuzzedDataProvider& in, geometry_msgs_msg_dds__Pose_& p) {
  p.position = {Number(in), Number(in), Number(in)};
  p.orientation = {Number(in), Number(in), Number(in), Number(in)};  // x, y, z, w
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Printable and bounded: what a command may write to a terminal.
void CheckText(const std::string& out, const char* raw, const char* what) {
  Require(out.size() <= 4 * 1024, "status text bounded:", what);
  for (const char c : out) {
    const auto u = static_cast<unsigned char>(c);
    Require(u >= 0x20 && u != 0x7f, "status text without control characters:", what);
  }
  const std::string in = raw ? raw : "";
  bool plain = in.size() <= 1024;
  for (const char c : in) {
    const auto u = static_cast<unsigned char>(c);
    plain = plain && u >= 0x20 && u != 0x7f;
  }
  if (plain) Require(out == in, "plain short text copied unchanged:", what);
}

double Distance(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

bool Finite(const std::array<double, 3>& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

bool Unit(const std::array<double, 4>& q) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  return std::isfinite(n) && std::abs(n - 1.0) <= 1e-6;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  // The command's target: a point near (0.5, 0.5, 0.5), sometimes an orientation.
  const std::array<double, 3> position{0.5, 0.5, 0.5};
  std::optional<std::array<double, 4>> orientation;
  if (in.ConsumeBool()) orientation = std::array<double, 4>{0.0, 1.0, 0.0, 0.0};
  const double tolerance = 0.005, angle_tolerance = 0.035;
  TargetWatch watch(kClient, position, orientation, tolerance, angle_tolerance);
  bool owned = false;
  int other_owner = 0;
  for (int n = 0; n < 24 && in.remaining_bytes() > 0; ++n) {
    Texts texts;
    hrisim_msgs_msg_dds__Status_ s{};
    s.scenario = texts.Take(in);
    s.mode = texts.Take(in);
    s.sim_time = Number(in);
    Pose(in, s.tool_pose);
    Pose(in, s.desired_pose);
    s.position_error = Number(in);
    for (double& g : s.gamma) g = Number(in);
    s.pushes_accepted = in.ConsumeIntegral<std::uint64_t>();
    s.rejected_rate_limited = in.ConsumeIntegral<std::uint64_t>();
    s.realtime_factor = Number(in);
    std::vector<hrisim_msgs_msg_dds__PushAck_> acks(in.ConsumeIntegralInRange<std::size_t>(0, 8));
    for (hrisim_msgs_msg_dds__PushAck_& a : acks) {
      a = {};
      a.client_id = in.ConsumeBool() ? const_cast<char*>(kClient) : texts.Take(in);
      a.seq = in.ConsumeBool() ? kSeq : in.ConsumeIntegral<std::uint32_t>();
      a.verdict = texts.Take(in);
      a.applied = in.ConsumeBool();
      a.applied_sim_time = Number(in);
      a.applied_stamp.sec = in.ConsumeIntegral<std::int32_t>();
      a.applied_stamp.nanosec = in.ConsumeIntegral<std::uint32_t>();
    }
    s.recent_acks._length = static_cast<std::uint32_t>(acks.size());
    s.recent_acks._maximum = s.recent_acks._length;
    s.recent_acks._buffer = acks.data();
    s.reflex = texts.Take(in);
    s.reflex_joint = in.ConsumeIntegral<std::uint32_t>();
    s.teleop_live = in.ConsumeBool();
    s.teleop_owner = in.ConsumeBool() ? const_cast<char*>(kClient) : texts.Take(in);
    s.teleop_message = texts.Take(in);
    s.teleop_has_target = in.ConsumeBool();
    Pose(in, s.teleop_target);
    s.teleop_at_rest = in.ConsumeBool();
    s.recording = texts.Take(in);
    s.controller = texts.Take(in);
    if (in.ConsumeBool()) {  // a status of a simulator holding this very target
      s.teleop_owner = const_cast<char*>(kClient);
      s.teleop_has_target = true;
      s.teleop_target.position = {0.5, 0.5, 0.5};
      s.desired_pose.position = s.teleop_target.position;
      s.teleop_at_rest = true;
    }

    const StatusView v = hrisim::net::detail::StatusFromSample(s);
    CheckText(v.scenario, s.scenario, "scenario");
    CheckText(v.mode, s.mode, "mode");
    CheckText(v.reflex, s.reflex, "reflex");
    CheckText(v.teleop_owner, s.teleop_owner, "teleop_owner");
    CheckText(v.teleop_message, s.teleop_message, "teleop_message");
    CheckText(v.recording, s.recording, "recording");
    CheckText(v.controller, s.controller, "controller");
    Require(SameBits(v.sim_time, s.sim_time) &&
                SameBits(v.tool_position[0], s.tool_pose.position.x) &&
                SameBits(v.tool_orientation[0], s.tool_pose.orientation.w) &&
                SameBits(v.gamma[6], s.gamma[6]) && v.pushes_accepted == s.pushes_accepted &&
                v.rejected_by[6] == s.rejected_rate_limited,
            "numbers copied");
    Require(v.teleop_target.has_value() == s.teleop_has_target, "teleop target present");
    Require(v.acks.size() == acks.size(), "every ack read");
    for (std::size_t k = 0; k < acks.size(); ++k) {
      CheckText(v.acks[k].client_id, acks[k].client_id, "ack client_id");
      CheckText(v.acks[k].verdict, acks[k].verdict, "ack verdict");
      Require(v.acks[k].seq == acks[k].seq && v.acks[k].applied == acks[k].applied, "ack copied");
    }

    // hrisim push: only its own acks answer it, a rejection first.
    const PushAnswer answer = hrisim::net::AnswerOf(v, kClient, kSeq);
    bool rejected = false, applied = false, accepted = false;
    for (const hrisim::net::PushAckView& a : v.acks) {
      if (a.client_id != kClient || a.seq != kSeq) continue;
      rejected = rejected || a.verdict != "accepted";
      applied = applied || (a.verdict == "accepted" && a.applied);
      accepted = true;
    }
    const PushAnswer::State expected = rejected   ? PushAnswer::State::kRejected
                                       : applied  ? PushAnswer::State::kApplied
                                       : accepted ? PushAnswer::State::kAccepted
                                                  : PushAnswer::State::kNone;
    Require(answer.state == expected, "the push's answer");
    if (answer.state != PushAnswer::State::kNone) {
      Require(answer.ack.client_id == kClient && answer.ack.seq == kSeq, "its own ack");
    }

    // hrisim target.
    std::string note;
    const TargetWatch::State state = watch.Update(v, note);
    CheckText(note, note.c_str(), "note");
    const bool ours = v.teleop_owner == kClient && v.teleop_target.has_value();
    owned = owned || ours;
    if (!ours && !v.teleop_owner.empty() && v.teleop_owner != kClient) ++other_owner;
    switch (state) {
      case TargetWatch::State::kReflex:
        Require(v.mode == "reflex", "reflex only when the mode says so");
        break;
      case TargetWatch::State::kBusy:
        Require(!owned && !ours, "busy only while never the owner");
        Require(other_owner >= 6 && v.teleop_owner != kClient,
                "busy only after statuses that named another owner");
        break;
      case TargetWatch::State::kReached: {
        Require(ours && v.mode != "reflex", "reached only as the owner with a target");
        const std::array<double, 3>& goal = *v.teleop_target;
        Require(Finite(goal) && Finite(v.tool_position) && Finite(v.desired_position),
                "reached on finite positions");
        Require(Distance(v.tool_position, goal) <= tolerance, "reached within the tolerance");
        Require(Distance(v.desired_position, goal) <= 1e-5 && v.teleop_at_rest,
                "reached with the reference resting on the goal");
        if (orientation) {
          Require(Unit(v.tool_orientation) && Unit(v.desired_orientation),
                  "reached on unit quaternions");
          Require(hrisim::net::QuaternionAngle(v.tool_orientation, *orientation) <= angle_tolerance,
                  "reached within the angle tolerance");
        }
        Require(watch.distance() >= 0.0 && watch.distance() <= tolerance, "the distance it says");
        return 0;  // the command exits
      }
      case TargetWatch::State::kWaiting:
        break;
    }
    if (state != TargetWatch::State::kWaiting) return 0;
  }
  return 0;
}
