// The session's status (hri/simulation/session_status.h) as JSON: the viewer state's "status"
// object, with the field names and nesting of hrisim_msgs/msg/Status (a stamp as {sec, nanosec},
// a pose as {position: {x, y, z}, orientation: {x, y, z, w}}).
#pragma once

#include <nlohmann/json.hpp>

#include "hrisim/hri/simulation/session_status.h"

namespace hrisim::net::detail {

/// Every field of `status`, as rt/hrisim/status and the bag carry it.
nlohmann::json SessionStatusJson(const hri::SessionStatus& status);

}  // namespace hrisim::net::detail
