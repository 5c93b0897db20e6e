#include "hrisim/hri/push.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace hrisim::hri {

const char* VerdictName(PushVerdict verdict) {
  switch (verdict) {
    case PushVerdict::kAccepted:
      return "accepted";
    case PushVerdict::kNonFinite:
      return "non_finite";
    case PushVerdict::kUnknownLink:
      return "unknown_link";
    case PushVerdict::kPointTooFar:
      return "point_too_far";
    case PushVerdict::kBadDuration:
      return "bad_duration";
    case PushVerdict::kOversizedString:
      return "oversized_string";
    case PushVerdict::kTooManyClients:
      return "too_many_clients";
    case PushVerdict::kRateLimited:
      return "rate_limited";
    case PushVerdict::kCount:
      break;
  }
  return "unknown";
}

std::uint64_t PushCounters::rejected_total() const {
  std::uint64_t total = 0;
  for (std::uint64_t n : rejected) total += n;
  return total;
}

double ProfileFactor(PushProfile profile, double elapsed, double duration) {
  if (!(elapsed >= 0.0) || !(elapsed < duration)) return 0.0;
  switch (profile) {
    case PushProfile::kStep:
      return 1.0;
    case PushProfile::kRamp: {  // rise and fall over a third of the duration each, at most 0.3 s
      const double edge = std::min(0.3, duration / 3.0);
      return std::min({1.0, elapsed / edge, (duration - elapsed) / edge});
    }
    case PushProfile::kHalfSine:
      return std::sin(M_PI * elapsed / duration);
  }
  return 0.0;
}

bool ClampNorm(Eigen::Vector3d& v, double limit) {
  // Scaled by its largest component first: a finite vector's norm may overflow (norm() of
  // (1e200, 0, 0) is inf, and scaling by limit / inf would make the force zero).
  const double largest = v.cwiseAbs().maxCoeff();
  if (!(largest > 0.0)) return false;
  const Eigen::Vector3d scaled = v / largest;  // largest component +-1
  const double scaled_norm = scaled.norm();    // in [1, sqrt(3)]
  if (largest <= limit / scaled_norm) return false;
  v = scaled * (limit / scaled_norm);
  return true;
}

int PushableLinkIndex(const control::RobotModel& model, const std::string& link) {
  if (link == "tool") return control::kDof - 1;  // the tool frame is link_7's frame
  for (int i = 0; i < control::kDof; ++i) {
    if (model.joints()[i].link_name == link) return i;
  }
  return -1;
}

PushArbiter::PushArbiter(const control::RobotModel& model, const PushLimits& limits)
    : model_(model), limits_(limits) {}

SubmitResult PushArbiter::Submit(const Push& push, double now) {
  SubmitResult result;
  auto reject = [&](PushVerdict verdict, const std::string& message) {
    result.verdict = verdict;
    result.message = message;
    std::lock_guard<std::mutex> lock(mutex_);
    ++counters_.rejected[static_cast<int>(verdict)];
    return result;
  };
  if (push.link.size() > limits_.max_string_length ||
      push.client_id.size() > limits_.max_string_length ||
      push.source.size() > limits_.max_string_length) {
    return reject(PushVerdict::kOversizedString, "link, client_id and source must be at most " +
                                                     std::to_string(limits_.max_string_length) +
                                                     " characters");
  }
  if (!push.point.allFinite() || !push.force.allFinite() || !push.torque.allFinite() ||
      !std::isfinite(push.duration) || !std::isfinite(push.start)) {
    return reject(PushVerdict::kNonFinite,
                  "point, force, torque, start and duration must be finite");
  }
  const int link_index = PushableLinkIndex(model_, push.link);
  if (link_index < 0) {
    return reject(PushVerdict::kUnknownLink,
                  "link: '" + push.link + "' is not a pushable link (link_1..link_7, tool)");
  }
  // stableNorm: norm() reads inf for finite components above ~1e154.
  if (push.point.stableNorm() > limits_.max_point_distance) {
    std::ostringstream msg;
    msg << "point: " << push.point.stableNorm() << " m from the link origin, allowed at most "
        << limits_.max_point_distance << " m";
    return reject(PushVerdict::kPointTooFar, msg.str());
  }
  if (!(push.duration > 0.0) || push.duration > limits_.max_duration) {
    std::ostringstream msg;
    msg << "duration: " << push.duration << " s is outside (0, " << limits_.max_duration << "] s";
    return reject(PushVerdict::kBadDuration, msg.str());
  }
  Push accepted = push;
  if (accepted.start < 0.0) accepted.start = now;
  result.force_clamped = ClampNorm(accepted.force, limits_.max_force);
  result.torque_clamped = ClampNorm(accepted.torque, limits_.max_torque);
  std::lock_guard<std::mutex> lock(mutex_);
  // Rate limit per client: a token bucket refilled at max_rate_per_client, burst of 20.
  const double burst = 20.0;
  auto [it, inserted] = buckets_.try_emplace(accepted.client_id, Bucket{burst, now});
  Bucket& bucket = it->second;
  bucket.tokens =
      std::min(burst, bucket.tokens + (now - bucket.last) * limits_.max_rate_per_client);
  bucket.last = std::max(bucket.last, now);
  if (bucket.tokens < 1.0) {
    ++counters_.rejected[static_cast<int>(PushVerdict::kRateLimited)];
    result.verdict = PushVerdict::kRateLimited;
    result.message = "client " + accepted.client_id + " exceeds " +
                     std::to_string(limits_.max_rate_per_client) + " pushes/s";
    return result;
  }
  bucket.tokens -= 1.0;
  const bool known_client = std::any_of(entries_.begin(), entries_.end(), [&](const Entry& e) {
    return e.push.client_id == accepted.client_id;
  });
  if (!known_client) {
    std::vector<std::string> clients;
    for (const Entry& e : entries_) {
      if (std::find(clients.begin(), clients.end(), e.push.client_id) == clients.end()) {
        clients.push_back(e.push.client_id);
      }
    }
    if (clients.size() >= limits_.max_clients) {
      ++counters_.rejected[static_cast<int>(PushVerdict::kTooManyClients)];
      result.verdict = PushVerdict::kTooManyClients;
      result.message =
          "at most " + std::to_string(limits_.max_clients) + " clients may push at once";
      return result;
    }
  }
  if (buckets_.size() > 4 * limits_.max_clients) {  // forget idle clients' buckets
    for (auto b = buckets_.begin(); b != buckets_.end();) {
      b = (now - b->second.last > 1.0) ? buckets_.erase(b) : std::next(b);
    }
  }
  ++counters_.accepted;
  counters_.force_clamped += result.force_clamped;
  counters_.torque_clamped += result.torque_clamped;
  result.id = next_id_++;
  entries_.push_back(Entry{result.id, std::move(accepted), link_index, false});
  return result;
}

void PushArbiter::EndClient(const std::string& client_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  entries_.erase(std::remove_if(entries_.begin(), entries_.end(),
                                [&](const Entry& e) { return e.push.client_id == client_id; }),
                 entries_.end());
}

void PushArbiter::Clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  entries_.clear();
}

void PushArbiter::Collect(double t, std::vector<ActiveWrench>& wrenches) {
  wrenches.clear();
  std::lock_guard<std::mutex> lock(mutex_);
  entries_.erase(
      std::remove_if(entries_.begin(), entries_.end(),
                     [t](const Entry& e) { return t >= e.push.start + e.push.duration; }),
      entries_.end());
  active_ = 0;
  for (Entry& e : entries_) {
    const double factor = ProfileFactor(e.push.profile, t - e.push.start, e.push.duration);
    if (t < e.push.start) continue;
    ++active_;
    if (!e.applied) {
      e.applied = true;
      ++counters_.applied;
    }
    if (factor <= 0.0) continue;
    wrenches.push_back(
        ActiveWrench{e.link_index, e.push.point, factor * e.push.force, factor * e.push.torque});
  }
}

std::size_t PushArbiter::active_count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return active_;
}

PushCounters PushArbiter::counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counters_;
}

}  // namespace hrisim::hri
