// How a push's force varies over its duration.
#pragma once

namespace hrisim::hri {

/// Constant, ramped up and down, half a sine, or fading linearly from full to zero (a released
/// drag).
enum class PushProfile { kStep, kRamp, kHalfSine, kFade };

/// The profile's name in scenario files and recordings: "step", "ramp", "half_sine" or "fade".
const char* PushProfileName(PushProfile profile);

}  // namespace hrisim::hri
