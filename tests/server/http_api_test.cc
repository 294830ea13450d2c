// The real HTTP API on 127.0.0.1 (free port) with an empty fleet: auth, error codes, limits,
// security headers, sessions. Robot data paths are covered by tests/integration.
#include "server/http_api.h"

#include <atomic>
#include <thread>

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

namespace skygvins::server {
namespace {

const std::string kToken = "test-token-0123456789";

class HttpApiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    config_.http.port = 0;
    config_.http.threads = 4;
    config_.http.max_sse_clients = 1;
    config_.http.rate_limit_rps = 1000;
    config_.http.rate_limit_burst = 1000;
    config_.http.max_body_bytes = 1024;
    config_.http.web_root = "-";
    Start();
  }
  void Start() {
    auth_ = std::make_unique<Authenticator>(kToken, 60);
    fleet_ = std::make_unique<Fleet>(config_, &hub_, [](const ServerConfig&, std::string* e) {
      *e = "no estimator in this test";
      return std::unique_ptr<EstimatorPort>();
    });
    HttpDeps d;
    d.config = &config_;
    d.fleet = fleet_.get();
    d.hub = &hub_;
    d.auth = auth_.get();
    api_ = std::make_unique<HttpApi>(d);
    std::string err;
    ASSERT_TRUE(api_->Bind(&err)) << err;
    thread_ = std::thread([this] { api_->Serve(); });
    cli_ = std::make_unique<httplib::Client>("127.0.0.1", api_->port());
    cli_->set_read_timeout(5, 0);
    for (int i = 0; i < 100 && !cli_->Get("/livez"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  void TearDown() override {
    api_->Stop();
    if (thread_.joinable()) thread_.join();
  }
  httplib::Headers Auth() const { return {{"Authorization", "Bearer " + kToken}}; }
  static std::string Code(const httplib::Result& r) {
    auto j = nlohmann::json::parse(r->body, nullptr, false);
    if (j.is_discarded() || !j.contains("error")) return "<not an API error: " + r->body + ">";
    return j["error"]["code"].get<std::string>();
  }

  ServerConfig config_;
  EventHub hub_;
  std::unique_ptr<Authenticator> auth_;
  std::unique_ptr<Fleet> fleet_;
  std::unique_ptr<HttpApi> api_;
  std::thread thread_;
  std::unique_ptr<httplib::Client> cli_;
};

TEST_F(HttpApiTest, ProbesNeedNoToken) {
  auto r = cli_->Get("/livez");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  r = cli_->Get("/readyz");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
}

TEST_F(HttpApiTest, MissingOrWrongTokenIs401WithChallenge) {
  for (const char* path : {"/v1/robots", "/v1/health", "/metrics", "/v1/robots/r1/pose", "/v1/stream"}) {
    auto r = cli_->Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 401) << path;
    EXPECT_EQ(Code(r), "UNAUTHORIZED");
    EXPECT_EQ(r->get_header_value("WWW-Authenticate"), "Bearer realm=\"skygvins\"");
    EXPECT_EQ(r->body.find(kToken), std::string::npos);
  }
  auto r = cli_->Get("/v1/robots", {{"Authorization", "Bearer " + kToken + "0"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401);
  r = cli_->Get("/v1/robots", {{"Authorization", kToken}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401);
}

TEST_F(HttpApiTest, ValidTokenGetsJsonWithSecurityHeaders) {
  auto r = cli_->Get("/v1/robots", Auth());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->body, "{\"robots\":[]}");
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
  EXPECT_EQ(r->get_header_value("Cache-Control"), "no-store");
  EXPECT_EQ(r->get_header_value("X-Content-Type-Options"), "nosniff");
  EXPECT_EQ(r->get_header_value("X-Frame-Options"), "DENY");
  r = cli_->Get("/v1/health", Auth());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  auto j = nlohmann::json::parse(r->body);
  EXPECT_EQ(j["level"], "OK");
  EXPECT_TRUE(j["robots"].empty());
}

TEST_F(HttpApiTest, UnknownRobotIs404AndBadIdIs400) {
  auto r = cli_->Get("/v1/robots/r1/pose", Auth());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 404);
  EXPECT_EQ(Code(r), "ROBOT_NOT_FOUND");
  r = cli_->Get("/v1/robots/bad%20id/pose", Auth());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(Code(r), "INVALID_ROBOT_ID");
  r = cli_->Get("/v1/nothing", Auth());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 404);
  EXPECT_EQ(Code(r), "NOT_FOUND");
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
}

TEST_F(HttpApiTest, StreamRejectsBadQuery) {
  auto r = cli_->Get("/v1/stream?robot=a%2Fb", Auth());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(Code(r), "INVALID_ROBOT_ID");
  r = cli_->Get("/v1/stream?foo=1", Auth());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
}

TEST_F(HttpApiTest, StreamRejectsUnknownEventKinds) {
  for (const char* q : {"/v1/stream?events=pose,bogus", "/v1/stream?events=", "/v1/stream?events=pose,,health"}) {
    auto r = cli_->Get(q, Auth());
    ASSERT_TRUE(r) << q;
    EXPECT_EQ(r->status, 400) << q;
    EXPECT_EQ(Code(r), "BAD_REQUEST") << q;
    EXPECT_NE(r->body.find("events"), std::string::npos) << r->body;
  }
}

class StreamApiTest : public HttpApiTest {
 protected:
  void SetUp() override {
    config_.http.port = 0;
    config_.http.threads = 6;
    config_.http.max_sse_clients = 4;  // a closed stream frees its slot only at its next write
    config_.http.rate_limit_rps = 1000;
    config_.http.rate_limit_burst = 1000;
    config_.http.web_root = "-";
    Start();
  }
};

// Satellites events only reach a client that asked for them; pose and health are the default.
TEST_F(StreamApiTest, DeliversOnlyRequestedEventKinds) {
  auto read_stream = [&](const std::string& path) {
    std::string got;
    std::atomic<bool> published{false};
    httplib::Client c("127.0.0.1", api_->port());
    c.set_read_timeout(5, 0);
    std::thread pub([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the stream is open by then
      hub_.Publish("r1", "satellites", R"({"robot_id":"r1","t_ns":1})");
      hub_.Publish("r1", "pose", R"({"robot_id":"r1","t_ns":2})");
      published = true;
    });
    c.Get(path, Auth(), [&](const char* d, size_t n) {
      got.append(d, n);
      return !(published.load() && got.find("event: pose") != std::string::npos);
    });
    pub.join();
    return got;
  };
  const std::string all = read_stream("/v1/stream?events=pose,satellites");
  EXPECT_NE(all.find("event: satellites\ndata: {\"robot_id\":\"r1\",\"t_ns\":1}"), std::string::npos) << all;
  const std::string def = read_stream("/v1/stream");
  EXPECT_NE(def.find("event: pose"), std::string::npos) << def;
  EXPECT_EQ(def.find("event: satellites"), std::string::npos) << def;
}

TEST_F(HttpApiTest, WrongMethodIs405WithAllow) {
  auto r = cli_->Post("/v1/robots", Auth(), "{}", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 405);
  EXPECT_EQ(Code(r), "METHOD_NOT_ALLOWED");
  EXPECT_EQ(r->get_header_value("Allow"), "GET, HEAD");
  r = cli_->Delete("/v1/health", Auth());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 405);
  r = cli_->Get("/v1/session", Auth());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 405);
}

TEST_F(HttpApiTest, OversizedBodyIs413) {
  auto r = cli_->Post("/v1/session", std::string(4096, 'x'), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  EXPECT_EQ(Code(r), "PAYLOAD_TOO_LARGE");
}

TEST_F(HttpApiTest, LongUriIsRefused) {
  auto r = cli_->Get("/v1/robots/" + std::string(3000, 'a') + "/pose", Auth());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 414);
  EXPECT_EQ(Code(r), "URI_TOO_LONG");
}

TEST_F(HttpApiTest, SessionNeedsJsonAndTheToken) {
  auto r = cli_->Post("/v1/session", "token=x", "application/x-www-form-urlencoded");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 415);
  EXPECT_EQ(Code(r), "UNSUPPORTED_MEDIA_TYPE");
  r = cli_->Post("/v1/session", "{\"token\": ", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  r = cli_->Post("/v1/session", "{\"token\": 5}", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  r = cli_->Post("/v1/session", "{\"token\": \"wrong-token-123456\"}", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401);
  r = cli_->Post("/v1/session", nlohmann::json{{"token", kToken}}.dump(), "application/json");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  const std::string cookie = r->get_header_value("Set-Cookie");
  EXPECT_NE(cookie.find("HttpOnly"), std::string::npos);
  EXPECT_NE(cookie.find("SameSite=Strict"), std::string::npos);
  EXPECT_EQ(cookie.find(kToken), std::string::npos);
  const std::string pair = cookie.substr(0, cookie.find(';'));
  r = cli_->Get("/v1/robots", {{"Cookie", pair}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  r = cli_->Delete("/v1/session", {{"Cookie", pair}});
  ASSERT_TRUE(r);
  r = cli_->Get("/v1/robots", {{"Cookie", pair}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401);
}

TEST_F(HttpApiTest, MetricsArePrometheusText) {
  auto r = cli_->Get("/metrics", Auth());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_NE(r->get_header_value("Content-Type").find("text/plain; version=0.0.4"), std::string::npos);
  EXPECT_NE(r->body.find("# TYPE skygvins_robots gauge\nskygvins_robots 0\n"), std::string::npos);
}

TEST_F(HttpApiTest, SecondStreamBeyondLimitIs429) {
  std::atomic<bool> got{false}, release{false};
  std::string first_chunk;
  httplib::Client c1("127.0.0.1", api_->port());
  std::thread t([&] {
    c1.Get("/v1/stream", Auth(), [&](const char* d, size_t n) {
      if (!got) first_chunk.assign(d, n);
      got = true;
      return !release.load();
    });
  });
  for (int i = 0; i < 300 && !got; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(got);
  EXPECT_EQ(first_chunk.rfind("retry: 2000", 0), 0u) << first_chunk;
  auto r = cli_->Get("/v1/stream", Auth());  // http.max_sse_clients = 1
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 429);
  EXPECT_EQ(Code(r), "TOO_MANY_STREAMS");
  EXPECT_EQ(r->get_header_value("Retry-After"), "5");
  release = true;
  t.join();
}

class RateLimitedApiTest : public HttpApiTest {
 protected:
  void SetUp() override {
    config_.http.port = 0;
    config_.http.threads = 4;
    config_.http.max_sse_clients = 1;
    config_.http.rate_limit_rps = 0.5;
    config_.http.rate_limit_burst = 3;
    config_.http.web_root = "-";
    Start();
  }
};

TEST_F(RateLimitedApiTest, TooManyRequestsIs429WithRetryAfter) {
  // SetUp's readiness poll used /livez, which is not rate limited.
  int ok = 0, limited = 0;
  std::string retry;
  for (int i = 0; i < 6; ++i) {
    auto r = cli_->Get("/v1/robots", Auth());
    ASSERT_TRUE(r);
    if (r->status == 200) ++ok;
    if (r->status == 429) {
      ++limited;
      retry = r->get_header_value("Retry-After");
      EXPECT_EQ(Code(r), "RATE_LIMITED");
    }
  }
  EXPECT_EQ(ok, 3);
  EXPECT_EQ(limited, 3);
  EXPECT_EQ(retry, "2");
  auto r = cli_->Get("/livez");  // probes are never limited
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
}

}  // namespace
}  // namespace skygvins::server
