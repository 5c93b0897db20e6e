// The page's commands (WebSocket text and POST /api/command): the command table and its handlers,
// but drags (viewer_drag.cpp); a view-only connection's commands are refused before they are read.
#include "viewer_commands.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <utility>

#include "request_json.h"
#include "view_geometry.h"
#include "viewer_core.h"

namespace hrisim::net::detail {

using nlohmann::json;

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

}  // namespace hrisim::net::detail
