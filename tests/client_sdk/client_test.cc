// Client SDK against real HTTP servers on 127.0.0.1: a well-behaved one, a garbage-speaking one,
// a slow one, a flaky one and none at all. Errors must come back as values within the timeout.
#include "client_sdk/client.h"

#include <atomic>
#include <chrono>
#include <thread>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <httplib.h>

#include "client_sdk/api_json.h"

namespace skygvins::api {
namespace {

using Clock = std::chrono::steady_clock;

Pose SamplePose() {
  Pose p;
  p.robot_id = "r1";
  p.t_ns = 1'400'000'000'123'456'789LL;
  p.age_s = 0.25;
  p.state = "GNSS_VIO";
  p.valid = true;
  p.global = true;
  p.frame = "enu";
  p.lat_deg = 31.03;
  p.lon_deg = 121.44;
  p.height_m = 10.5;
  p.p_enu_m = {1, 2, 3};
  p.covariance[0] = 0.04;
  return p;
}

TEST(ApiJson, PoseRoundTrip) {
  const Pose p = SamplePose();
  auto r = ParsePose(ToJson(p));
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r.value().robot_id, "r1");
  EXPECT_EQ(r.value().t_ns, p.t_ns);  // int64 exact
  EXPECT_DOUBLE_EQ(r.value().lat_deg, 31.03);
  EXPECT_EQ(r.value().p_enu_m, p.p_enu_m);
  EXPECT_EQ(r.value().covariance, p.covariance);
  EXPECT_EQ(r.value().frame, "enu");
}

TEST(ApiJson, NonFiniteBecomesNull) {
  Satellite s;
  s.sat = "G05";
  s.az_deg = std::nan("");
  SatelliteList l;
  l.satellites.push_back(s);
  const std::string j = ToJson(l);
  EXPECT_NE(j.find("\"az_deg\":null"), std::string::npos) << j;
  auto r = ParseSatellites(j);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_TRUE(std::isnan(r.value().satellites[0].az_deg));
  EXPECT_FALSE(r.value().satellites[0].residual_m.has_value());
}

TEST(ApiJson, HealthRoundTrip) {
  ServiceHealth h;
  h.level = Level::kStale;
  RobotHealth rh;
  rh.robot_id = "r1";
  rh.level = Level::kWarn;
  rh.components.push_back(HealthComponent{"imu", Level::kWarn, "rate low", {{"rate_hz", 90.0}}});
  h.robots.push_back(rh);
  auto r = ParseServiceHealth(ToJson(h));
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r.value().level, Level::kStale);
  EXPECT_EQ(r.value().robots[0].components[0].values.at("rate_hz"), 90.0);
}

TEST(ApiJson, GarbageTruncatedAndWrongTypesAreParseErrors) {
  const std::string good = ToJson(SamplePose());
  for (size_t cut : {size_t{0}, size_t{1}, good.size() / 2, good.size() - 1}) {
    auto r = ParsePose(good.substr(0, cut));
    ASSERT_FALSE(r.ok()) << cut;
    EXPECT_EQ(r.error().kind, ErrorKind::kParse);
  }
  auto r = ParsePose("\x89PNG\r\n\x1a\n");
  EXPECT_FALSE(r.ok());
  r = ParsePose("[1,2,3]");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("pose"), std::string::npos);
  std::string wrong = good;
  wrong.replace(wrong.find("\"valid\":true"), 12, "\"valid\":\"yes\"");
  r = ParsePose(wrong);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("pose.valid: expected a boolean"), std::string::npos) << r.error().message;
  auto h = ParseServiceHealth("{\"level\":\"FINE\",\"uptime_s\":1,\"components\":[],\"robots\":[]}");
  ASSERT_FALSE(h.ok());
  EXPECT_NE(h.error().message.find("health.level"), std::string::npos);
  // Deep nesting must not crash.
  auto d = ParseRobots(std::string(100000, '[') + std::string(100000, ']'));
  EXPECT_FALSE(d.ok());
}

// A real server whose behaviour each test sets.
class FakeServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    port_ = svr_.bind_to_any_port("127.0.0.1");
    ASSERT_GT(port_, 0);
    thread_ = std::thread([this] { svr_.listen_after_bind(); });
    while (!svr_.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  void TearDown() override {
    svr_.stop();
    thread_.join();
  }
  ClientOptions Opts() const {
    ClientOptions o;
    o.server_url = "http://127.0.0.1:" + std::to_string(port_);
    o.token = "tok-0123456789abcdef";
    o.read_timeout = std::chrono::milliseconds(500);
    o.connect_timeout = std::chrono::milliseconds(500);
    o.backoff_initial = std::chrono::milliseconds(10);
    o.backoff_max = std::chrono::milliseconds(50);
    return o;
  }
  httplib::Server svr_;
  int port_ = 0;
  std::thread thread_;
};

TEST_F(FakeServerTest, ParsesGoodAnswersAndSendsTheToken) {
  std::string auth;
  svr_.Get("/v1/robots/r1/pose", [&](const httplib::Request& req, httplib::Response& res) {
    auth = req.get_header_value("Authorization");
    res.set_content(ToJson(SamplePose()), "application/json");
  });
  Client c(Opts());
  auto r = c.pose("r1");
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r.value().state, "GNSS_VIO");
  EXPECT_EQ(auth, "Bearer tok-0123456789abcdef");
}

TEST_F(FakeServerTest, GarbageAndTruncatedBodiesAreErrorValues) {
  svr_.Get("/v1/robots", [](const httplib::Request&, httplib::Response& res) { res.set_content("<html>oops</html>", "text/html"); });
  svr_.Get("/v1/robots/r1/pose", [](const httplib::Request&, httplib::Response& res) {
    const std::string j = ToJson(SamplePose());
    res.set_content(j.substr(0, j.size() / 2), "application/json");
  });
  Client c(Opts());
  auto r = c.robots();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::kParse);
  auto p = c.pose("r1");
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().kind, ErrorKind::kParse);
}

TEST_F(FakeServerTest, ApiErrorsCarryStatusAndCodeWithoutRetry) {
  std::atomic<int> calls{0};
  svr_.Get("/v1/robots/zz/pose", [&](const httplib::Request&, httplib::Response& res) {
    calls++;
    res.status = 404;
    res.set_content(ErrorJson("ROBOT_NOT_FOUND", "no robot 'zz'"), "application/json");
  });
  Client c(Opts());
  auto r = c.pose("zz");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::kHttp);
  EXPECT_EQ(r.error().http_status, 404);
  EXPECT_EQ(r.error().code, "ROBOT_NOT_FOUND");
  EXPECT_EQ(calls.load(), 1);  // 4xx is not retried
}

TEST_F(FakeServerTest, RetriesServerErrorsWithBackoff) {
  std::atomic<int> calls{0};
  svr_.Get("/v1/health", [&](const httplib::Request&, httplib::Response& res) {
    if (calls++ < 2) {
      res.status = 503;
      res.set_content(ErrorJson("NOT_READY", "warming up"), "application/json");
      return;
    }
    res.set_content(ToJson(ServiceHealth{}), "application/json");
  });
  Client c(Opts());
  auto r = c.health();
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(calls.load(), 3);
  ClientOptions one = Opts();
  one.max_attempts = 1;
  calls = 0;
  auto r1 = Client(one).health();
  ASSERT_FALSE(r1.ok());
  EXPECT_EQ(r1.error().http_status, 503);
}

TEST_F(FakeServerTest, SlowServerTimesOutWithinTheTimeout) {
  svr_.Get("/v1/robots", [](const httplib::Request&, httplib::Response& res) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    res.set_content("{\"robots\":[]}", "application/json");
  });
  ClientOptions o = Opts();
  o.read_timeout = std::chrono::milliseconds(200);
  o.max_attempts = 1;
  const auto t0 = Clock::now();
  auto r = Client(o).robots();
  const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::kTimeout) << r.error().ToString();
  EXPECT_LT(dt, 1.0);
}

TEST_F(FakeServerTest, SubscriptionDeliversEventsAndStopsOnDestruction) {
  svr_.Get("/v1/stream", [](const httplib::Request&, httplib::Response& res) {
    res.set_chunked_content_provider("text/event-stream", [](size_t, httplib::DataSink& sink) {
      const std::string ev = "event: pose\ndata: " + ToJson(SamplePose()) + "\n\n: ping\n\n";
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      return sink.write(ev.data(), ev.size());
    });
  });
  std::atomic<int> events{0};
  auto sub = Client(Opts()).subscribe([&](const StreamEvent& e) {
    if (e.pose && e.pose->robot_id == "r1") events++;
  });
  for (int i = 0; i < 200 && events < 3; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_GE(events.load(), 3);
  const auto t0 = Clock::now();
  sub.reset();
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 1.5);
}

TEST(ClientErrors, DownServerIsANetworkErrorQuickly) {
  // A port that was free a moment ago: bound, never listened on, closed.
  int port = 0;
  {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
    socklen_t len = sizeof(a);
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    port = ntohs(a.sin_port);
    ::close(fd);
  }
  ClientOptions o;
  o.server_url = "http://127.0.0.1:" + std::to_string(port);
  o.backoff_initial = std::chrono::milliseconds(20);
  o.backoff_max = std::chrono::milliseconds(40);
  const auto t0 = Clock::now();
  auto r = Client(o).robots();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::kNetwork) << r.error().ToString();
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 2.0);
}

TEST(ClientErrors, BadArgumentsAreErrors) {
  ClientOptions o;
  o.server_url = "ftp://x";
  auto r = Client(o).robots();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::kInvalidArgument);
  o.server_url = "http://127.0.0.1:1";
  auto p = Client(o).pose("");
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().kind, ErrorKind::kInvalidArgument);
}

}  // namespace
}  // namespace skygvins::api
