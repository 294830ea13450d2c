#pragma once
// skygvins-server configuration: one plain struct with defaults, loaded from YAML. Every key is
// validated; an unknown key, a wrong type or an out-of-range value is an error naming the key
// ("http.port: must be in 0..65535, got 70000"). The process refuses to start on any error.
#include <cstdint>
#include <string>
#include <vector>

#include "proto/dds_bus.h"

namespace skygvins::server {

struct HttpConfig {
  std::string host = "127.0.0.1";       // listen address; loopback by default
  int port = 8080;                      // 0 = pick a free port (printed on stdout)
  int threads = 8;                      // HTTP worker threads (SSE clients hold one each)
  int max_sse_clients = 4;              // must be < threads
  int64_t max_body_bytes = 16384;       // larger bodies: 413
  int max_uri_bytes = 2048;             // longer request targets: 414/400
  double read_timeout_s = 5.0;          // slow clients are cut after this
  double write_timeout_s = 5.0;
  double keep_alive_timeout_s = 5.0;
  int keep_alive_max_requests = 1000;
  double rate_limit_rps = 50.0;         // per client address, token bucket refill
  double rate_limit_burst = 100.0;      // bucket size
  double sse_heartbeat_s = 1.0;         // comment line interval on /v1/stream
  std::string web_root;                 // dashboard static files; "" = repo web/ when present, "-" = none
};

struct AuthConfig {
  std::string token_file;               // file whose first line is the bearer token
  std::string token_env = "SKYGVINS_TOKEN";  // environment variable used when token_file is empty
  double session_ttl_s = 3600.0;        // browser session cookie lifetime (POST /v1/session)
  int min_token_length = 16;
};

struct RobotsConfig {
  int max_robots = 16;                  // robots beyond this are rejected (ROBOT_LIMIT)
  std::vector<std::string> allowed;     // empty: any well-formed id may appear
  double stale_after_s = 2.0;           // a stream silent this long is STALE
};

struct IngestConfig {
  int queue_capacity = 4096;            // samples per robot between DDS readers and the worker
  int image_queue_capacity = 16;        // images (forward + sky) among them
  double reorder_window_s = 1.0;        // worker reorder buffer: longest hold (sensor time); covers
                                        // the extra delivery time of fragmented 1280x1024 sky images
  bool watermark = true;                // release earlier, once every active stream is past a sample
                                        // (server/stream_watermark.h); false: always the full window
  int reorder_capacity = 2048;          // reorder buffer bound
  double max_future_s = 3600.0;         // stamp more than this ahead of the robot's newest: CLOCK_JUMP
};

struct EstimatorConfig {
  std::string mode = "skygvins";        // vio | gvins | skygvins
  double snapshot_interval_s = 0.05;    // how often a worker republishes its snapshot at most
  std::string rig_file;                 // sensor rig (dataset.yaml format); "" = estimator defaults
};

struct ServerConfig {
  HttpConfig http;
  AuthConfig auth;
  dds::BusOptions dds;
  RobotsConfig robots;
  IngestConfig ingest;
  EstimatorConfig estimator;
  std::string log_level = "info";       // debug | info | warn | error
};

// Empty on success, else "<source>: <key>: what".
std::string ParseConfig(const std::string& yaml_text, const std::string& source, ServerConfig* out);
std::string LoadConfigFile(const std::string& path, ServerConfig* out);
// Range checks across keys (also applied by ParseConfig). Empty when valid.
std::string ValidateConfig(const ServerConfig& c);

}  // namespace skygvins::server
