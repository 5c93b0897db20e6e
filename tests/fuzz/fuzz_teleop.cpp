// libFuzzer: teleoperation samples as they arrive from DDS (rt/hrisim/target PoseStamped,
// rt/hrisim/target_twist TwistStamped, the unstamped Twist of --twist-topic), decoded with
// FuzzedDataProvider into the generated types, from several writers, with liveliness lost and
// time passing. Each goes through what the bridge's listener calls (TeleopFromPose,
// TeleopFromTwist in net/src/dds_samples.h), the admission (hri::TeleopAdmission) and, once
// accepted, what the session does with it: the workspace clip and the online reference stepped
// at the control rate. Checked: the conversion copies the fields and refuses other frames; a
// sample is accepted exactly when it is finite and within the limits (README, Limits) and no
// other source owns the target; every sample is counted once; a clipped target lies in the
// workspace; the reference stays finite, in the workspace and within its speed limits.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#include "dds_samples.h"
#include "fuzzed_number.h"
#include "hrisim/control/online_reference.h"
#include "hrisim/control/robot_model.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/simulation/session.h"
#include "hrisim/hri/simulation/teleop_input.h"

namespace {

using hrisim::hri::TeleopSample;
using hrisim::hri::TeleopVerdict;

void Require(bool ok, const char* what, const std::string& detail = {}) {
  if (!ok) {
    std::fprintf(stderr, "fuzz_teleop: invariant violated: %s %s\n", what, detail.c_str());
    std::abort();
  }
}

struct Env {
  hrisim::control::RobotModel model =
      hrisim::control::RobotModel::FromUrdfFile(HRISIM_ASSETS_DIR "/lwr4/lwr4.urdf");
  hrisim::hri::Scenario scenario = hrisim::hri::ParseScenario(R"(name: fuzz_teleop
duration: 1.0
plant: ideal
robot:
  initial_q: [0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0]
teleop:
  workspace: {min: [-0.8, -0.8, 0.05], max: [0.8, 0.8, 1.2]}
)");
  hrisim::control::Workspace workspace = hrisim::hri::TeleopWorkspace(scenario, model);
  hrisim::control::PoseReference start;
  Env() {
    hrisim::control::ModelData data;
    hrisim::control::ForwardKinematics(model, data, scenario.robot.initial_q);
    start.position = data.tip_pose_world.translation();
    start.rotation = data.tip_pose_world.linear();
  }
};

const Env& Environment() {
  static const Env* env = new Env;  // lives for the whole run (reachable: not a leak)
  return *env;
}

double Number(FuzzedDataProvider& in) {
  static const double kSpecial[] = {0.0,
                                    -0.0,
                                    std::numeric_limits<double>::quiet_NaN(),
                                    std::numeric_limits<double>::infinity(),
                                    std::numeric_limits<double>::max(),
                                    std::numeric_limits<double>::denorm_min(),
                                    1e154,
                                    3.0,
                                    3.0000000001,
                                    2.0,
                                    2.0000000001,
                                    6.283185307179586,
                                    6.2831853072,
                                    1.0,
                                    0.99,
                                    1.01,
                                    0.5};
  return hrisim::fuzz::FuzzedNumber(in, kSpecial, 5.0);
}

std::string Frame(FuzzedDataProvider& in) {
  static const char* kFrames[] = {"world", "tool", "", "base", "World", "tool\n"};
  if (in.ConsumeBool()) return in.PickValueInArray(kFrames);
  return in.ConsumeRandomLengthString(300);
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The admission's rule, written out on its own: finite, within the limits, a short client id.
bool Valid(const TeleopSample& s, const hrisim::hri::TeleopLimits& limits) {
  if (s.client_id.size() > limits.max_client_length) return false;
  switch (s.kind) {
    case TeleopSample::Kind::kTakeControl:
      return true;
    case TeleopSample::Kind::kTarget: {
      if (!s.position.allFinite() || !s.orientation.allFinite()) return false;
      const bool keep = (s.orientation.array() == 0.0).all();
      return s.position.norm() <= limits.max_target_distance &&
             (keep || std::abs(s.orientation.norm() - 1.0) <= 0.01);
    }
    case TeleopSample::Kind::kTwist:
      return s.linear.allFinite() && s.angular.allFinite() &&
             s.linear.norm() <= limits.max_linear_speed &&
             s.angular.norm() <= limits.max_angular_speed;
  }
  return false;
}

bool InWorkspace(const hrisim::control::Workspace& w, const Eigen::Vector3d& p, double slack) {
  return p.allFinite() && (p.array() >= w.box.min().array() - slack).all() &&
         (p.array() <= w.box.max().array() + slack).all() &&
         (p - w.reach_centre).norm() <= w.reach_radius + slack;
}

// The session's side: what Session::ApplyTarget and ApplyTwist do with an accepted sample.
struct Reference {
  explicit Reference(const Env& env) : online(env.start, {}, env.workspace) {}
  hrisim::control::OnlineReference online;
  double t = 0.0;
  Eigen::Quaterniond last_orientation = Eigen::Quaterniond::Identity();

  void Target(const TeleopSample& s, const hrisim::control::Workspace& w) {
    const Eigen::Quaterniond keep(online.reference().rotation);
    // As ApplySessionInput and Session::ApplyTarget read the journalled values.
    const Eigen::Vector4d& o = s.orientation;
    const bool any = o[0] != 0.0 || o[1] != 0.0 || o[2] != 0.0 || o[3] != 0.0;
    const Eigen::Quaterniond wanted =
        any ? Eigen::Quaterniond(o[0], o[1], o[2], o[3]).normalized() : keep;
    const std::optional<hrisim::control::TargetResult> r = online.SetTarget(s.position, wanted);
    Require(r.has_value(), "an admitted target is taken");
    Require(InWorkspace(w, r->position, 1e-9), "the target used lies in the workspace");
    Require(r->clipped == !r->message.empty(), "a clipped target says why");
  }
  void Twist(const TeleopSample& s) {
    const Eigen::Matrix3d to_world =
        s.tool_frame ? online.reference().rotation : Eigen::Matrix3d::Identity();
    Require(online.SetTwist(to_world * s.linear, to_world * s.angular, t + 0.1),
            "an admitted twist is taken");
  }
  void Step(int ticks, const hrisim::control::Workspace& w) {
    const hrisim::control::MotionLimits& m = online.limits();
    for (int k = 0; k < ticks; ++k) {
      t += 0.002;
      const hrisim::control::PoseReference& r = online.Step(t, 0.002);
      Require(r.position.allFinite() && r.rotation.allFinite() && r.velocity.allFinite() &&
                  r.angular_velocity.allFinite(),
              "the reference is finite");
      Require(r.velocity.norm() <= m.linear_velocity * (1.0 + 1e-6) + 1e-9,
              "reference speed within the limit");
      Require(r.angular_velocity.norm() <= m.angular_velocity * (1.0 + 1e-6) + 1e-9,
              "reference angular speed within the limit");
      Require(InWorkspace(w, r.position, 1e-6), "the reference stays in the workspace");
    }
  }
};

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  Environment();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Env& env = Environment();
  FuzzedDataProvider in(data, size);
  hrisim::hri::TeleopAdmission admission;
  const hrisim::hri::TeleopLimits& limits = admission.limits();
  Reference reference(env);
  // The ownership rule, tracked here on its own.
  std::string owner;
  double owner_last = 0.0;
  double now = 100.0;  // s, a monotonic clock
  std::uint64_t submitted = 0, last_id = 0;
  static const char* kWriters[] = {"dds/000000000000000000000001", "dds/000000000000000000000002",
                                   "dds/0123456789abcdef01234567"};
  for (int n = 0; n < 64 && in.remaining_bytes() > 0; ++n) {
    const int what = in.ConsumeIntegralInRange<int>(0, 6);
    if (what >= 5) {  // time passes at the control rate; or a writer's liveliness is lost
      if (what == 5) {
        const int ticks = in.ConsumeIntegralInRange<int>(0, 60);
        now += 0.002 * ticks;
        reference.Step(ticks, env.workspace);
      } else {
        // End answers for the newest owner even after its 0.5 s lapsed (the session then brings
        // a reference already left alone to rest).
        const std::string writer = in.PickValueInArray(kWriters);
        const bool owned = !owner.empty() && owner == writer;
        Require(admission.End(writer) == owned, "End says whether the writer owned the target");
        if (owned) owner.clear();
        Require(admission.Owner(now) != writer, "an ended writer owns nothing");
      }
      continue;
    }
    std::string client = in.PickValueInArray(kWriters);
    if (in.ConsumeIntegralInRange<int>(0, 15) == 0) client = in.ConsumeRandomLengthString(200);
    TeleopSample sample;
    std::string why;
    if (what == 0) {  // rt/hrisim/target
      const std::string frame = Frame(in);
      geometry_msgs_msg_dds__PoseStamped_ m{};
      m.header.frame_id = in.ConsumeBool() ? const_cast<char*>(frame.c_str()) : nullptr;
      m.pose.position = {Number(in), Number(in), Number(in)};
      if (in.ConsumeBool()) {
        m.pose.orientation = {Number(in), Number(in), Number(in), Number(in)};
      } else if (in.ConsumeBool()) {
        m.pose.orientation = {0.0, 1.0, 0.0, 0.0};
      }
      why = hrisim::net::detail::TeleopFromPose(m, client, sample);
      const std::string f = m.header.frame_id ? m.header.frame_id : "";
      Require(why.empty() == (f.empty() || f == "world"), "targets in the world frame only");
      if (why.empty()) {
        Require(sample.kind == TeleopSample::Kind::kTarget && sample.client_id == client,
                "target kind and client");
        Require(SameBits(sample.position.x(), m.pose.position.x) &&
                    SameBits(sample.position.z(), m.pose.position.z) &&
                    SameBits(sample.orientation[0], m.pose.orientation.w) &&
                    SameBits(sample.orientation[1], m.pose.orientation.x) &&
                    SameBits(sample.orientation[3], m.pose.orientation.z),
                "target copied (w, x, y, z)");
      }
    } else if (what <= 2) {  // rt/hrisim/target_twist (stamped) or --twist-topic (unstamped)
      const std::string frame = Frame(in);
      geometry_msgs_msg_dds__Twist_ t{};
      t.linear = {Number(in), Number(in), Number(in)};
      t.angular = {Number(in), Number(in), Number(in)};
      const char* frame_id = what == 1 && in.ConsumeBool() ? frame.c_str() : nullptr;
      if (what == 2) frame_id = "";  // unstamped: the world frame
      why = hrisim::net::detail::TeleopFromTwist(t, frame_id, client, sample);
      const std::string f = frame_id ? frame_id : "";
      Require(why.empty() == (f.empty() || f == "world" || f == "tool"),
              "twists in the world or tool frame only");
      if (why.empty()) {
        Require(sample.kind == TeleopSample::Kind::kTwist && sample.tool_frame == (f == "tool"),
                "twist kind and frame");
        Require(
            SameBits(sample.linear.y(), t.linear.y) && SameBits(sample.angular.z(), t.angular.z),
            "twist copied");
      }
    } else if (what == 3) {  // Take control (the page or POST /api/command)
      sample.kind = TeleopSample::Kind::kTakeControl;
      sample.client_id = client;
    } else {  // a sample of any values from any source (HTTP, the page)
      sample.kind = static_cast<TeleopSample::Kind>(in.ConsumeIntegralInRange(0, 2));
      sample.client_id = client;
      sample.position = {Number(in), Number(in), Number(in)};
      sample.orientation = {Number(in), Number(in), Number(in), Number(in)};
      sample.linear = {Number(in), Number(in), Number(in)};
      sample.angular = {Number(in), Number(in), Number(in)};
      sample.tool_frame = in.ConsumeBool();
    }
    if (!why.empty()) {  // the bridge counts it as a bad frame; it never reaches the admission
      Require(why.size() < 200 && why.find('\0') == std::string::npos, "a short reason");
      continue;
    }
    const bool valid = Valid(sample, limits);
    const std::string current = !owner.empty() && now - owner_last <= 0.5 ? owner : "";
    const hrisim::hri::TeleopResult r = admission.Admit(sample, now);
    ++submitted;
    const hrisim::hri::TeleopCounters& c = admission.counters();
    Require(c.accepted + c.busy + c.dropped == submitted, "every sample counted once");
    if (!valid) {
      Require(r.verdict == TeleopVerdict::kNonFinite || r.verdict == TeleopVerdict::kOversized,
              "an invalid sample is dropped");
      Require(!r.message.empty() && r.id == 0, "a dropped sample says why");
      continue;
    }
    if (!current.empty() && current != sample.client_id) {
      Require(r.verdict == TeleopVerdict::kBusy, "another source owns the target");
      Require(r.message.find(current) != std::string::npos, "busy names the owner");
      continue;
    }
    Require(r.verdict == TeleopVerdict::kAccepted, "a valid sample of the owner is accepted");
    Require(r.took_ownership == current.empty(), "ownership taken when there was none");
    Require(r.id > last_id, "ids grow");
    last_id = r.id;
    owner = sample.client_id;
    owner_last = now;
    Require(admission.Owner(now) == owner, "the sender owns the target");
    if (sample.kind == TeleopSample::Kind::kTarget) {
      // What LiveSession::SubmitTeleop reports and the session then applies.
      const Eigen::Vector4d& o = sample.orientation;
      const Eigen::Matrix3d rotation =
          !(o.array() == 0.0).all()
              ? Eigen::Quaterniond(o[0], o[1], o[2], o[3]).normalized().toRotationMatrix()
              : reference.online.reference().rotation;
      std::string message;
      const Eigen::Vector3d clipped =
          hrisim::control::ClipToWorkspace(env.workspace, sample.position, rotation, message);
      Require(InWorkspace(env.workspace, clipped, 1e-9), "a clipped target lies in the workspace");
      if (message.empty()) Require(clipped == sample.position, "a target inside is kept");
      reference.Target(sample, env.workspace);
    } else if (sample.kind == TeleopSample::Kind::kTwist) {
      reference.Twist(sample);
    }
  }
  reference.Step(50, env.workspace);
  return 0;
}
