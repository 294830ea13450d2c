#pragma once
// Bearer-token authentication. The token comes from a file or an environment variable, is
// compared in constant time and is never logged. Browsers (whose EventSource cannot send an
// Authorization header) exchange the token once for an HttpOnly, SameSite=Strict session cookie
// via POST /v1/session; the cookie value is a random session id, never the token.
#include <chrono>
#include <map>
#include <mutex>
#include <string>
#include <string_view>

#include "server/config.h"

namespace skygvins::server {

// Length-independent time for equal-length inputs; different lengths compare unequal without
// revealing where they differ.
bool ConstantTimeEquals(std::string_view a, std::string_view b);

// Reads the token per the config (file first line, or env). Empty string + *error on failure.
std::string LoadToken(const AuthConfig& c, std::string* error);

inline constexpr const char* kSessionCookie = "skygvins_session";

class Authenticator {
 public:
  Authenticator(std::string token, double session_ttl_s) : token_(std::move(token)), ttl_s_(session_ttl_s) {}

  // "Authorization: Bearer <token>" header value.
  bool CheckBearer(std::string_view authorization_header) const;
  // Value of the Cookie header; true if it carries a live session.
  bool CheckCookie(std::string_view cookie_header);
  bool CheckToken(std::string_view token) const { return ConstantTimeEquals(token, token_); }

  // New session id (64 hex chars from std::random_device), valid for the TTL.
  std::string NewSession();
  void EndSession(std::string_view cookie_header);
  double ttl_s() const { return ttl_s_; }
  size_t sessions() const;

 private:
  using Clock = std::chrono::steady_clock;
  std::string token_;
  double ttl_s_;
  mutable std::mutex mu_;
  std::map<std::string, Clock::time_point, std::less<>> sessions_;  // id -> expiry
};

// Extracts a cookie's value from a Cookie header ("a=1; skygvins_session=abc"). Empty if absent.
std::string CookieValue(std::string_view header, std::string_view name);

}  // namespace skygvins::server
