#include "hrisim/hri/simulation/push.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

namespace hrisim::hri {

const char* PushProfileName(PushProfile profile) {
  switch (profile) {
    case PushProfile::kStep:
      return "step";
    case PushProfile::kRamp:
      return "ramp";
    case PushProfile::kHalfSine:
      return "half_sine";
    case PushProfile::kFade:
      return "fade";
  }
  return "step";
}

const char* PushSourceName(PushSource source) {
  switch (source) {
    case PushSource::kScript:
      return "script";
    case PushSource::kDds:
      return "dds";
    case PushSource::kBrowser:
      return "browser";
    case PushSource::kHttp:
      return "http";
    case PushSource::kLocal:
      return "local";
  }
  return "unknown";
}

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
    case PushVerdict::kBusy:
      return "busy";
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
      return std::sin(std::numbers::pi * elapsed / duration);
    case PushProfile::kFade:  // from full to zero, with zero slope at both ends
      return 0.5 * (1.0 + std::cos(std::numbers::pi * elapsed / duration));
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
  // Rounding may leave the norm an ulp above the limit: shrink it until it is not, so that every
  // bound that reads the clamped vector back (a recording, the scenario it becomes) holds.
  while (limit > 0.0 && v.norm() > limit) v *= 1.0 - std::numeric_limits<double>::epsilon();
  return true;
}

int PushableLinkIndex(const control::RobotModel& model, const std::string& link) {
  if (link == "tool") return control::kDof - 1;  // the tool frame is link_7's frame
  for (int i = 0; i < control::kDof; ++i) {
    if (model.joints()[i].link_name == link) return i;
  }
  return -1;
}

PushAdmission::PushAdmission(const control::RobotModel& model, const PushLimits& limits,
                             std::uint64_t first_id)
    : model_(model), limits_(limits), next_id_(first_id + 1), next_key_(first_id + 1) {}

SubmitResult PushAdmission::Admit(const Push& push, double now, AdmittedPush& admitted) {
  SubmitResult result;
  auto reject = [&](PushVerdict verdict, const std::string& message) {
    result.verdict = verdict;
    result.message = message;
    ++counters_.rejected[static_cast<int>(verdict)];
    return result;
  };
  if (push.link.size() > limits_.max_string_length ||
      push.client_id.size() > limits_.max_string_length) {
    return reject(PushVerdict::kOversizedString, "link and client_id must be at most " +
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
  // norm(), as every reader of the admitted point bounds it (a recording, a scenario); for finite
  // components above ~1e154 it reads inf, which is beyond the bound too. stableNorm for the words.
  if (push.point.norm() > limits_.max_point_distance) {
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
  // Rate limit per client: a token bucket refilled at max_rate_per_client, of rate_burst tokens.
  const double burst = limits_.rate_burst;
  auto found = clients_.find(push.client_id);
  if (found == clients_.end()) {
    std::size_t active = 0;
    for (const auto& [id, c] : clients_) active += c.active_until > now;
    if (active >= limits_.max_clients) {
      return reject(PushVerdict::kTooManyClients,
                    "at most " + std::to_string(limits_.max_clients) + " clients may push at once");
    }
    if (clients_.size() > 4 * limits_.max_clients) {  // forget idle clients
      for (auto c = clients_.begin(); c != clients_.end();) {
        c = (c->second.active_until < now && now - c->second.last > 1.0) ? clients_.erase(c)
                                                                         : std::next(c);
      }
    }
    found = clients_.emplace(push.client_id, Client{next_key_++, burst, now, -1e300}).first;
  }
  Client& client = found->second;
  client.tokens = std::min(
      burst, client.tokens + std::max(0.0, now - client.last) * limits_.max_rate_per_client);
  client.last = std::max(client.last, now);
  if (client.tokens < 1.0) {
    return reject(PushVerdict::kRateLimited, "client " + push.client_id + " exceeds " +
                                                 std::to_string(limits_.max_rate_per_client) +
                                                 " pushes/s");
  }
  if (!(client.active_until > now)) {  // a client coming back counts for the cap again
    std::size_t active = 0;
    for (const auto& [id, c] : clients_) active += c.active_until > now;
    if (active >= limits_.max_clients) {
      return reject(PushVerdict::kTooManyClients,
                    "at most " + std::to_string(limits_.max_clients) + " clients may push at once");
    }
  }
  client.tokens -= 1.0;
  client.active_until = std::max(client.active_until, std::max(now, push.start) + push.duration);
  Eigen::Vector3d force = push.force, torque = push.torque;
  result.force_clamped = ClampNorm(force, limits_.max_force);
  result.torque_clamped = ClampNorm(torque, limits_.max_torque);
  ++counters_.accepted;
  counters_.force_clamped += result.force_clamped;
  counters_.torque_clamped += result.torque_clamped;
  result.id = next_id_++;
  admitted = AdmittedPush{};
  admitted.id = result.id;
  admitted.client = client.key;
  admitted.link_index = link_index;
  for (int i = 0; i < 3; ++i) {
    admitted.point[i] = push.point[i];
    admitted.force[i] = force[i];
    admitted.torque[i] = torque[i];
  }
  admitted.start = push.start;
  admitted.duration = push.duration;
  admitted.profile = push.profile;
  admitted.force_clamped = result.force_clamped;
  admitted.torque_clamped = result.torque_clamped;
  return result;
}

std::uint64_t PushAdmission::Forget(const std::string& client_id) {
  const auto found = clients_.find(client_id);
  if (found == clients_.end()) return 0;
  found->second.active_until = -1e300;
  return found->second.key;
}

PushArbiter::PushArbiter(const control::RobotModel& model, const PushLimits& limits)
    : admission_(model, limits) {
  entries_.reserve(kReservedPushes);  // a live session's tick inserts without allocating
}

SubmitResult PushArbiter::Submit(const Push& push, double now) {
  AdmittedPush admitted;
  const SubmitResult result = admission_.Admit(push, now, admitted);
  if (result.verdict == PushVerdict::kAccepted) {
    if (admitted.start < 0.0) admitted.start = now;
    entries_.push_back(Entry{admitted, false, true});
  }
  return result;
}

void PushArbiter::Insert(const AdmittedPush& push, double now) {
  Entry entry{push, false, false};
  if (entry.push.start < 0.0) entry.push.start = now;
  ++inserted_;
  force_clamped_ += push.force_clamped;
  torque_clamped_ += push.torque_clamped;
  last_inserted_id_ = std::max(last_inserted_id_, push.id);
  entries_.push_back(entry);
}

void PushArbiter::EndClient(const std::string& client_id) {
  const std::uint64_t key = admission_.Forget(client_id);
  if (key == 0) return;
  entries_.erase(
      std::remove_if(entries_.begin(), entries_.end(),
                     [key](const Entry& e) { return e.submitted && e.push.client == key; }),
      entries_.end());
}

void PushArbiter::EndClientKey(std::uint64_t client) {
  entries_.erase(std::remove_if(entries_.begin(), entries_.end(),
                                [client](const Entry& e) { return e.push.client == client; }),
                 entries_.end());
}

void PushArbiter::FadeOutClient(const std::string& client_id, double now, double fade) {
  const std::uint64_t key = admission_.Forget(client_id);
  if (key == 0) return;
  entries_.erase(std::remove_if(entries_.begin(), entries_.end(),
                                [key, now](const Entry& e) {
                                  return e.submitted && e.push.client == key && e.push.start > now;
                                }),
                 entries_.end());
  for (Entry& e : entries_) {
    if (!e.submitted || e.push.client != key || e.fade_length >= 0.0) continue;
    e.fade_start = now;
    e.fade_length = fade;
  }
}

void PushArbiter::Collect(double t, std::vector<ActiveWrench>& wrenches) {
  wrenches.clear();
  entries_.erase(
      std::remove_if(entries_.begin(), entries_.end(),
                     [t](const Entry& e) {
                       return t >= e.push.start + e.push.duration ||
                              (e.fade_length >= 0.0 && t >= e.fade_start + e.fade_length);
                     }),
      entries_.end());
  active_ = 0;
  for (Entry& e : entries_) {
    const AdmittedPush& p = e.push;
    if (t < p.start) continue;
    ++active_;
    if (!e.applied) {
      e.applied = true;
      ++applied_;
    }
    double factor = ProfileFactor(p.profile, t - p.start, p.duration);
    if (e.fade_length > 0.0 && t > e.fade_start) {
      factor *=
          0.5 *
          (1.0 + std::cos(std::numbers::pi * std::min(1.0, (t - e.fade_start) / e.fade_length)));
    }
    if (factor <= 0.0) continue;
    const Eigen::Vector3d point(p.point[0], p.point[1], p.point[2]);
    const Eigen::Vector3d force(p.force[0], p.force[1], p.force[2]);
    const Eigen::Vector3d torque(p.torque[0], p.torque[1], p.torque[2]);
    wrenches.push_back(ActiveWrench{p.link_index, point, factor * force, factor * torque});
  }
}

PushCounters PushArbiter::counters() const {
  PushCounters c = admission_.counters();
  c.accepted += inserted_;
  c.applied = applied_;
  c.force_clamped += force_clamped_;
  c.torque_clamped += torque_clamped_;
  return c;
}

}  // namespace hrisim::hri
