#pragma once
// The JSON API of skygvins-server (proto/openapi.yaml) on cpp-httplib: routes, bearer/cookie
// auth, per-client rate limits, request size limits, JSON errors with codes, security headers,
// Server-Sent Events, Prometheus metrics and the dashboard's static files.
#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "client_sdk/api_types.h"
#include "server/auth.h"
#include "server/config.h"
#include "server/event_hub.h"
#include "server/fleet.h"
#include "server/rate_limiter.h"

namespace skygvins::server {

struct HttpDeps {
  const ServerConfig* config = nullptr;
  Fleet* fleet = nullptr;
  EventHub* hub = nullptr;
  Authenticator* auth = nullptr;
  // Server-wide health components (dds, ...), and readiness.
  std::function<std::vector<api::HealthComponent>()> service_components;
  std::function<bool()> ready;
  std::function<std::string()> extra_metrics;  // appended to /metrics
};

// Resolves http.web_root: "" -> the repo's web/ when it exists, "-" -> none. Empty = no static files.
std::string ResolveWebRoot(const std::string& configured);

class HttpApi {
 public:
  explicit HttpApi(HttpDeps deps);
  ~HttpApi();
  // Binds http.host:http.port (port 0: any free port). False and *error on failure.
  bool Bind(std::string* error);
  int port() const;
  // Serves until Stop() (blocking).
  void Serve();
  void Stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skygvins::server
