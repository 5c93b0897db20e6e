// One page command as the viewer's command handlers see it (ViewerCore::CommandCall), shared by
// viewer_commands.cpp and viewer_drag.cpp.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "viewer_core.h"

namespace hrisim::net::detail {

struct ViewerCore::CommandCall {
  const nlohmann::json& j;
  const std::string& cmd;
  ClientState& client;
  // A 400 answer naming the command.
  Reply Fail(const std::string& message) const {
    return Reply{400, nlohmann::json{{"cmd", cmd}, {"error", message}}.dump()};
  }
  // A 200 answer: `extra` with "cmd" and "ok": true.
  Reply Ok(nlohmann::json extra = nlohmann::json::object()) const {
    extra["cmd"] = cmd;
    extra["ok"] = true;
    return Reply{200, extra.dump()};
  }
};

}  // namespace hrisim::net::detail
