#include "viewer_core.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <utility>

#include "hrisim/hri/reports/reflex_json.h"
#include "view_geometry.h"

namespace hrisim::net {

double DragReleaseDuration(const ViewerOptions& options, double force, double build_rate) {
  if (!(options.drag_release > 0.0)) return 0.0;
  const double longest = std::max(options.drag_release, options.drag_release_max);
  if (!(build_rate > 0.0) || !(options.drag_release_rate > 0.0) || !std::isfinite(force)) {
    return longest;
  }
  const double mirrored = 3.0 * force / build_rate;  // three times as long as the build-up
  const double rate_limited = std::numbers::pi * force / (2.0 * options.drag_release_rate);
  return std::clamp(std::max(mirrored, rate_limited), options.drag_release, longest);
}

}  // namespace hrisim::net

namespace hrisim::net::detail {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Percent-decodes a path; false on a malformed escape.
bool PercentDecode(std::string_view in, std::string& out) {
  out.clear();
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i] != '%') {
      out.push_back(in[i]);
      continue;
    }
    if (i + 2 >= in.size()) return false;
    const int hi = HexValue(in[i + 1]), lo = HexValue(in[i + 2]);
    if (hi < 0 || lo < 0) return false;
    out.push_back(static_cast<char>(hi * 16 + lo));
    i += 2;
  }
  return true;
}

std::string ContentType(const fs::path& path) {
  const std::string ext = path.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".ico") return "image/x-icon";
  if (ext == ".txt") return "text/plain; charset=utf-8";
  return "application/octet-stream";
}

json Vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

// The reflex that stopped the arm, or null.
json ReflexJson(const std::optional<control::Reflex>& reflex) {
  return reflex ? hri::ReflexToJson(*reflex) : json(nullptr);
}

json Vec7(const control::Vector7& v) {
  json a = json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

// Reads a 3-vector field; returns an error message, or "" when fine (absent and optional is fine).
std::string ReadVec3(const json& j, const char* key, Eigen::Vector3d& out, bool required) {
  const auto it = j.find(key);
  if (it == j.end()) return required ? std::string(key) + ": missing" : "";
  if (!it->is_array() || it->size() != 3) return std::string(key) + ": expected 3 numbers";
  for (int i = 0; i < 3; ++i) {
    if (!(*it)[i].is_number()) return std::string(key) + ": expected 3 numbers";
    out[i] = (*it)[i].get<double>();
  }
  return "";
}

std::string ReadNumber(const json& j, const char* key, double& out, bool required) {
  const auto it = j.find(key);
  if (it == j.end()) return required ? std::string(key) + ": missing" : "";
  if (!it->is_number()) return std::string(key) + ": expected a number";
  out = it->get<double>();
  return "";
}

std::string ReadString(const json& j, const char* key, std::string& out, bool required) {
  const auto it = j.find(key);
  if (it == j.end()) return required ? std::string(key) + ": missing" : "";
  if (!it->is_string()) return std::string(key) + ": expected a string";
  out = it->get<std::string>();
  return "";
}

// Reads the image coordinates "u", "v" (required, finite; "" when fine).
std::string ReadPixel(const json& j, double& u, double& v) {
  std::string error;
  if (!(error = ReadNumber(j, "u", u, true)).empty()) return error;
  if (!(error = ReadNumber(j, "v", v, true)).empty()) return error;
  if (!std::isfinite(u) || !std::isfinite(v)) return "u, v: must be finite";
  return "";
}

std::string CheckKeys(const json& j, const std::set<std::string>& allowed) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!allowed.count(it.key())) return it.key() + ": unknown field";
  }
  return "";
}

// Fills a push from the JSON fields common to HTTP and the WebSocket ("" when fine).
std::string ReadPushFields(const json& j, hri::Push& push, bool need_link) {
  std::string error;
  if (!(error = ReadString(j, "link", push.link, need_link)).empty()) return error;
  if (!(error = ReadVec3(j, "point", push.point, false)).empty()) return error;
  if (!(error = ReadVec3(j, "force", push.force, true)).empty()) return error;
  if (!(error = ReadVec3(j, "torque", push.torque, false)).empty()) return error;
  push.duration = 1.0;
  if (!(error = ReadNumber(j, "duration", push.duration, false)).empty()) return error;
  std::string profile = "step";
  if (!(error = ReadString(j, "profile", profile, false)).empty()) return error;
  if (profile == "step") {
    push.profile = hri::PushProfile::kStep;
  } else if (profile == "ramp") {
    push.profile = hri::PushProfile::kRamp;
  } else if (profile == "half_sine") {
    push.profile = hri::PushProfile::kHalfSine;
  } else if (profile == "fade") {
    push.profile = hri::PushProfile::kFade;
  } else {
    return "profile: expected step, ramp, half_sine or fade";
  }
  push.start = -1.0;
  return "";
}

json Rejection(const hri::SubmitResult& r) {
  return {{"error", r.message}, {"reason", hri::VerdictName(r.verdict)}};
}

json Accepted(const hri::SubmitResult& r) {
  return {{"id", r.id}, {"force_clamped", r.force_clamped}, {"torque_clamped", r.torque_clamped}};
}

Reply ErrorReply(int status, const std::string& message) {
  return {status, json{{"error", message}}.dump()};
}

// Reads a pose target: "position" [x, y, z] m (required) and either "orientation" [w, x, y, z]
// or "rpy" [roll, pitch, yaw] rad (R = Rz(yaw) Ry(pitch) Rx(roll)); neither keeps the current
// orientation. "" when it reads; the admission checks ranges and finiteness.
std::string ReadTarget(const json& j, hri::TeleopSample& sample) {
  sample.kind = hri::TeleopSample::Kind::kTarget;
  std::string error;
  if (!(error = ReadVec3(j, "position", sample.position, true)).empty()) return error;
  if (j.contains("orientation") && j.contains("rpy")) {
    return "orientation, rpy: give one of them, not both";
  }
  sample.orientation.setZero();
  if (const auto it = j.find("orientation"); it != j.end()) {
    if (!it->is_array() || it->size() != 4) return "orientation: expected 4 numbers w, x, y, z";
    for (int i = 0; i < 4; ++i) {
      if (!(*it)[i].is_number()) return "orientation: expected 4 numbers w, x, y, z";
      sample.orientation[i] = (*it)[i].get<double>();
    }
    if (sample.orientation.allFinite() && sample.orientation.norm() == 0.0) {
      return "orientation: (0, 0, 0, 0) is not a rotation";
    }
  }
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  if (j.contains("rpy")) {
    if (!(error = ReadVec3(j, "rpy", rpy, true)).empty()) return error;
    if (!rpy.allFinite()) return "rpy: values must be finite";
    const Eigen::Quaterniond q = Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX());
    sample.orientation = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  }
  return "";
}

// Reads a twist: "linear" [m/s] (required), "angular" [rad/s] and "frame" "world" or "tool".
std::string ReadTwist(const json& j, hri::TeleopSample& sample) {
  sample.kind = hri::TeleopSample::Kind::kTwist;
  std::string error, frame = "world";
  if (!(error = ReadVec3(j, "linear", sample.linear, true)).empty()) return error;
  if (!(error = ReadVec3(j, "angular", sample.angular, false)).empty()) return error;
  if (!(error = ReadString(j, "frame", frame, false)).empty()) return error;
  if (frame != "world" && frame != "tool") return "frame: expected world or tool";
  sample.tool_frame = frame == "tool";
  return "";
}

// The HTTP status of a refused teleoperation sample.
int TeleopStatusCode(hri::TeleopVerdict verdict) {
  switch (verdict) {
    case hri::TeleopVerdict::kBusy:
    case hri::TeleopVerdict::kReflex:
      return 409;
    case hri::TeleopVerdict::kQueueFull:
      return 503;
    default:
      return 400;
  }
}

json TeleopAnswer(const hri::TeleopResult& r) {
  json j = {{"id", r.id}, {"took_control", r.took_ownership}, {"clipped", r.clipped}};
  if (r.clipped) {
    j["position"] = Vec(r.position);
    j["message"] = r.message;
  }
  return j;
}

}  // namespace

std::string_view TargetPath(std::string_view target) {
  const std::size_t q = target.find_first_of("?#");
  return q == std::string_view::npos ? target : target.substr(0, q);
}

StaticFile ResolveStatic(const std::string& web_root, std::string_view target) {
  StaticFile result;
  std::string path;
  if (!PercentDecode(TargetPath(target), path) || path.empty() || path[0] != '/' ||
      path.find('\0') != std::string::npos || path.find('\\') != std::string::npos ||
      path.find("//") != std::string::npos) {
    result.status = 400;
    return result;
  }
  std::string rel = path.substr(1);
  for (std::size_t start = 0; start <= rel.size();) {
    const std::size_t end = std::min(rel.find('/', start), rel.size());
    const std::string_view segment = std::string_view(rel).substr(start, end - start);
    if (segment == ".." || segment == ".") {
      result.status = 400;
      return result;
    }
    start = end + 1;
  }
  if (rel.empty() || rel.back() == '/') rel += "index.html";
  std::error_code ec;
  const fs::path root = fs::canonical(web_root, ec);
  if (ec) return result;
  const fs::path file = fs::canonical(root / rel, ec);
  if (ec) return result;
  const std::string root_text = root.string() + "/";
  if (file.string().compare(0, root_text.size(), root_text) != 0) return result;
  if (!fs::is_regular_file(file, ec)) return result;
  result.status = 200;
  result.path = file.string();
  result.content_type = ContentType(file);
  return result;
}

ViewerCore::ViewerCore(hri::LiveSession& session, FrameSource* frames, const ViewerOptions& options)
    : session_(session), frames_(frames), options_(options) {
  for (const auto& joint : session_.model()->joints()) link_names_.push_back(joint.link_name);
  if (frames_) frames_->SetCamera(camera_);
}

int ViewerCore::LinkIndex(const std::string& link) const {
  if (link == "tool") return static_cast<int>(link_names_.size()) - 1;
  for (std::size_t i = 0; i < link_names_.size(); ++i) {
    if (link_names_[i] == link) return static_cast<int>(i);
  }
  return -1;
}

CameraPose ViewerCore::camera() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return camera_;
}

namespace {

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

}  // namespace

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
      j["sequence"] = s->sequence;
      j["scenario"] = s->scenario;
      j["mode"] = hri::SessionModeName(s->mode);
      j["reflex"] = ReflexJson(s->reflex);
      j["sim_time"] = s->sim_time;
      j["duration"] = s->duration;
      j["finished"] = s->finished;
      j["loop"] = s->loop;
      j["restarts"] = s->restarts;
      j["realtime_factor"] = s->realtime_factor;
      j["position_error"] = s->position_error;
      j["orientation_error"] = s->orientation_error;
      j["joint_error_norm"] = s->joint_error_norm;
      j["q"] = Vec7(s->q);
      j["q_d"] = Vec7(s->q_d);
      j["joint_error"] = Vec7(s->q_d - s->q);
      j["gamma"] = Vec7(s->gamma);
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
      j["recording"] = session_.recording_status();
      json pushes = json::array();
      for (const hri::PushView& p : s->pushes) {
        const std::size_t i = static_cast<std::size_t>(p.link_index);
        pushes.push_back({{"link", i < link_names_.size() ? link_names_[i] : "?"},
                          {"point_world", Vec(p.point_world)},
                          {"force_world", Vec(p.force_world)}});
      }
      j["active_pushes"] = s->pushes.size();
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
      j["teleop"] = TeleopJson(*s, session_.teleop_ownership());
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
  if (s) {
    j["active_pushes"] = s->pushes.size();
    j["push_counters"] = {{"accepted", s->push_counters.accepted},
                          {"applied", s->push_counters.applied},
                          {"rejected_total", s->push_counters.rejected_total()}};
  }
  return j.dump();
}

std::string ParsePushRequest(std::string_view body, const std::string& default_client,
                             hri::Push& push) {
  const json j = json::parse(body, nullptr, false);
  if (j.is_discarded()) return "bad JSON";
  if (!j.is_object()) return "expected a JSON object";
  std::string error =
      CheckKeys(j, {"link", "point", "force", "torque", "duration", "client_id", "seq", "profile"});
  push = hri::Push{};
  push.source = hri::PushSource::kHttp;
  push.client_id = default_client;
  if (error.empty()) error = ReadPushFields(j, push, true);
  if (error.empty()) error = ReadString(j, "client_id", push.client_id, false);
  double seq = 0.0;
  if (error.empty()) error = ReadNumber(j, "seq", seq, false);
  return error;
}

Reply ViewerCore::PostPush(std::string_view body, const std::string& default_client) {
  hri::Push push;
  const std::string error = ParsePushRequest(body, default_client, push);
  if (!error.empty()) return ErrorReply(400, error);
  const hri::SubmitResult r = session_.SubmitPush(push);
  if (r.verdict == hri::PushVerdict::kBusy) return {503, Rejection(r).dump()};
  if (r.verdict != hri::PushVerdict::kAccepted) return {400, Rejection(r).dump()};
  return {202, Accepted(r).dump()};
}

Reply ViewerCore::PostCommand(std::string_view body) {
  ClientState client;
  client.id = "http";
  Reply reply = Command(body, client);
  return reply;
}

std::string ViewOnlyMessage(const std::string& reason) {
  if (reason == "wrong_token") {
    return "view only: the token is wrong; open the URL hrisim demo printed, with its ?token=, to "
           "drive";
  }
  if (reason == "rate_limited") {
    return "view only: too many wrong tokens from this address; try again later with the URL "
           "hrisim demo printed";
  }
  return "view only: open the URL hrisim demo printed, with its ?token=, to drive";
}

std::string ViewerCore::HandleText(std::string_view text, ClientState& client) {
  Reply reply = Command(text, client);
  json j = json::parse(reply.body, nullptr, false);
  if (j.is_discarded() || !j.is_object()) j = json::object();
  if (reply.status >= 400) {
    json error = {
        {"type", "error"}, {"cmd", j.value("cmd", "")}, {"message", j.value("error", "")}};
    if (j.contains("reason")) error["reason"] = j["reason"];
    return error.dump();
  }
  j["type"] = "result";
  return j.dump();
}

void ViewerCore::EndClient(const ClientState& client) {
  session_.EndTeleopClient(client.id);
  session_.EndClient(client.id);
  session_.EndClient(client.id + "/drag");
}

struct ViewerCore::CommandCall {
  const json& j;
  const std::string& cmd;
  ClientState& client;
  // A 400 answer naming the command.
  Reply Fail(const std::string& message) const {
    return Reply{400, json{{"cmd", cmd}, {"error", message}}.dump()};
  }
  // A 200 answer: `extra` with "cmd" and "ok": true.
  Reply Ok(json extra = json::object()) const {
    extra["cmd"] = cmd;
    extra["ok"] = true;
    return Reply{200, extra.dump()};
  }
};

Reply ViewerCore::Command(std::string_view text, ClientState& client) {
  using Handler = Reply (ViewerCore::*)(const CommandCall&);
  static constexpr std::pair<std::string_view, Handler> kHandlers[] = {
      {"pause", &ViewerCore::OnPauseOrResume}, {"resume", &ViewerCore::OnPauseOrResume},
      {"reset", &ViewerCore::OnReset},         {"scenario", &ViewerCore::OnScenario},
      {"camera", &ViewerCore::OnCamera},       {"push", &ViewerCore::OnPush},
      {"drag", &ViewerCore::OnDrag},           {"pick", &ViewerCore::OnPick},
      {"viewport", &ViewerCore::OnViewport},   {"take_control", &ViewerCore::OnTeleop},
      {"target", &ViewerCore::OnTeleop},       {"twist", &ViewerCore::OnTeleop},
      {"release", &ViewerCore::OnRelease}};
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return ErrorReply(400, "bad JSON");
  if (!j.is_object()) return ErrorReply(400, "expected a JSON object");
  std::string cmd;
  const std::string error = ReadString(j, "cmd", cmd, true);
  const CommandCall call{j, cmd, client};
  if (!error.empty()) return call.Fail(error);
  if (!client.can_drive) {  // view only: nothing is read beyond the command's name
    return Reply{403, json{{"cmd", cmd},
                           {"error", ViewOnlyMessage(client.view_only_reason)},
                           {"reason", client.view_only_reason}}
                          .dump()};
  }
  for (const auto& [name, handler] : kHandlers) {
    if (name == cmd) return (this->*handler)(call);
  }
  return call.Fail("cmd: unknown command '" + cmd + "'");
}

Reply ViewerCore::OnPauseOrResume(const CommandCall& call) {
  if (const std::string error = CheckKeys(call.j, {"cmd"}); !error.empty()) return call.Fail(error);
  session_.SetPaused(call.cmd == "pause");
  return call.Ok();
}

Reply ViewerCore::OnReset(const CommandCall& call) {
  if (const std::string error = CheckKeys(call.j, {"cmd"}); !error.empty()) return call.Fail(error);
  session_.Reset();
  return call.Ok();
}

Reply ViewerCore::OnScenario(const CommandCall& call) {
  std::string error, name;
  if (!(error = CheckKeys(call.j, {"cmd", "name"})).empty()) return call.Fail(error);
  if (!(error = ReadString(call.j, "name", name, true)).empty()) return call.Fail(error);
  std::optional<hri::Scenario> scenario;
  if (options_.load_scenario) {
    try {
      scenario = options_.load_scenario(name);
    } catch (const std::exception& e) {
      return call.Fail(std::string("scenario '") + name + "': " + e.what());
    }
  }
  if (!scenario) return call.Fail("name: unknown scenario '" + name + "'");
  try {
    session_.ChangeScenario(*scenario);
  } catch (const std::exception& e) {
    return call.Fail(std::string("scenario '") + name + "': " + e.what());
  }
  return call.Ok({{"name", name}});
}

Reply ViewerCore::OnCamera(const CommandCall& call) {
  const json& j = call.j;
  std::string error;
  if (!(error = CheckKeys(j, {"cmd", "azimuth", "elevation", "distance", "target", "reset"}))
           .empty()) {
    return call.Fail(error);
  }
  CameraPose cam = camera();
  if (j.contains("reset")) {
    if (!j["reset"].is_boolean()) return call.Fail("reset: expected true or false");
    if (j["reset"].get<bool>()) cam = CameraPose{};
  }
  if (!(error = ReadVec3(j, "target", cam.target, false)).empty()) return call.Fail(error);
  if (!cam.target.allFinite()) return call.Fail("target: values must be finite");
  if (!(error = ReadNumber(j, "azimuth", cam.azimuth, false)).empty()) return call.Fail(error);
  if (!(error = ReadNumber(j, "elevation", cam.elevation, false)).empty()) return call.Fail(error);
  if (!(error = ReadNumber(j, "distance", cam.distance, false)).empty()) return call.Fail(error);
  if (!std::isfinite(cam.azimuth) || !std::isfinite(cam.elevation) ||
      !std::isfinite(cam.distance)) {
    return call.Fail("camera: values must be finite");
  }
  cam = ClampCamera(cam);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    camera_ = cam;
    cached_state_.clear();
  }
  if (frames_) frames_->SetCamera(cam);
  return call.Ok({{"azimuth", cam.azimuth},
                  {"elevation", cam.elevation},
                  {"distance", cam.distance},
                  {"target", Vec(cam.target)}});
}

Reply ViewerCore::OnPush(const CommandCall& call) {
  const json& j = call.j;
  std::string error;
  if (!(error = CheckKeys(
            j, {"cmd", "link", "point", "u", "v", "force", "torque", "duration", "profile"}))
           .empty()) {
    return call.Fail(error);
  }
  hri::Push push;
  push.source = hri::PushSource::kBrowser;
  push.client_id = call.client.id;
  const bool by_pixel = j.contains("u") || j.contains("v");
  if (!(error = ReadPushFields(j, push, !by_pixel)).empty()) return call.Fail(error);
  json extra = json::object();
  if (by_pixel) {
    double u = 0.0, v = 0.0;
    if (!(error = ReadNumber(j, "u", u, true)).empty()) return call.Fail(error);
    if (!(error = ReadNumber(j, "v", v, true)).empty()) return call.Fail(error);
    const std::optional<PickedPoint> picked = frames_ ? frames_->Pick(u, v) : std::nullopt;
    if (!picked) return call.Fail("nothing to push at that pixel");
    push.link = picked->link;
    push.point = picked->point_link;
    extra["point_world"] = Vec(picked->point_world);
  }
  const hri::SubmitResult r = session_.SubmitPush(push);
  if (r.verdict != hri::PushVerdict::kAccepted) return call.Fail(r.message);
  extra.update(Accepted(r));
  extra["link"] = push.link;
  // Paused: the push waits in the arbiter and acts for its whole duration once resumed.
  const std::shared_ptr<const hri::Snapshot> now = session_.Latest();
  extra["acts_on_resume"] = now && now->mode == hri::SessionMode::kPaused;
  return call.Ok(extra);
}

Reply ViewerCore::OnDrag(const CommandCall& call) {
  const json& j = call.j;
  ClientState& client = call.client;
  std::string error, phase;
  if (!(error = CheckKeys(j, {"cmd", "phase", "u", "v", "aspect"})).empty()) {
    return call.Fail(error);
  }
  if (!(error = ReadString(j, "phase", phase, true)).empty()) return call.Fail(error);
  const std::string drag_client = client.id + "/drag";
  if (phase == "end") {
    ReleaseDrag(client);
    return call.Ok({{"phase", phase}});
  }
  double u = 0.0, v = 0.0;
  if (!(error = ReadPixel(j, u, v)).empty()) return call.Fail(error);
  if (phase == "start") {
    ClientState::Drag drag;
    drag.u = u;
    drag.v = v;
    if (!(error = ReadNumber(j, "aspect", drag.aspect, false)).empty()) return call.Fail(error);
    if (!std::isfinite(drag.aspect) || drag.aspect <= 0.0) {
      return call.Fail("aspect: must be > 0");
    }
    const std::optional<PickedPoint> picked = frames_ ? frames_->Pick(u, v) : std::nullopt;
    if (!picked) return call.Fail("nothing to drag at that pixel");
    if (picked->link.rfind(kGizmoPrefix, 0) == 0) return StartGizmoDrag(call, drag, *picked);
    drag.link = picked->link;
    drag.link_index = LinkIndex(picked->link);
    if (drag.link_index < 0) return call.Fail("link: '" + picked->link + "' is not pushable");
    drag.point_link = picked->point_link;
    drag.point_world = picked->point_world;
    drag.camera = camera();
    drag.start = std::chrono::steady_clock::now();
    client.drag = drag;
    return call.Ok({{"phase", phase}, {"link", drag.link}, {"point_world", Vec(drag.point_world)}});
  }
  if (phase != "move") return call.Fail("phase: expected start, move or end");
  if (!client.drag) return call.Fail("drag: move without start");
  const ClientState::Drag& d = *client.drag;
  if (d.gizmo >= 0) return MoveGizmo(call, d, u, v);
  const std::shared_ptr<const hri::Snapshot> s = session_.Latest();
  if (!s) return call.Fail("no state yet");
  // The spring pulls the grabbed point (where it is now) towards the pointer.
  const double fov = frames_ ? frames_->VerticalFov() : CameraPose{}.FovY();
  const Eigen::Vector3d target = DragTarget(d.camera, fov, d.aspect, d.point_world, d.u, d.v, u, v);
  const Eigen::Vector3d current =
      s->link_poses[static_cast<std::size_t>(d.link_index)] * d.point_link;
  hri::Push push;
  push.link = d.link;
  push.point = d.point_link;
  push.force = options_.drag_stiffness * (target - current);
  push.duration = options_.drag_push_duration;
  push.start = -1.0;
  push.source = hri::PushSource::kBrowser;
  push.client_id = drag_client;
  session_.EndClient(drag_client);  // the new push replaces the previous one, never adds to it
  const hri::SubmitResult r = session_.SubmitPush(push);
  if (r.verdict != hri::PushVerdict::kAccepted) return call.Fail(r.message);
  const auto now = std::chrono::steady_clock::now();
  const double since_start = std::max(0.1, std::chrono::duration<double>(now - d.start).count());
  client.drag->build_rate = std::max(d.build_rate, push.force.norm() / since_start);
  client.drag->last_force = push.force;
  client.drag->last_move = now;
  json extra = Accepted(r);
  extra["phase"] = phase;
  extra["force"] = Vec(push.force);
  extra["target_world"] = Vec(target);
  return call.Ok(extra);
}

void ViewerCore::ReleaseDrag(ClientState& client) {
  const std::string drag_client = client.id + "/drag";
  session_.EndClient(drag_client);
  if (!client.drag) return;
  const ClientState::Drag d = *client.drag;
  client.drag.reset();
  if (d.gizmo >= 0) return;  // the target stays where the gizmo left it
  // The last move's push still acts (it lasts drag_push_duration): it is replaced by one that
  // fades from the same force to zero, so the arm is not let go of all at once.
  const double since =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - d.last_move).count();
  if (d.last_force.isZero() || since >= options_.drag_push_duration ||
      !(options_.drag_release > 0.0)) {
    return;
  }
  hri::Push push;
  push.link = d.link;
  push.point = d.point_link;
  push.force = d.last_force;
  push.duration = DragReleaseDuration(options_, d.last_force.norm(), d.build_rate);
  push.profile = hri::PushProfile::kFade;
  push.start = -1.0;
  push.source = hri::PushSource::kBrowser;
  push.client_id = drag_client;
  session_.SubmitPush(push);  // a refusal (rate limit) leaves the drag ended at once
}

namespace {
constexpr const char* kGizmoHandles[] = {"move_x", "move_y", "move_z",
                                         "turn_x", "turn_y", "turn_z"};
}  // namespace

Reply ViewerCore::StartGizmoDrag(const CommandCall& call, ClientState::Drag drag,
                                 const PickedPoint& picked) {
  const std::string handle = picked.link.substr(std::string(kGizmoPrefix).size());
  drag.gizmo = -1;
  for (int h = 0; h < 6; ++h) {
    if (handle == kGizmoHandles[h]) drag.gizmo = h;
  }
  if (drag.gizmo < 0) return call.Fail("gizmo: unknown handle '" + handle + "'");
  const std::shared_ptr<const hri::Snapshot> s = session_.Latest();
  if (!s) return call.Fail("no state yet");
  // Grabbing the gizmo is taking control (refused while another source owns the target).
  hri::TeleopSample take;
  take.kind = hri::TeleopSample::Kind::kTakeControl;
  take.source = hri::PushSource::kBrowser;
  take.client_id = call.client.id;
  const hri::TeleopResult r = session_.SubmitTeleop(take);
  if (r.verdict != hri::TeleopVerdict::kAccepted) return call.Fail(r.message);
  drag.link = picked.link;
  drag.point_world = picked.point_world;
  drag.gizmo_centre = s->teleop.target.value_or(s->desired_position);
  drag.gizmo_orientation = s->teleop.target_orientation.value_or(s->desired_orientation);
  drag.camera = camera();
  call.client.drag = drag;
  return call.Ok({{"phase", "start"}, {"gizmo", handle}, {"point_world", Vec(picked.point_world)}});
}

Reply ViewerCore::MoveGizmo(const CommandCall& call, const ClientState::Drag& d, double u,
                            double v) {
  // The pointer in the world (the grabbed point moved in the image plane), then the part of its
  // motion the handle takes: along the arrow's axis, or the turn about the ring's axis.
  const double fov = frames_ ? frames_->VerticalFov() : CameraPose{}.FovY();
  const Eigen::Vector3d pointer =
      DragTarget(d.camera, fov, d.aspect, d.point_world, d.u, d.v, u, v);
  const Eigen::Vector3d axis = Eigen::Vector3d::Unit(d.gizmo % 3);
  Eigen::Vector3d position = d.gizmo_centre;
  Eigen::Quaterniond orientation = d.gizmo_orientation;
  if (d.gizmo < 3) {
    position += axis * axis.dot(pointer - d.point_world);
  } else {
    const Eigen::Vector3d from = d.point_world - d.gizmo_centre;
    const Eigen::Vector3d to = pointer - d.gizmo_centre;
    const Eigen::Vector3d a = from - axis * axis.dot(from), b = to - axis * axis.dot(to);
    if (a.norm() > 1e-6 && b.norm() > 1e-6) {
      const double angle = std::atan2(axis.dot(a.cross(b)), a.dot(b));
      orientation = (Eigen::AngleAxisd(angle, axis) * d.gizmo_orientation).normalized();
    }
  }
  hri::TeleopSample target;
  target.kind = hri::TeleopSample::Kind::kTarget;
  target.position = position;
  target.orientation =
      Eigen::Vector4d(orientation.w(), orientation.x(), orientation.y(), orientation.z());
  target.source = hri::PushSource::kBrowser;
  target.client_id = call.client.id;
  const hri::TeleopResult r = session_.SubmitTeleop(target);
  if (r.verdict != hri::TeleopVerdict::kAccepted) return call.Fail(r.message);
  json extra = TeleopAnswer(r);
  extra["phase"] = "move";
  extra["gizmo"] = kGizmoHandles[d.gizmo];
  extra["target"] = Vec(position);
  extra["target_orientation"] =
      json::array({orientation.w(), orientation.x(), orientation.y(), orientation.z()});
  return call.Ok(extra);
}

Reply ViewerCore::OnPick(const CommandCall& call) {
  std::string error;
  if (!(error = CheckKeys(call.j, {"cmd", "u", "v"})).empty()) return call.Fail(error);
  double u = 0.0, v = 0.0;
  if (!(error = ReadPixel(call.j, u, v)).empty()) return call.Fail(error);
  const std::optional<PickedPoint> picked = frames_ ? frames_->Pick(u, v) : std::nullopt;
  if (!picked) return call.Ok({{"hit", false}});
  return call.Ok(
      {{"hit", true}, {"link", picked->link}, {"point_world", Vec(picked->point_world)}});
}

Reply ViewerCore::OnViewport(const CommandCall& call) {
  std::string error;
  if (!(error = CheckKeys(call.j, {"cmd", "width", "height"})).empty()) return call.Fail(error);
  int size[2] = {0, 0};
  const char* keys[2] = {"width", "height"};
  const int low[2] = {kMinPictureWidth, kMinPictureHeight};
  const int high[2] = {kMaxPictureWidth, kMaxPictureHeight};
  for (int i = 0; i < 2; ++i) {
    const auto it = call.j.find(keys[i]);
    if (it == call.j.end()) return call.Fail(std::string(keys[i]) + ": missing");
    if (!it->is_number_integer() || it->get<std::int64_t>() < low[i] ||
        it->get<std::int64_t>() > high[i]) {
      return call.Fail(std::string(keys[i]) + ": expected a whole number of pixels in [" +
                       std::to_string(low[i]) + ", " + std::to_string(high[i]) + "]");
    }
    size[i] = static_cast<int>(it->get<std::int64_t>());
  }
  if (frames_) frames_->SetViewport(size[0], size[1]);
  return call.Ok({{"width", size[0]}, {"height", size[1]}});
}

Reply ViewerCore::OnTeleop(const CommandCall& call) {
  const json& j = call.j;
  hri::TeleopSample sample;
  sample.source = hri::PushSource::kBrowser;
  sample.client_id = call.client.id;
  std::string error;
  if (call.cmd == "take_control") {
    sample.kind = hri::TeleopSample::Kind::kTakeControl;
    error = CheckKeys(j, {"cmd"});
  } else if (call.cmd == "target") {
    error = CheckKeys(j, {"cmd", "position", "orientation", "rpy"});
    if (error.empty()) error = ReadTarget(j, sample);
  } else {
    error = CheckKeys(j, {"cmd", "linear", "angular", "frame"});
    if (error.empty()) error = ReadTwist(j, sample);
  }
  if (!error.empty()) return call.Fail(error);
  const hri::TeleopResult r = session_.SubmitTeleop(sample);
  if (r.verdict != hri::TeleopVerdict::kAccepted) return call.Fail(r.message);
  return call.Ok(TeleopAnswer(r));
}

Reply ViewerCore::OnRelease(const CommandCall& call) {
  if (const std::string error = CheckKeys(call.j, {"cmd"}); !error.empty()) return call.Fail(error);
  session_.EndTeleopClient(call.client.id);
  return call.Ok();
}

Reply ViewerCore::PostTarget(std::string_view body, const std::string& default_client) {
  const json j = json::parse(body, nullptr, false);
  if (j.is_discarded()) return ErrorReply(400, "bad JSON");
  if (!j.is_object()) return ErrorReply(400, "expected a JSON object");
  hri::TeleopSample sample;
  sample.source = hri::PushSource::kHttp;
  std::string client = default_client;
  std::string error = CheckKeys(j, {"position", "orientation", "rpy", "client_id"});
  if (error.empty()) error = ReadTarget(j, sample);
  if (error.empty()) error = ReadString(j, "client_id", client, false);
  if (!error.empty()) return ErrorReply(400, error);
  sample.client_id = client.rfind("http/", 0) == 0 ? client : "http/" + client;
  const hri::TeleopResult r = session_.SubmitTeleop(sample);
  if (r.verdict != hri::TeleopVerdict::kAccepted) {
    return Reply{TeleopStatusCode(r.verdict),
                 json{{"error", r.message}, {"reason", hri::TeleopVerdictName(r.verdict)}}.dump()};
  }
  json answer = TeleopAnswer(r);
  answer["ok"] = true;
  answer["owner"] = sample.client_id;
  return Reply{202, answer.dump()};
}

void ViewerCore::SampleHistory() {
  const std::shared_ptr<const hri::Snapshot> s = session_.Latest();
  if (!s) return;
  std::lock_guard<std::mutex> lock(history_mutex_);
  if (s->sequence == history_sequence_) return;
  history_sequence_ = s->sequence;
  const bool new_run = s->scenario != history_scenario_ || s->restarts != history_restarts_ ||
                       (!history_.empty() && s->sim_time < history_.back().t);
  if (new_run) {
    history_.clear();
    history_scenario_ = s->scenario;
    history_restarts_ = s->restarts;
  }
  if (!history_.empty() && s->sim_time <= history_.back().t) return;  // paused: nothing new
  HistorySample h;
  h.t = s->sim_time;
  h.position_error = s->position_error;
  h.orientation_error = s->orientation_error;
  h.joint_error_norm = s->joint_error_norm;
  h.gamma = s->gamma;
  h.tau_ext = s->tau_ext;
  h.pushing = !s->pushes.empty();
  history_.push_back(h);
  while (history_.front().t < h.t - options_.history_seconds) history_.pop_front();
}

std::string ViewerCore::HistoryJson() const {
  json t = json::array(), pos = json::array(), ori = json::array(), joint = json::array(),
       gamma = json::array(), tau = json::array(), pushing = json::array();
  std::string scenario;
  std::uint64_t restarts = 0, sequence = 0;
  {
    std::lock_guard<std::mutex> lock(history_mutex_);
    scenario = history_scenario_;
    restarts = history_restarts_;
    sequence = history_sequence_;
    for (const HistorySample& h : history_) {
      t.push_back(h.t);
      pos.push_back(h.position_error);
      ori.push_back(h.orientation_error);
      joint.push_back(h.joint_error_norm);
      gamma.push_back(Vec7(h.gamma));
      tau.push_back(Vec7(h.tau_ext));
      pushing.push_back(h.pushing);
    }
  }
  return json{{"scenario", scenario},
              {"restarts", restarts},
              {"sequence", sequence},
              {"seconds", options_.history_seconds},
              {"t", t},
              {"position_error", pos},
              {"orientation_error", ori},
              {"joint_error_norm", joint},
              {"gamma", gamma},
              {"tau_ext", tau},
              {"pushing", pushing}}
      .dump();
}

}  // namespace hrisim::net::detail
