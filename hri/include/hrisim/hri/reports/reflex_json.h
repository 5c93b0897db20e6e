// A reflex as the JSON that summary.json, /api/state and /api/status carry. Include it only where
// nlohmann::json is already used.
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>

#include "hrisim/control/controller.h"

namespace hrisim::hri {

/// {name, t (s), value, limit (SI, rad for angles), joint (1..7, joint reflexes only)}; a
/// non-finite value is null.
inline nlohmann::json ReflexToJson(const control::Reflex& reflex) {
  nlohmann::json j = {{"name", reflex.name},
                      {"t", reflex.t},
                      {"value", std::isfinite(reflex.value) ? nlohmann::json(reflex.value)
                                                            : nlohmann::json(nullptr)},
                      {"limit", reflex.limit}};
  if (reflex.joint >= 0) j["joint"] = reflex.joint + 1;
  return j;
}

}  // namespace hrisim::hri
