// The viewer server's options checked before it starts (viewer_options.cpp, beside the token
// functions of viewer_server.h).
#pragma once

#include "hrisim/net/viewer_server.h"

namespace hrisim::net::detail {

/// Throws std::invalid_argument naming the first option out of its range.
void CheckOptions(const ViewerOptions& o);

}  // namespace hrisim::net::detail
