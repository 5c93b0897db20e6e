// The viewer's request JSON: the fields of pushes, targets, twists and page commands read with
// messages naming the field ("" when a field reads), and the small JSON answers built from the
// session's verdicts.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "hrisim/control/robot_model.h"
#include "hrisim/hri/simulation/live_session.h"
#include "viewer_core.h"

namespace hrisim::net::detail {

/// [x, y, z].
nlohmann::json Vec(const Eigen::Vector3d& v);
/// The 7 values as an array.
nlohmann::json Vec7(const control::Vector7& v);
/// Reads a 3-vector field; returns an error message, or "" when fine (absent and optional is fine).
std::string ReadVec3(const nlohmann::json& j, const char* key, Eigen::Vector3d& out, bool required);
/// Reads a number field ("" when fine).
std::string ReadNumber(const nlohmann::json& j, const char* key, double& out, bool required);
/// Reads a string field ("" when fine).
std::string ReadString(const nlohmann::json& j, const char* key, std::string& out, bool required);
/// Reads the image coordinates "u", "v" (required, finite; "" when fine).
std::string ReadPixel(const nlohmann::json& j, double& u, double& v);
/// The first key of `j` not in `allowed`, as an error ("" when none).
std::string CheckKeys(const nlohmann::json& j, const std::set<std::string>& allowed);
/// Fills a push from the JSON fields common to HTTP and the WebSocket ("" when fine).
std::string ReadPushFields(const nlohmann::json& j, hri::Push& push, bool need_link);
/// A refused push's answer: the message and the verdict's name.
nlohmann::json Rejection(const hri::SubmitResult& r);
/// An accepted push's answer: its id and whether force or torque were clamped.
nlohmann::json Accepted(const hri::SubmitResult& r);
/// An answer of `status` with {"error": message}.
Reply ErrorReply(int status, const std::string& message);
/// Reads a pose target: "position" [x, y, z] m (required) and either "orientation" [w, x, y, z]
/// or "rpy" [roll, pitch, yaw] rad; "" when it reads.
std::string ReadTarget(const nlohmann::json& j, hri::TeleopSample& sample);
/// Reads a twist: "linear" [m/s] (required), "angular" [rad/s] and "frame" "world" or "tool".
std::string ReadTwist(const nlohmann::json& j, hri::TeleopSample& sample);
/// The HTTP status of a refused teleoperation sample.
int TeleopStatusCode(hri::TeleopVerdict verdict);
/// An accepted teleoperation sample's answer: id, whether it took control, any clip.
nlohmann::json TeleopAnswer(const hri::TeleopResult& r);

}  // namespace hrisim::net::detail
