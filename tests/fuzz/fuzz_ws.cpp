// libFuzzer: the viewer's WebSocket text messages (ViewerCore::HandleText, what the server calls
// for every text message of the page), one message a line, on one connection. Each reply must be
// a JSON object of type "result" or "error"; the connection's pushes end with it, as when the
// socket closes. Messages above the server's 16 KiB limit never reach HandleText and are skipped.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "fuzz_support.h"
#include "viewer_core.h"

namespace {

using nlohmann::json;

void Require(bool ok, const char* what, std::string_view detail = {}) {
  if (!ok) {
    std::fprintf(stderr, "fuzz_ws: %s: %.*s\n", what, static_cast<int>(detail.size()),
                 detail.data());
    std::abort();
  }
}

struct Env {
  Env() {
    // No scenario really changes: building a session takes a second under the sanitizers (the
    // scenario tests cover ChangeScenario); "broken" makes the loader throw, as a bad file does.
    options.scenario_names = {"broken"};
    options.load_scenario = [](const std::string& name) -> std::optional<hrisim::hri::Scenario> {
      if (name == "broken") return hrisim::hri::ParseScenario("name: broken\n");
      return std::nullopt;
    };
    core = std::make_unique<hrisim::net::detail::ViewerCore>(session, &frames, options);
  }
  hrisim::hri::LiveSession session{hrisim::fuzz::TinyScenario()};
  hrisim::fuzz::StubFrames frames;
  hrisim::net::ViewerOptions options;
  std::unique_ptr<hrisim::net::detail::ViewerCore> core;
  std::uint64_t inputs = 0;
};

Env& Environment() {
  static Env* env = new Env;  // lives for the whole run (reachable: not a leak)
  return *env;
}

void CheckReply(const std::string& reply) {
  const json j = json::parse(reply, nullptr, false);
  Require(!j.is_discarded() && j.is_object(), "reply is not a JSON object", reply);
  const auto type = j.find("type");
  Require(type != j.end() && type->is_string() && (*type == "result" || *type == "error"),
          "reply type is neither result nor error", reply);
  if (*type == "error") {
    Require(j.contains("message") && j["message"].is_string(), "error without message", reply);
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  Environment();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Env& env = Environment();
  hrisim::net::detail::ClientState client;
  // A new connection per input: its own client id (fresh rate-limit bucket), ended below.
  client.id = "browser-" + std::to_string(++env.inputs);
  std::string_view text(reinterpret_cast<const char*>(data), size);
  for (int n = 0; n < 32 && !text.empty(); ++n) {
    const std::size_t end = text.find('\n');
    const std::string_view message = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view() : text.substr(end + 1);
    if (message.size() > env.options.max_ws_message_bytes) continue;  // closed with 1009
    CheckReply(env.core->HandleText(message, client));
  }
  const std::string state = env.core->StateJson(true, 1);
  const json j = json::parse(state, nullptr, false);
  Require(!j.is_discarded() && j.value("type", "") == "state", "state message", state);
  env.core->EndClient(client);
  return 0;
}
