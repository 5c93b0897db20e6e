// The scenario file's `pushes` (scripted pushes) and `inputs` (a recorded session's inputs), within
// the bounds of live ones (scenario_sections.h).
#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <string>

#include "hrisim/hri/simulation/push.h"
#include "hrisim/hri/simulation/teleop_input.h"
#include "scenario_sections.h"
#include "yaml_fields.h"

namespace hrisim::hri::scenario_yaml {
namespace {

using control::ModelError;
using control::RobotModel;

}  // namespace

namespace {

ScriptedPush ParsePush(const YAML::Node& node, const std::string& path, const RobotModel& model,
                       double scenario_duration) {
  const Fields f(node, path, {"start", "duration", "link", "point", "force", "torque", "profile"});
  if (!node.IsMap()) Fail(path, "expected a mapping of keys, got " + Describe(node));
  const PushLimits limits;  // a scripted push obeys the bounds of a live one
  ScriptedPush push;
  if (f.Has("start")) {
    push.start = NonNegative(f.Get("start"), f.PathOf("start"), "s");
    CheckStartsInTime(push.start, f.PathOf("start"), scenario_duration);
  }
  {
    const std::string p = f.PathOf("duration");
    push.duration =
        InRange(Number(f.Require("duration"), p), p, 0.0, true, limits.max_duration, false, "s");
  }
  {
    const std::string p = f.PathOf("link");
    push.link = String(f.Require("link"), p);
    // The links of `hrisim push` and the page: the moving links and `tool` (link_7's frame).
    if (PushableLinkIndex(model, push.link) < 0) {
      bool base = false;
      try {
        base = model.LinkIndex(push.link) < 0;
      } catch (const ModelError&) {
      }
      if (base) Fail(p, Quote(push.link) + " is the fixed base and cannot be pushed");
      std::vector<std::string> links;
      for (const auto& joint : model.joints()) links.push_back(joint.link_name);
      links.push_back("tool");
      Fail(p, "unknown link " + Quote(push.link) + DidYouMean(push.link, links) +
                  "; expected one of " + Join(links));
    }
  }
  if (f.Has("point")) {
    push.point = BoundedVector3(f.Get("point"), f.PathOf("point"), limits.max_point_distance, "m");
  }
  push.force = BoundedVector3(f.Require("force"), f.PathOf("force"), limits.max_force, "N");
  if (f.Has("torque")) {
    push.torque = BoundedVector3(f.Get("torque"), f.PathOf("torque"), limits.max_torque, "N m");
  }
  if (f.Has("profile")) {
    push.profile = static_cast<PushProfile>(
        Enum(f.Get("profile"), f.PathOf("profile"), {"step", "ramp", "half_sine", "fade"}));
  }
  return push;
}

}  // namespace

void ParsePushes(const YAML::Node& list, const RobotModel& model, double scenario_duration,
                 std::vector<ScriptedPush>& pushes) {
  if (!list.IsDefined() || list.IsNull()) return;
  if (!list.IsSequence()) Fail("pushes", "expected a list of pushes, got " + Describe(list));
  for (std::size_t i = 0; i < list.size(); ++i) {
    pushes.push_back(ParsePush(list[i], Index("pushes", i), model, scenario_duration));
  }
}
namespace {

std::uint64_t Id(const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar()) Fail(path, "expected a whole number >= 0, got " + Describe(node));
  const std::string& text = node.Scalar();
  if (text.empty() || text.size() > 20 ||
      !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    Fail(path, "expected a whole number >= 0, got " + Quote(text));
  }
  errno = 0;
  const unsigned long long value = std::strtoull(text.c_str(), nullptr, 10);
  if (errno == ERANGE) Fail(path, Quote(text) + " is beyond 2^64 - 1");
  return value;
}

}  // namespace

// The `inputs` list of a recording turned into a scenario: each entry is `t` and one input.
void ParseInputs(const YAML::Node& list, const RobotModel& model, double scenario_duration,
                 std::vector<ScriptedInput>& inputs) {
  if (!list.IsDefined() || list.IsNull()) return;
  if (!list.IsSequence()) Fail("inputs", "expected a list of inputs, got " + Describe(list));
  const PushLimits limits;
  const std::vector<std::string> kinds = {"push",   "end_client", "take_control",
                                          "target", "twist",      "teleop_stop"};
  double last = 0.0;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string path = Index("inputs", i);
    std::vector<std::string> allowed = kinds;
    allowed.insert(allowed.begin(), "t");
    const Fields f(list[i], path, allowed);
    if (!list[i].IsMap()) Fail(path, "expected a mapping of keys, got " + Describe(list[i]));
    ScriptedInput scripted;
    scripted.t = NonNegative(f.Require("t"), f.PathOf("t"), "s");
    CheckStartsInTime(scripted.t, f.PathOf("t"), scenario_duration);
    if (scripted.t < last) Fail(f.PathOf("t"), "inputs must be in time order");
    last = scripted.t;
    int given = 0;
    for (const std::string& k : kinds) given += f.Has(k);
    if (given != 1) Fail(path, "give exactly one of " + Join(kinds));
    SessionInput& in = scripted.input;
    if (f.Has("push")) {
      in.kind = SessionInput::Kind::kPush;
      const Fields p(f.Get("push"), f.PathOf("push"),
                     {"id", "client", "link", "point", "force", "torque", "start", "duration",
                      "profile", "force_clamped", "torque_clamped"});
      AdmittedPush& push = in.push;
      push.id = Id(p.Require("id"), p.PathOf("id"));
      if (p.Has("client")) push.client = Id(p.Get("client"), p.PathOf("client"));
      const std::string link = String(p.Require("link"), p.PathOf("link"));
      push.link_index = PushableLinkIndex(model, link);
      if (push.link_index < 0) Fail(p.PathOf("link"), "unknown link " + Quote(link));
      auto vector = [&p](const char* key, double bound, const char* unit,
                         std::array<double, 3>& out) {
        if (!p.Has(key)) return;
        const Eigen::Vector3d v = BoundedVector3(p.Get(key), p.PathOf(key), bound, unit);
        for (int k = 0; k < 3; ++k) out[k] = v[k];
      };
      vector("point", limits.max_point_distance, "m", push.point);
      vector("force", limits.max_force, "N", push.force);
      vector("torque", limits.max_torque, "N m", push.torque);
      push.start = p.Has("start") ? NonNegative(p.Get("start"), p.PathOf("start"), "s") : -1.0;
      push.duration = InRange(Number(p.Require("duration"), p.PathOf("duration")),
                              p.PathOf("duration"), 0.0, true, limits.max_duration, false, "s");
      if (p.Has("profile")) {
        push.profile = static_cast<PushProfile>(
            Enum(p.Get("profile"), p.PathOf("profile"), {"step", "ramp", "half_sine", "fade"}));
      }
      if (p.Has("force_clamped"))
        push.force_clamped = Bool(p.Get("force_clamped"), p.PathOf("force_clamped"));
      if (p.Has("torque_clamped"))
        push.torque_clamped = Bool(p.Get("torque_clamped"), p.PathOf("torque_clamped"));
    } else if (f.Has("end_client")) {
      in.kind = SessionInput::Kind::kEndClient;
      in.client = Id(f.Get("end_client"), f.PathOf("end_client"));
    } else if (f.Has("take_control")) {
      in.kind = SessionInput::Kind::kTakeControl;
      if (!Bool(f.Get("take_control"), f.PathOf("take_control"))) {
        Fail(f.PathOf("take_control"), "must be true (leave the entry out otherwise)");
      }
    } else if (f.Has("teleop_stop")) {
      in.kind = SessionInput::Kind::kTeleopStop;
      if (!Bool(f.Get("teleop_stop"), f.PathOf("teleop_stop"))) {
        Fail(f.PathOf("teleop_stop"), "must be true (leave the entry out otherwise)");
      }
    } else if (f.Has("target")) {
      in.kind = SessionInput::Kind::kTarget;
      const Fields g(f.Get("target"), f.PathOf("target"), {"id", "position", "orientation"});
      if (g.Has("id")) in.teleop_id = Id(g.Get("id"), g.PathOf("id"));
      const Eigen::Vector3d position =
          BoundedVector3(g.Require("position"), g.PathOf("position"), 3.0, "m");
      for (int k = 0; k < 3; ++k) in.values[k] = position[k];
      if (g.Has("orientation")) {
        // Kept as written (not normalised): the live session applied the sample's own numbers,
        // within the admission's tolerance.
        const std::vector<double> q = Numbers(g.Get("orientation"), g.PathOf("orientation"), 4);
        const double norm = Eigen::Vector4d(q[0], q[1], q[2], q[3]).norm();
        const double tolerance = TeleopLimits{}.max_quaternion_error;
        if (!(std::abs(norm - 1.0) <= tolerance)) {
          Fail(g.PathOf("orientation"), "norm " + Fmt(norm) + " is not within " + Fmt(tolerance) +
                                            " of 1 (a unit quaternion w, x, y, z)");
        }
        for (int k = 0; k < 4; ++k) in.values[3 + k] = q[k];
      }
    } else {
      in.kind = SessionInput::Kind::kTwist;
      const Fields tw(f.Get("twist"), f.PathOf("twist"),
                      {"id", "linear", "angular", "frame", "hold"});
      if (tw.Has("id")) in.teleop_id = Id(tw.Get("id"), tw.PathOf("id"));
      Eigen::Vector3d linear = Eigen::Vector3d::Zero(), angular = Eigen::Vector3d::Zero();
      if (tw.Has("linear"))
        linear = BoundedVector3(tw.Get("linear"), tw.PathOf("linear"), 2.0, "m/s");
      if (tw.Has("angular")) {
        angular = BoundedVector3(tw.Get("angular"), tw.PathOf("angular"), 2.0 * std::numbers::pi,
                                 "rad/s");
      }
      for (int k = 0; k < 3; ++k) {
        in.values[k] = linear[k];
        in.values[3 + k] = angular[k];
      }
      if (tw.Has("frame")) {
        in.tool_frame = Enum(tw.Get("frame"), tw.PathOf("frame"), {"world", "tool"}) == 1;
      }
      if (tw.Has("hold")) {
        in.hold = InRange(Number(tw.Get("hold"), tw.PathOf("hold")), tw.PathOf("hold"), 0.0, true,
                          5.0, false, "s");
      }
    }
    inputs.push_back(scripted);
  }
}

}  // namespace hrisim::hri::scenario_yaml
