// The viewer's access token (README, "The viewer"; docs/DESIGN.md, "The viewer's token"): where a
// request carries it, the constant-time comparison, and the limiter of wrong tokens per address.
// No Boost here: requests come in as their target and header values.
#pragma once

#include <chrono>
#include <cstddef>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

namespace hrisim::net::detail {

/// Whether `given` equals `expected`, in a time that depends on the lengths only, never on where
/// the first differing character is.
bool TokensEqual(std::string_view expected, std::string_view given);

/// Where a request carried its token.
enum class TokenSource { kHeader, kQuery, kCookie };

/// A token a request presented.
struct PresentedToken {
  std::string value;
  TokenSource source = TokenSource::kHeader;
};

/// The token of a request, looked for in this order: the Authorization header ("token <t>" or
/// "Bearer <t>", the scheme in any case), the target's query parameter "token", the cookie
/// `cookie_name` in the Cookie header. nullopt when it carries none.
std::optional<PresentedToken> FindToken(std::string_view target, std::string_view authorization,
                                        std::string_view cookies, std::string_view cookie_name);

/// Counts the wrong tokens of each address: once `max_failures` came within `window` s of the
/// first of them, the address is blocked for `block` s (its token attempts get 429), then starts
/// afresh. Addresses are independent of each other. Thread-safe.
class AuthLimiter {
 public:
  using Clock = std::chrono::steady_clock;

  AuthLimiter(std::size_t max_failures, double window, double block);
  AuthLimiter(const AuthLimiter&) = delete;
  AuthLimiter& operator=(const AuthLimiter&) = delete;

  /// s until `peer` may try a token again (rounded up, at least 1), or 0 when it may now.
  int BlockedFor(const std::string& peer, Clock::time_point now = Clock::now());
  /// Counts a wrong token of `peer`.
  void Fail(const std::string& peer, Clock::time_point now = Clock::now());
  /// Addresses the limiter remembers (with failures in a window, or blocked).
  std::size_t peers() const;

 private:
  struct Record {
    std::size_t failures = 0;
    Clock::time_point first{};          // of the failures in the current window
    Clock::time_point blocked_until{};  // in the past when not blocked
  };
  void Sweep(Clock::time_point now);

  const std::size_t max_failures_;
  const Clock::duration window_, block_;
  mutable std::mutex mutex_;  // lock order: a leaf (nothing is taken under it)
  std::map<std::string, Record> records_;
  std::size_t sweep_above_ = 1024;
};

}  // namespace hrisim::net::detail
