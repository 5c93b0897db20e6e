#include "hrisim/hri/simulation/teleop_input.h"

#include <cmath>
#include <sstream>

namespace hrisim::hri {

const char* TeleopVerdictName(TeleopVerdict verdict) {
  switch (verdict) {
    case TeleopVerdict::kAccepted:
      return "accepted";
    case TeleopVerdict::kNonFinite:
      return "non_finite";
    case TeleopVerdict::kOversized:
      return "oversized";
    case TeleopVerdict::kBusy:
      return "busy";
    case TeleopVerdict::kQueueFull:
      return "queue_full";
    case TeleopVerdict::kReflex:
      return "reflex";
    case TeleopVerdict::kCount:
      break;
  }
  return "unknown";
}

TeleopAdmission::TeleopAdmission(const TeleopLimits& limits) : limits_(limits) {}

namespace {

std::string Number(double x) {
  std::ostringstream out;
  out.precision(3);
  out << x;
  return out.str();
}

// "" when the sample's values are acceptable, else why not (and whether they were non-finite).
std::string Check(const TeleopSample& s, const TeleopLimits& limits, bool& non_finite) {
  non_finite = false;
  switch (s.kind) {
    case TeleopSample::Kind::kTakeControl:
      return "";
    case TeleopSample::Kind::kTarget: {
      if (!s.position.allFinite() || !s.orientation.allFinite()) {
        non_finite = true;
        return "position, orientation: values must be finite";
      }
      const double distance = s.position.norm();
      if (distance > limits.max_target_distance) {
        return "position: " + Number(distance) + " m from the origin is beyond " +
               Number(limits.max_target_distance) + " m";
      }
      // (0, 0, 0, 0) keeps the current orientation; anything else must be a unit quaternion (a
      // tiny one, whose norm underflows to 0, is neither).
      const bool keep = (s.orientation.array() == 0.0).all();
      const double norm = s.orientation.norm();
      if (!keep && !(std::abs(norm - 1.0) <= limits.max_quaternion_error)) {
        return "orientation: a unit quaternion (w, x, y, z) is expected, its norm is " +
               Number(norm);
      }
      return "";
    }
    case TeleopSample::Kind::kTwist: {
      if (!s.linear.allFinite() || !s.angular.allFinite()) {
        non_finite = true;
        return "linear, angular: values must be finite";
      }
      if (s.linear.norm() > limits.max_linear_speed) {
        return "linear: " + Number(s.linear.norm()) + " m/s is beyond " +
               Number(limits.max_linear_speed) + " m/s";
      }
      if (s.angular.norm() > limits.max_angular_speed) {
        return "angular: " + Number(s.angular.norm()) + " rad/s is beyond " +
               Number(limits.max_angular_speed) + " rad/s";
      }
      return "";
    }
  }
  return "kind: unknown";
}

}  // namespace

TeleopResult TeleopAdmission::Admit(const TeleopSample& sample, double now) {
  TeleopResult result;
  bool non_finite = false;
  std::string why = Check(sample, limits_, non_finite);
  if (why.empty() && sample.client_id.size() > limits_.max_client_length) {
    why = "client: longer than " + std::to_string(limits_.max_client_length) + " characters";
  }
  if (!why.empty()) {
    result.verdict = non_finite ? TeleopVerdict::kNonFinite : TeleopVerdict::kOversized;
    result.message = why;
    ++counters_.dropped;
    return result;
  }
  const std::string owner = Owner(now);
  if (!owner.empty() && owner != sample.client_id) {
    result.verdict = TeleopVerdict::kBusy;
    result.message = "busy: " + owner + " owns the target (until " +
                     Number(limits_.ownership_timeout) + " s after its last sample)";
    ++counters_.busy;
    return result;
  }
  if (owner.empty()) {
    result.took_ownership = true;
    ++counters_.takeovers;
  }
  owner_ = sample.client_id;
  owner_source_ = sample.source;
  owner_last_ = now;
  result.id = next_id_++;
  ++counters_.accepted;
  return result;
}

bool TeleopAdmission::End(const std::string& client_id) {
  if (owner_.empty() || owner_ != client_id) return false;
  owner_.clear();
  return true;
}

std::string TeleopAdmission::Owner(double now) const {
  if (owner_.empty() || now - owner_last_ > limits_.ownership_timeout) return "";
  return owner_;
}

}  // namespace hrisim::hri
