// The viewer's core (viewer_core.h): the session and camera it serves, the HTTP API's pushes and
// targets and a closed connection's end; static files, the state JSON, commands, drags and the
// plot history are in their own units.
#include "viewer_core.h"

#include <nlohmann/json.hpp>

#include "request_json.h"

namespace hrisim::net::detail {

using nlohmann::json;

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

Reply ViewerCore::PostPush(std::string_view body, const std::string& default_client) {
  hri::Push push;
  const std::string error = ParsePushRequest(body, default_client, push);
  if (!error.empty()) return ErrorReply(400, error);
  const hri::SubmitResult r = session_.SubmitPush(push);
  if (r.verdict == hri::PushVerdict::kBusy) return {503, Rejection(r).dump()};
  if (r.verdict != hri::PushVerdict::kAccepted) return {400, Rejection(r).dump()};
  return {202, Accepted(r).dump()};
}

void ViewerCore::EndClient(const ClientState& client) {
  session_.EndTeleopClient(client.id);
  session_.EndClient(client.id);
  session_.EndClient(client.id + "/drag");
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

}  // namespace hrisim::net::detail
