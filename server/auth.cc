#include "server/auth.h"

#include <cstdlib>
#include <fstream>
#include <random>

namespace skygvins::server {

bool ConstantTimeEquals(std::string_view a, std::string_view b) {
  // Always walks the full length of b (the secret) so timing does not depend on the prefix matched.
  volatile unsigned char diff = static_cast<unsigned char>(a.size() != b.size());
  for (size_t i = 0; i < b.size(); ++i) {
    const unsigned char ca = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    diff = diff | (ca ^ static_cast<unsigned char>(b[i]));
  }
  return diff == 0;
}

std::string LoadToken(const AuthConfig& c, std::string* error) {
  std::string token;
  if (!c.token_file.empty()) {
    std::ifstream f(c.token_file);
    if (!f) {
      *error = "auth.token_file: cannot read '" + c.token_file + "'";
      return "";
    }
    std::getline(f, token);
    while (!token.empty() && (token.back() == '\r' || token.back() == ' ' || token.back() == '\t')) token.pop_back();
  } else {
    const char* v = std::getenv(c.token_env.c_str());
    if (v == nullptr) {
      *error = "auth.token_env: environment variable " + c.token_env + " is not set";
      return "";
    }
    token = v;
  }
  if (static_cast<int>(token.size()) < c.min_token_length) {
    *error = "auth: the token is shorter than auth.min_token_length (" + std::to_string(c.min_token_length) + ")";
    return "";
  }
  for (char ch : token) {
    if (ch <= 0x20 || ch >= 0x7f) {
      *error = "auth: the token must be printable ASCII without spaces";
      return "";
    }
  }
  return token;
}

bool Authenticator::CheckBearer(std::string_view h) const {
  constexpr std::string_view kPrefix = "Bearer ";
  if (h.size() <= kPrefix.size() || h.substr(0, kPrefix.size()) != kPrefix) return false;
  return ConstantTimeEquals(h.substr(kPrefix.size()), token_);
}

std::string CookieValue(std::string_view header, std::string_view name) {
  size_t pos = 0;
  while (pos < header.size()) {
    while (pos < header.size() && (header[pos] == ' ' || header[pos] == ';')) ++pos;
    size_t end = header.find(';', pos);
    if (end == std::string_view::npos) end = header.size();
    std::string_view kv = header.substr(pos, end - pos);
    size_t eq = kv.find('=');
    if (eq != std::string_view::npos && kv.substr(0, eq) == name) return std::string(kv.substr(eq + 1));
    pos = end + 1;
  }
  return "";
}

bool Authenticator::CheckCookie(std::string_view cookie_header) {
  const std::string id = CookieValue(cookie_header, kSessionCookie);
  if (id.size() != 64) return false;
  std::lock_guard<std::mutex> lock(mu_);
  const auto now = Clock::now();
  for (auto it = sessions_.begin(); it != sessions_.end();) {
    it = it->second < now ? sessions_.erase(it) : std::next(it);
  }
  // Session ids are random 256-bit values; the lookup leaks nothing useful, but compare in
  // constant time anyway against the matching candidate.
  auto it = sessions_.find(id);
  return it != sessions_.end() && ConstantTimeEquals(id, it->first);
}

std::string Authenticator::NewSession() {
  std::random_device rd;
  static const char* kHex = "0123456789abcdef";
  std::string id;
  for (int i = 0; i < 32; ++i) {
    const unsigned v = rd() & 0xff;
    id += kHex[v >> 4];
    id += kHex[v & 15];
  }
  std::lock_guard<std::mutex> lock(mu_);
  if (sessions_.size() > 10000) sessions_.erase(sessions_.begin());  // bound memory
  sessions_[id] = Clock::now() + std::chrono::milliseconds(static_cast<int64_t>(ttl_s_ * 1000));
  return id;
}

void Authenticator::EndSession(std::string_view cookie_header) {
  const std::string id = CookieValue(cookie_header, kSessionCookie);
  std::lock_guard<std::mutex> lock(mu_);
  sessions_.erase(id);
}

size_t Authenticator::sessions() const {
  std::lock_guard<std::mutex> lock(mu_);
  return sessions_.size();
}

}  // namespace skygvins::server
