#include "server/auth.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include <unistd.h>

#include <gtest/gtest.h>

#include "server/rate_limiter.h"

namespace skygvins::server {
namespace {

const std::string kToken = "0123456789abcdef-token";

TEST(Auth, ConstantTimeEquals) {
  EXPECT_TRUE(ConstantTimeEquals("abc", "abc"));
  EXPECT_FALSE(ConstantTimeEquals("abd", "abc"));
  EXPECT_FALSE(ConstantTimeEquals("ab", "abc"));
  EXPECT_FALSE(ConstantTimeEquals("abcd", "abc"));
  EXPECT_FALSE(ConstantTimeEquals("", "abc"));
}

TEST(Auth, BearerHeader) {
  Authenticator a(kToken, 60);
  EXPECT_TRUE(a.CheckBearer("Bearer " + kToken));
  EXPECT_FALSE(a.CheckBearer("bearer " + kToken));
  EXPECT_FALSE(a.CheckBearer("Bearer " + kToken + "x"));
  EXPECT_FALSE(a.CheckBearer("Basic " + kToken));
  EXPECT_FALSE(a.CheckBearer("Bearer "));
  EXPECT_FALSE(a.CheckBearer(""));
}

TEST(Auth, SessionCookies) {
  Authenticator a(kToken, 60);
  const std::string id = a.NewSession();
  EXPECT_EQ(id.size(), 64u);
  EXPECT_NE(id.find_first_not_of("0123456789abcdef"), 0u);
  EXPECT_TRUE(a.CheckCookie("theme=dark; skygvins_session=" + id));
  EXPECT_FALSE(a.CheckCookie("skygvins_session=" + std::string(64, '0')));
  EXPECT_FALSE(a.CheckCookie("skygvins_session=" + kToken));  // the token is not a session id
  EXPECT_NE(a.NewSession(), id);
  a.EndSession("skygvins_session=" + id);
  EXPECT_FALSE(a.CheckCookie("skygvins_session=" + id));
}

TEST(Auth, SessionsExpire) {
  Authenticator a(kToken, 0.05);
  const std::string id = a.NewSession();
  EXPECT_TRUE(a.CheckCookie("skygvins_session=" + id));
  std::this_thread::sleep_for(std::chrono::milliseconds(80));
  EXPECT_FALSE(a.CheckCookie("skygvins_session=" + id));
  EXPECT_EQ(a.sessions(), 0u);
}

TEST(Auth, CookieValueParsing) {
  EXPECT_EQ(CookieValue("a=1; b=2", "b"), "2");
  EXPECT_EQ(CookieValue("a=1;b=2", "a"), "1");
  EXPECT_EQ(CookieValue("ab=1", "a"), "");
  EXPECT_EQ(CookieValue("", "a"), "");
}

TEST(Auth, TokenFromFileAndEnv) {
  const auto path = std::filesystem::temp_directory_path() / ("skygvins_token_" + std::to_string(::getpid()));
  {
    std::ofstream f(path);
    f << kToken << "\n";
  }
  AuthConfig c;
  c.token_file = path.string();
  std::string err;
  EXPECT_EQ(LoadToken(c, &err), kToken);
  c.min_token_length = 64;
  EXPECT_EQ(LoadToken(c, &err), "");
  EXPECT_NE(err.find("min_token_length"), std::string::npos);
  EXPECT_EQ(err.find(kToken), std::string::npos);  // the token never appears in messages
  std::filesystem::remove(path);
  c = AuthConfig{};
  c.token_file = path.string();
  EXPECT_EQ(LoadToken(c, &err), "");
  EXPECT_NE(err.find("auth.token_file"), std::string::npos);

  AuthConfig e;
  e.token_env = "SKYGVINS_TEST_TOKEN_ENV";
  ::unsetenv(e.token_env.c_str());
  EXPECT_EQ(LoadToken(e, &err), "");
  EXPECT_NE(err.find("SKYGVINS_TEST_TOKEN_ENV"), std::string::npos);
  ::setenv(e.token_env.c_str(), kToken.c_str(), 1);
  EXPECT_EQ(LoadToken(e, &err), kToken);
  ::setenv(e.token_env.c_str(), "has space in the token", 1);
  EXPECT_EQ(LoadToken(e, &err), "");
  ::unsetenv(e.token_env.c_str());
}

TEST(RateLimit, BurstThenRetryAfter) {
  RateLimiter r(2.0, 3.0);
  const auto t0 = RateLimiter::Clock::now();
  int retry = 0;
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(r.Allow("a", t0, &retry)) << i;
  EXPECT_FALSE(r.Allow("a", t0, &retry));
  EXPECT_EQ(retry, 1);  // one token back after 0.5 s -> rounded up to 1 s
  EXPECT_TRUE(r.Allow("b", t0, &retry));  // per key
  EXPECT_FALSE(r.Allow("a", t0 + std::chrono::milliseconds(400), &retry));
  EXPECT_TRUE(r.Allow("a", t0 + std::chrono::milliseconds(500), &retry));
}

TEST(RateLimit, RetryAfterReflectsRate) {
  RateLimiter r(0.1, 1.0);
  const auto t0 = RateLimiter::Clock::now();
  int retry = 0;
  EXPECT_TRUE(r.Allow("a", t0, &retry));
  EXPECT_FALSE(r.Allow("a", t0, &retry));
  EXPECT_EQ(retry, 10);
}

TEST(RateLimit, KeyTableIsBounded) {
  RateLimiter r(1.0, 1.0, 8);
  int retry = 0;
  const auto t0 = RateLimiter::Clock::now();
  for (int i = 0; i < 100; ++i) r.Allow("k" + std::to_string(i), t0, &retry);
  EXPECT_LE(r.keys(), 8u);
}

}  // namespace
}  // namespace skygvins::server
