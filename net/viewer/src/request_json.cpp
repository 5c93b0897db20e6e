// The viewer's request JSON (request_json.h) and POST /api/push's body read as a push.
#include "request_json.h"

#include <Eigen/Geometry>
#include <cmath>

namespace hrisim::net::detail {

using nlohmann::json;

json Vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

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

}  // namespace hrisim::net::detail
