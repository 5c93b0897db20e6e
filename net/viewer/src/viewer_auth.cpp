#include "viewer_auth.h"

#include <algorithm>
#include <cctype>

namespace hrisim::net::detail {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

bool EqualsIgnoringCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

// The value of "token <t>" or "Bearer <t>" ("" for another scheme or none).
std::string_view FromAuthorization(std::string_view header) {
  header = Trim(header);
  const std::size_t space = header.find_first_of(" \t");
  if (space == std::string_view::npos) return {};
  const std::string_view scheme = header.substr(0, space);
  if (!EqualsIgnoringCase(scheme, "token") && !EqualsIgnoringCase(scheme, "bearer")) return {};
  return Trim(header.substr(space + 1));
}

// The value of the query parameter "token" of a request target ("" when absent).
std::string_view FromQuery(std::string_view target) {
  const std::size_t q = target.find('?');
  if (q == std::string_view::npos) return {};
  std::string_view query = target.substr(q + 1);
  query = query.substr(0, std::min(query.find('#'), query.size()));
  while (!query.empty()) {
    const std::size_t amp = std::min(query.find('&'), query.size());
    const std::string_view pair = query.substr(0, amp);
    if (pair.rfind("token=", 0) == 0) return pair.substr(6);
    query.remove_prefix(std::min(amp + 1, query.size()));
  }
  return {};
}

// The value of cookie `name` in a Cookie header ("name=value; other=...", "" when absent).
std::string_view FromCookies(std::string_view cookies, std::string_view name) {
  while (!cookies.empty()) {
    const std::size_t semi = std::min(cookies.find(';'), cookies.size());
    const std::string_view pair = Trim(cookies.substr(0, semi));
    const std::size_t eq = pair.find('=');
    if (eq != std::string_view::npos && Trim(pair.substr(0, eq)) == name) {
      return Trim(pair.substr(eq + 1));
    }
    cookies.remove_prefix(std::min(semi + 1, cookies.size()));
  }
  return {};
}

}  // namespace

bool TokensEqual(std::string_view expected, std::string_view given) {
  // Every character of both is visited whatever their contents; only the lengths decide the
  // number of steps. The differences are OR-ed together, never tested on the way.
  const std::size_t n = std::max(expected.size(), given.size());
  unsigned difference = expected.size() == given.size() ? 0u : 1u;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char a = i < expected.size() ? static_cast<unsigned char>(expected[i]) : 0;
    const unsigned char b = i < given.size() ? static_cast<unsigned char>(given[i]) : 0;
    difference |= static_cast<unsigned>(a ^ b);
  }
  return difference == 0;
}

std::optional<PresentedToken> FindToken(std::string_view target, std::string_view authorization,
                                        std::string_view cookies, std::string_view cookie_name) {
  if (const std::string_view t = FromAuthorization(authorization); !t.empty()) {
    return PresentedToken{std::string(t), TokenSource::kHeader};
  }
  if (const std::string_view t = FromQuery(target); !t.empty()) {
    return PresentedToken{std::string(t), TokenSource::kQuery};
  }
  if (const std::string_view t = FromCookies(cookies, cookie_name); !t.empty()) {
    return PresentedToken{std::string(t), TokenSource::kCookie};
  }
  return std::nullopt;
}

AuthLimiter::AuthLimiter(std::size_t max_failures, double window, double block)
    : max_failures_(max_failures),
      window_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(window))),
      block_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(block))) {}

int AuthLimiter::BlockedFor(const std::string& peer, Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = records_.find(peer);
  if (it == records_.end() || it->second.blocked_until <= now) return 0;
  const double left = std::chrono::duration<double>(it->second.blocked_until - now).count();
  return std::max(1, static_cast<int>(left + 0.999999));
}

void AuthLimiter::Fail(const std::string& peer, Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = records_.find(peer);
  if (it == records_.end()) {
    if (records_.size() >= sweep_above_) Sweep(now);
    it = records_.emplace(peer, Record{}).first;
  }
  Record& r = it->second;
  if (r.blocked_until > now) return;  // blocked already: nothing was compared
  if (r.failures == 0 || now - r.first > window_) {
    r.failures = 0;
    r.first = now;
  }
  if (++r.failures >= max_failures_) {
    r.failures = 0;
    r.blocked_until = now + block_;
  }
}

std::size_t AuthLimiter::peers() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return records_.size();
}

// Forgets the addresses that are neither blocked nor inside a window; the next sweep waits until
// the map has doubled, so sweeps cost O(1) per failure on average.
void AuthLimiter::Sweep(Clock::time_point now) {
  for (auto it = records_.begin(); it != records_.end();) {
    const Record& r = it->second;
    const bool idle = r.blocked_until <= now && (r.failures == 0 || now - r.first > window_);
    it = idle ? records_.erase(it) : std::next(it);
  }
  sweep_above_ = std::max<std::size_t>(1024, 2 * records_.size());
}

}  // namespace hrisim::net::detail
