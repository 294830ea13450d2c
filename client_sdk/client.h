#pragma once
// C++ client of the skygvins-server JSON API (proto/openapi.yaml). Every call returns a Result: an
// error value (network, timeout, HTTP status with the API error code, or unparsable body) or the
// typed answer. Idempotent GETs are retried on network errors, timeouts, 429 and 5xx with
// exponential backoff and full jitter (honouring Retry-After), bounded by max_attempts.
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "client_sdk/api_types.h"

namespace skygvins::api {

struct ClientOptions {
  std::string server_url = "http://127.0.0.1:8080";  // scheme://host:port (http only)
  std::string token;                                  // bearer token; empty: none sent
  std::chrono::milliseconds connect_timeout{2000};
  std::chrono::milliseconds read_timeout{5000};
  int max_attempts = 3;                               // >= 1
  std::chrono::milliseconds backoff_initial{100};
  std::chrono::milliseconds backoff_max{2000};
};

class Subscription;

class Client {
 public:
  explicit Client(ClientOptions options);
  ~Client();

  Result<std::vector<RobotSummary>> robots() const;
  Result<Pose> pose(const std::string& robot_id) const;
  Result<SatelliteList> satellites(const std::string& robot_id) const;
  // Ground truth the robot's replay published (404 NO_DATA when it has none).
  Result<GroundTruth> groundtruth(const std::string& robot_id) const;
  Result<RobotHealth> health(const std::string& robot_id) const;
  Result<ServiceHealth> health() const;

  // Subscribes to /v1/stream (Server-Sent Events of pose and health). The callback runs on the
  // subscription's own thread; on_error gets connection errors (the subscription then reconnects
  // with backoff until destroyed). Destroying the Subscription stops it within ~1 s.
  using EventFn = std::function<void(const StreamEvent&)>;
  using ErrorFn = std::function<void(const Error&)>;
  std::unique_ptr<Subscription> subscribe(EventFn on_event, ErrorFn on_error = nullptr,
                                          const std::string& robot_id = "") const;

  // Raw GET with retries; body of a 2xx answer or an error. Exposed for tools (e.g. sky.png).
  Result<std::string> get(const std::string& path) const;

  const ClientOptions& options() const { return options_; }

 private:
  ClientOptions options_;
};

class Subscription {
 public:
  ~Subscription();
  Subscription(const Subscription&) = delete;
  Subscription& operator=(const Subscription&) = delete;
  bool connected() const { return connected_.load(); }
  size_t events() const { return events_.load(); }

 private:
  friend class Client;
  Subscription() = default;
  std::atomic<bool> stop_{false};
  std::atomic<bool> connected_{false};
  std::atomic<size_t> events_{0};
  std::thread thread_;
};

}  // namespace skygvins::api
