#include "server/config.h"

#include <gtest/gtest.h>

namespace skygvins::server {
namespace {

TEST(ServerConfig, DefaultsValidate) { EXPECT_EQ(ValidateConfig(ServerConfig{}), ""); }

TEST(ServerConfig, EmptyFileMeansDefaults) {
  ServerConfig c;
  EXPECT_EQ(ParseConfig("", "c.yaml", &c), "");
  EXPECT_EQ(c.http.port, 8080);
  EXPECT_EQ(c.http.host, "127.0.0.1");
}

TEST(ServerConfig, ParsesEverySection) {
  ServerConfig c;
  const std::string y =
      "http: {host: 127.0.0.1, port: 0, threads: 6, max_sse_clients: 2, rate_limit_rps: 10, web_root: '-'}\n"
      "auth: {token_env: MY_TOKEN, session_ttl_s: 60}\n"
      "dds: {domain_id: 42, transport: shm, interfaces: [127.0.0.1]}\n"
      "robots: {max_robots: 3, allowed: [r1, r2], stale_after_s: 1.5}\n"
      "ingest: {queue_capacity: 100, image_queue_capacity: 4, reorder_window_s: 0.1, watermark: false}\n"
      "estimator: {mode: gvins}\n"
      "log_level: debug\n";
  ASSERT_EQ(ParseConfig(y, "c.yaml", &c), "");
  EXPECT_EQ(c.http.threads, 6);
  EXPECT_EQ(c.auth.token_env, "MY_TOKEN");
  EXPECT_EQ(c.dds.domain_id, 42);
  EXPECT_EQ(c.dds.transport, dds::TransportKind::kShm);
  EXPECT_EQ(c.robots.allowed.size(), 2u);
  EXPECT_DOUBLE_EQ(c.ingest.reorder_window_s, 0.1);
  EXPECT_FALSE(c.ingest.watermark);
  EXPECT_EQ(c.estimator.mode, "gvins");
}

TEST(ServerConfig, UnknownTopLevelKeyNamesIt) {
  ServerConfig c;
  const std::string e = ParseConfig("htpp: {port: 1}\n", "c.yaml", &c);
  EXPECT_NE(e.find("c.yaml: htpp: unknown key"), std::string::npos) << e;
}

TEST(ServerConfig, UnknownNestedKeyNamesIt) {
  ServerConfig c;
  const std::string e = ParseConfig("http: {portt: 1}\n", "c.yaml", &c);
  EXPECT_NE(e.find("http.portt: unknown key"), std::string::npos) << e;
}

TEST(ServerConfig, WrongTypeNamesKey) {
  ServerConfig c;
  const std::string e = ParseConfig("http: {port: eighty}\n", "c.yaml", &c);
  EXPECT_NE(e.find("http.port: expected an integer"), std::string::npos) << e;
  const std::string e2 = ParseConfig("dds: {interfaces: 127.0.0.1}\n", "c.yaml", &c);
  EXPECT_NE(e2.find("dds.interfaces: expected a list"), std::string::npos) << e2;
  const std::string e3 = ParseConfig("ingest: {watermark: yes}\n", "c.yaml", &c);
  EXPECT_NE(e3.find("ingest.watermark: expected true or false, got 'yes'"), std::string::npos) << e3;
}

TEST(ServerConfig, RangeErrorsNameKeyAndValue) {
  ServerConfig c;
  const std::string e = ParseConfig("http: {port: 70000}\n", "c.yaml", &c);
  EXPECT_NE(e.find("http.port: must be in 0..65535, got 70000"), std::string::npos) << e;
  EXPECT_NE(ParseConfig("dds: {domain_id: 233}\n", "c.yaml", &c).find("dds.domain_id"), std::string::npos);
  EXPECT_NE(ParseConfig("dds: {transport: tcp}\n", "c.yaml", &c).find("dds.transport"), std::string::npos);
  EXPECT_NE(ParseConfig("dds: {interfaces: [eth0]}\n", "c.yaml", &c).find("dds.interfaces: not an IPv4"), std::string::npos);
  EXPECT_NE(ParseConfig("robots: {allowed: ['bad id']}\n", "c.yaml", &c).find("robots.allowed[0]"), std::string::npos);
  EXPECT_NE(ParseConfig("estimator: {mode: magic}\n", "c.yaml", &c).find("estimator.mode"), std::string::npos);
  EXPECT_NE(ParseConfig("http: {rate_limit_rps: .nan}\n", "c.yaml", &c).find("http.rate_limit_rps"), std::string::npos);
}

TEST(ServerConfig, BoundariesAreInclusive) {
  ServerConfig c;
  EXPECT_EQ(ParseConfig("http: {port: 65535}\n", "c.yaml", &c), "");
  EXPECT_EQ(ParseConfig("dds: {domain_id: 232}\n", "c.yaml", &c), "");
  EXPECT_NE(ParseConfig("http: {threads: 1}\n", "c.yaml", &c), "");
}

TEST(ServerConfig, CrossKeyChecks) {
  ServerConfig c;
  const std::string e = ParseConfig("http: {threads: 4, max_sse_clients: 4}\n", "c.yaml", &c);
  EXPECT_NE(e.find("http.max_sse_clients: must be below http.threads"), std::string::npos) << e;
  const std::string e2 = ParseConfig("ingest: {queue_capacity: 16, image_queue_capacity: 17}\n", "c.yaml", &c);
  EXPECT_NE(e2.find("ingest.image_queue_capacity"), std::string::npos) << e2;
}

TEST(ServerConfig, FailedParseLeavesOutputUntouched) {
  ServerConfig c;
  c.http.port = 1234;
  EXPECT_NE(ParseConfig("http: {port: 1}\nbogus: 1\n", "c.yaml", &c), "");
  EXPECT_EQ(c.http.port, 1234);
}

TEST(ServerConfig, SyntaxErrorHasLine) {
  ServerConfig c;
  const std::string e = ParseConfig("http:\n  port: [1,\n", "c.yaml", &c);
  EXPECT_NE(e.find("c.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
}

TEST(ServerConfig, MissingFileIsAnError) {
  ServerConfig c;
  EXPECT_NE(LoadConfigFile("/nonexistent/skygvins.yaml", &c).find("cannot open"), std::string::npos);
}

}  // namespace
}  // namespace skygvins::server
