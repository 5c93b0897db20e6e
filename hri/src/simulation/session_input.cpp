#include "hrisim/hri/simulation/session_input.h"

#include <optional>

#include "hrisim/hri/simulation/session.h"

namespace hrisim::hri {
namespace {
constexpr const char* kKindNames[] = {"push",         "end_client", "pause", "resume",
                                      "take_control", "target",     "twist", "teleop_stop",
                                      "swap",         "end"};
static_assert(sizeof(kKindNames) / sizeof(kKindNames[0]) ==
              static_cast<std::size_t>(SessionInput::Kind::kCount));
}  // namespace

const char* SessionInputKindName(SessionInput::Kind kind) {
  const auto k = static_cast<std::size_t>(kind);
  return k < static_cast<std::size_t>(SessionInput::Kind::kCount) ? kKindNames[k] : "";
}

bool SessionInputKindFromName(const std::string& name, SessionInput::Kind& kind) {
  for (std::size_t k = 0; k < static_cast<std::size_t>(SessionInput::Kind::kCount); ++k) {
    if (name == kKindNames[k]) {
      kind = static_cast<SessionInput::Kind>(k);
      return true;
    }
  }
  return false;
}

void ApplySessionInput(Session& session, const SessionInput& input) {
  const std::array<double, 7>& v = input.values;
  switch (input.kind) {
    case SessionInput::Kind::kPush:
      session.arbiter().Insert(input.push, session.time());
      break;
    case SessionInput::Kind::kEndClient:
      session.arbiter().EndClientKey(input.client);
      break;
    case SessionInput::Kind::kTakeControl:
      session.TakeControl();
      break;
    case SessionInput::Kind::kTarget: {
      std::optional<Eigen::Quaterniond> orientation;
      if (v[3] != 0.0 || v[4] != 0.0 || v[5] != 0.0 || v[6] != 0.0) {
        orientation = Eigen::Quaterniond(v[3], v[4], v[5], v[6]);
      }
      session.ApplyTarget(Eigen::Vector3d(v[0], v[1], v[2]), orientation, input.teleop_id);
      break;
    }
    case SessionInput::Kind::kTwist:
      session.ApplyTwist(Eigen::Vector3d(v[0], v[1], v[2]), Eigen::Vector3d(v[3], v[4], v[5]),
                         input.tool_frame, input.hold, input.teleop_id);
      break;
    case SessionInput::Kind::kTeleopStop:
      session.StopTeleop();
      break;
    case SessionInput::Kind::kPause:
    case SessionInput::Kind::kResume:
    case SessionInput::Kind::kSwap:
    case SessionInput::Kind::kEnd:
    case SessionInput::Kind::kCount:
      break;
  }
}

}  // namespace hrisim::hri
