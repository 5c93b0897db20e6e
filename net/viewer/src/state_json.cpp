// The viewer's state JSON (GET /api/state and the WebSocket's state messages, cached per snapshot)
// and its health JSON (GET /api/status).
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>

#include "hrisim/hri/reports/reflex_json.h"
#include "request_json.h"
#include "status_json.h"
#include "view_geometry.h"
#include "viewer_core.h"

namespace hrisim::net::detail {
namespace {

using nlohmann::json;

// The reflex that stopped the arm, or null.
json ReflexJson(const std::optional<control::Reflex>& reflex) {
  return reflex ? hri::ReflexToJson(*reflex) : json(nullptr);
}

// The state's "teleop" object: the session's view and the ownership.
json TeleopJson(const hri::Snapshot& s, const hri::TeleopOwnership& o) {
  const hri::TeleopView& t = s.teleop;
  json j = {{"active", t.live},
            {"online", t.active},
            {"owner", o.owner},
            {"owner_source", o.owner.empty() ? "" : hri::PushSourceName(o.source)},
            {"busy", o.counters.busy},
            {"dropped", o.counters.dropped},
            {"accepted", o.counters.accepted},
            {"takeovers", o.counters.takeovers},
            {"applied", t.applied},
            {"clipped", t.clipped},
            {"message", t.message},
            {"at_rest", t.at_rest},
            {"target", t.target ? Vec(*t.target) : json(nullptr)},
            {"limits",
             {{"linear_velocity", t.limits.linear_velocity},
              {"angular_velocity", t.limits.angular_velocity}}}};
  if (t.target_orientation) {
    const Eigen::Quaterniond& q = *t.target_orientation;
    j["target_orientation"] = json::array({q.w(), q.x(), q.y(), q.z()});
  } else {
    j["target_orientation"] = nullptr;
  }
  return j;
}

// CLOCK_REALTIME, ns: the status's stamp, as the DDS bridge's.
std::int64_t WallNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

json Stamp(std::int64_t ns) {
  return {{"sec", static_cast<std::int32_t>(ns / 1000000000)},
          {"nanosec", static_cast<std::uint32_t>(ns % 1000000000)}};
}

// Writes each field of the status into a JSON object under its message name.
struct PutJson {
  json& out;
  void operator()(const char* name, const hri::StatusHeader& h) const {
    out[name] = {{"stamp", Stamp(h.stamp_ns)}, {"frame_id", h.frame_id}};
  }
  void operator()(const char* name, const std::string& v) const { out[name] = v; }
  void operator()(const char* name, double v) const { out[name] = v; }
  void operator()(const char* name, std::uint32_t v) const { out[name] = v; }
  void operator()(const char* name, std::uint64_t v) const { out[name] = v; }
  void operator()(const char* name, bool v) const { out[name] = v; }
  void operator()(const char* name, const hri::StatusPose& p) const {
    const Eigen::Vector3d& x = p.position;
    const Eigen::Quaterniond& q = p.orientation;
    out[name] = {{"position", {{"x", x.x()}, {"y", x.y()}, {"z", x.z()}}},
                 {"orientation", {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}}}};
  }
  void operator()(const char* name, const std::array<double, 7>& v) const { out[name] = v; }
  void operator()(const char* name, const std::vector<hri::StatusPushAck>& acks) const {
    json list = json::array();
    for (const hri::StatusPushAck& a : acks) {
      list.push_back({{"client_id", a.client_id},
                      {"seq", a.seq},
                      {"verdict", a.verdict},
                      {"applied", a.applied},
                      {"applied_stamp", Stamp(a.applied_stamp_ns)},
                      {"applied_sim_time", a.applied_sim_time}});
    }
    out[name] = list;
  }
};

}  // namespace

json SessionStatusJson(const hri::SessionStatus& status) {
  json j = json::object();
  hri::VisitSessionStatus(status, PutJson{j});
  return j;
}

std::string ViewerCore::StateJson(bool websocket, std::size_t clients,
                                  const std::string& client_id) {
  const std::shared_ptr<const hri::Snapshot> s = session_.Latest();
  const std::shared_ptr<const EncodedFrame> frame = frames_ ? frames_->Latest() : nullptr;
  const std::uint64_t frame_sequence = frame ? frame->sequence : 0;
  std::string body;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (s && s->sequence == cached_sequence_ && clients == cached_clients_ &&
        frame_sequence == cached_frame_ && !cached_state_.empty()) {
      body = cached_state_;
    }
  }
  if (body.empty()) {
    json j;
    const CameraPose cam = camera();
    j["scenarios"] = options_.scenario_names;
    j["clients"] = clients;
    j["camera"] = {{"azimuth", cam.azimuth},
                   {"elevation", cam.elevation},
                   {"distance", cam.distance},
                   {"target", Vec(cam.target)},
                   {"fov_y", cam.FovY()}};
    j["camera_limits"] = {{"max_elevation", kCameraMaxElevation},
                          {"min_distance", kCameraMinDistance},
                          {"max_distance", kCameraMaxDistance}};
    j["frame"] = {{"available", frame != nullptr},
                  {"sequence", frame_sequence},
                  {"sim_time", frame ? frame->sim_time : 0.0},
                  {"capture_time", frame ? frame->capture_time : 0.0}};
    if (s) {
      // The one status (as rt/hrisim/status and the bag carry it), and the page's view of the
      // same snapshot beside it, whose shared values come from it.
      const hri::TeleopOwnership owner = session_.teleop_ownership();
      const hri::SessionStatus status =
          hri::MakeSessionStatus(*s, owner, session_.recording_status(), WallNs());
      j["status"] = SessionStatusJson(status);
      j["sequence"] = s->sequence;
      j["scenario"] = status.scenario;
      j["mode"] = status.mode;
      j["reflex"] = ReflexJson(s->reflex);
      j["sim_time"] = status.sim_time;
      j["duration"] = s->duration;
      j["finished"] = s->finished;
      j["loop"] = s->loop;
      j["restarts"] = s->restarts;
      j["realtime_factor"] = status.realtime_factor;
      j["position_error"] = status.position_error;
      j["orientation_error"] = status.orientation_error;
      j["joint_error_norm"] = status.joint_error_norm;
      j["q"] = Vec7(s->q);
      j["q_d"] = Vec7(s->q_d);
      j["joint_error"] = Vec7(s->q_d - s->q);
      j["gamma"] = status.gamma;
      j["tau_ext"] = Vec7(s->tau_ext);
      j["tool_position"] = Vec(s->tool_pose.translation());
      json links = json::array();  // link frame origins, m, world (link_1..link_7)
      for (const Eigen::Isometry3d& pose : s->link_poses) links.push_back(Vec(pose.translation()));
      j["link_positions"] = links;
      j["desired_position"] = Vec(s->desired_position);
      const Eigen::Quaterniond& dq = s->desired_orientation;
      j["desired_orientation"] = json::array({dq.w(), dq.x(), dq.y(), dq.z()});
      j["contact"] = s->contact;
      j["renderer_status"] = session_.renderer_status();
      j["recording"] = status.recording;
      json pushes = json::array();
      for (const hri::PushView& p : s->pushes) {
        const std::size_t i = static_cast<std::size_t>(p.link_index);
        pushes.push_back({{"link", i < link_names_.size() ? link_names_[i] : "?"},
                          {"point_world", Vec(p.point_world)},
                          {"force_world", Vec(p.force_world)}});
      }
      j["active_pushes"] = status.active_pushes;
      j["pushes"] = pushes;
      const hri::PushCounters& c = s->push_counters;
      json rejected = json::object();
      for (int v = 1; v < static_cast<int>(hri::PushVerdict::kCount); ++v) {
        rejected[hri::VerdictName(static_cast<hri::PushVerdict>(v))] = c.rejected[v];
      }
      j["push_counters"] = {{"accepted", c.accepted},
                            {"applied", c.applied},
                            {"force_clamped", c.force_clamped},
                            {"torque_clamped", c.torque_clamped},
                            {"rejected_total", c.rejected_total()},
                            {"rejected", rejected}};
      j["teleop"] = TeleopJson(*s, owner);
      const Eigen::Matrix3d to_tool = s->tool_pose.linear().transpose();
      const hri::ToolWrench w = hri::EstimatedToolWrench(*s, *session_.model());
      j["tool_wrench"] = {{"force", Vec(w.force)},
                          {"torque", Vec(w.torque)},
                          {"force_tool", Vec(to_tool * w.force)},
                          {"torque_tool", Vec(to_tool * w.torque)}};
    }
    body = j.dump();
    std::lock_guard<std::mutex> lock(mutex_);
    cached_sequence_ = s ? s->sequence : 0;
    cached_clients_ = clients;
    cached_frame_ = frame_sequence;
    cached_state_ = body;
  }
  if (!websocket) return body;
  // Per connection: whether it owns the teleoperation target.
  bool own = false;
  if (!client_id.empty()) own = session_.teleop_ownership().owner == client_id;
  return std::string("{\"type\":\"state\",\"you_own\":") + (own ? "true" : "false") + "," +
         body.substr(1);
}

std::string ViewerCore::StatusJson(std::size_t clients) {
  const std::shared_ptr<const hri::Snapshot> s = session_.Latest();
  const std::shared_ptr<const EncodedFrame> frame = frames_ ? frames_->Latest() : nullptr;
  const hri::LatenessStats l = session_.lateness();
  json j;
  j["sim_time"] = s ? s->sim_time : 0.0;
  j["realtime_factor"] = s ? s->realtime_factor : 0.0;
  j["mode"] = s ? hri::SessionModeName(s->mode) : "starting";
  j["reflex"] = s ? ReflexJson(s->reflex) : json(nullptr);
  j["renderer_status"] = session_.renderer_status();
  j["recording"] = session_.recording_status();
  j["clients"] = clients;
  j["frame"] = {{"available", frame != nullptr},
                {"sequence", frame ? frame->sequence : 0},
                {"sim_time", frame ? frame->sim_time : 0.0},
                {"capture_time", frame ? frame->capture_time : 0.0}};
  // Tick lateness, s: window quantiles over the last 100k ticks, run quantiles over every tick.
  j["lateness"] = {{"ticks", l.ticks},     {"p50", l.p50},
                   {"p99", l.p99},         {"p999", l.p999},
                   {"run_p99", l.run_p99}, {"run_p999", l.run_p999},
                   {"max", l.max},         {"late_over_period", l.late_over_period}};
  // Whether the sim thread runs under SCHED_FIFO: a real-time session asks, and the process may
  // not be allowed (no CAP_SYS_NICE, no RLIMIT_RTPRIO), in which it runs in the default policy.
  const hri::SimThreadScheduling sched = session_.sim_thread_scheduling();
  j["sim_thread"] = {{"started", sched.started},
                     {"sched_fifo_requested", sched.requested},
                     {"sched_fifo", sched.fifo},
                     {"priority", sched.priority}};
  if (s) {
    j["active_pushes"] = s->pushes.size();
    j["push_counters"] = {{"accepted", s->push_counters.accepted},
                          {"applied", s->push_counters.applied},
                          {"rejected_total", s->push_counters.rejected_total()}};
  }
  return j.dump();
}

}  // namespace hrisim::net::detail
