// The viewer server's options and token: the options' ranges, the token's form, a fresh random
// token, and whether a bind address is loopback.
#include "viewer_options.h"

#include <array>
#include <boost/asio/ip/address.hpp>
#include <boost/beast/core/error.hpp>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace hrisim::net {
namespace {

namespace beast = boost::beast;
namespace asio = boost::asio;

}  // namespace

// Throws std::invalid_argument naming the first option out of its range.
void detail::CheckOptions(const ViewerOptions& o) {
  const auto count = [](const char* name, std::size_t value) {
    if (value < 1 || value > 100000) {
      throw std::invalid_argument(std::string("viewer: ") + name + " must be in [1, 100000], got " +
                                  std::to_string(value));
    }
  };
  count("max_streams", o.max_streams);
  count("max_streams_per_peer", o.max_streams_per_peer);
  count("max_requests", o.max_requests);
  count("max_requests_per_peer", o.max_requests_per_peer);
  const auto range = [](const char* name, double value, double low, double high, const char* unit) {
    if (!(value > low && value <= high)) {  // also refuses NaN
      std::ostringstream message;
      message << "viewer: " << name << " must be in (" << low << ", " << high << "] " << unit
              << ", got " << value;
      throw std::invalid_argument(message.str());
    }
  };
  range("requests_per_second", o.requests_per_second, 0.0, 1e6, "per second");
  if (!(o.request_burst >= 1.0 && o.request_burst <= 1e6)) {
    std::ostringstream message;
    message << "viewer: request_burst must be in [1, 1e+06] requests, got " << o.request_burst;
    throw std::invalid_argument(message.str());
  }
  range("header_timeout", o.header_timeout, 0.0, 3600.0, "s");
  range("body_timeout", o.body_timeout, 0.0, 3600.0, "s");
  range("idle_timeout", o.idle_timeout, 0.0, 3600.0, "s");
  count("auth_failures", o.auth_failures);
  range("auth_window", o.auth_window, 0.0, 86400.0, "s");
  range("auth_block", o.auth_block, 0.0, 86400.0, "s");
  if (!o.token.empty()) {
    if (const std::string error = CheckViewerToken(o.token); !error.empty()) {
      throw std::invalid_argument("viewer: token: " + error);
    }
  } else if (!IsLoopbackBind(o.bind)) {
    throw std::invalid_argument("viewer: token: needed on " + o.bind +
                                ", which is not a loopback address (127.0.0.0/8, ::1, localhost)");
  }
}

std::string MakeViewerToken() {
  std::ifstream urandom("/dev/urandom", std::ios::binary);
  std::array<unsigned char, 24> bytes{};
  if (!urandom.read(reinterpret_cast<char*>(bytes.data()), bytes.size())) {
    throw std::runtime_error("viewer: cannot read /dev/urandom for the token");
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string token;
  for (const unsigned char b : bytes) {
    token.push_back(kHex[b >> 4]);
    token.push_back(kHex[b & 15]);
  }
  return token;
}

std::string CheckViewerToken(const std::string& token) {
  const std::string form = "expected 16 to 256 characters of A-Z, a-z, 0-9, '_' and '-'";
  if (token.size() < 16 || token.size() > 256) {
    return form + ", got " + std::to_string(token.size()) + " characters";
  }
  for (std::size_t i = 0; i < token.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (std::isalnum(c) || c == '_' || c == '-') continue;
    char shown[8];
    if (c > 32 && c < 127) {
      std::snprintf(shown, sizeof shown, "'%c'", c);
    } else {
      std::snprintf(shown, sizeof shown, "\\x%02x", c);
    }
    return form + ", got " + shown + " at position " + std::to_string(i + 1);
  }
  return "";
}

bool IsLoopbackBind(const std::string& bind) {
  if (bind == "localhost") return true;
  beast::error_code ec;
  const asio::ip::address address = asio::ip::make_address(bind, ec);
  if (ec) return false;
  if (address.is_v4()) return address.to_v4().is_loopback();
  const asio::ip::address_v6 v6 = address.to_v6();
  if (v6.is_v4_mapped()) return asio::ip::make_address_v4(asio::ip::v4_mapped, v6).is_loopback();
  return v6.is_loopback();
}

}  // namespace hrisim::net
