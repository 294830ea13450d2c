#include "server/http_api.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <sstream>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "client_sdk/api_json.h"
#include "server/sky_render.h"
#include "server/validate.h"

namespace skygvins::server {

namespace {

using json = nlohmann::json;

constexpr const char* kJson = "application/json";

void SendError(httplib::Response& res, int status, const std::string& code, const std::string& message) {
  res.status = status;
  res.set_content(api::ErrorJson(code, message), kJson);
}

const char* CodeForStatus(int status) {
  switch (status) {
    case 400: return "BAD_REQUEST";
    case 401: return "UNAUTHORIZED";
    case 404: return "NOT_FOUND";
    case 405: return "METHOD_NOT_ALLOWED";
    case 413: return "PAYLOAD_TOO_LARGE";
    case 414: return "URI_TOO_LONG";
    case 415: return "UNSUPPORTED_MEDIA_TYPE";
    case 416: return "RANGE_NOT_SATISFIABLE";
    case 429: return "RATE_LIMITED";
    case 431: return "HEADERS_TOO_LARGE";
    case 503: return "NOT_READY";
    default: return status >= 500 ? "INTERNAL" : "ERROR";
  }
}

// API routes: path pattern -> allowed methods. Robots' sub-resources are matched by prefix.
struct RouteMatch {
  bool api = false;          // an API path (auth + JSON errors)
  bool probe = false;        // /livez, /readyz: no auth
  std::string allow;         // allowed methods ("GET, HEAD")
  bool public_route = false; // POST /v1/session: no prior auth
};

RouteMatch MatchRoute(const std::string& path, const std::string& method) {
  RouteMatch m;
  if (path == "/livez" || path == "/readyz") {
    m.api = m.probe = true;
    m.allow = "GET, HEAD";
  } else if (path == "/v1/session") {
    m.api = true;
    m.allow = "POST, DELETE";
    m.public_route = method == "POST";
  } else if (path == "/metrics" || path.rfind("/v1/", 0) == 0 || path == "/v1") {
    m.api = true;
    m.allow = "GET, HEAD";
  }
  return m;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(std::floor(q * static_cast<double>(v.size() - 1) + 0.5)));
  return v[i];
}

std::string Label(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '\\' || c == '"') o += '\\';
    if (c == '\n') { o += "\\n"; continue; }
    o += c;
  }
  return o;
}

}  // namespace

std::string ResolveWebRoot(const std::string& configured) {
  if (configured == "-") return "";
  if (!configured.empty()) return configured;
#ifdef SKYGVINS_DEFAULT_WEB_ROOT
  std::error_code ec;
  if (std::filesystem::is_directory(SKYGVINS_DEFAULT_WEB_ROOT, ec)) return SKYGVINS_DEFAULT_WEB_ROOT;
#endif
  return "";
}

struct HttpApi::Impl {
  HttpDeps d;
  httplib::Server svr;
  RateLimiter limiter;
  int port = -1;
  std::atomic<bool> stopping{false};
  std::atomic<int> sse_clients{0};
  std::mutex stat_mu;
  std::map<int, int64_t> responses;  // status -> count
  std::mutex png_mu;
  std::map<std::string, std::pair<uint64_t, std::string>> png_cache;  // robot -> (view version, png)
  const SteadyClock::time_point started = SteadyClock::now();

  explicit Impl(HttpDeps deps)
      : d(std::move(deps)), limiter(d.config->http.rate_limit_rps, d.config->http.rate_limit_burst) {}

  bool Authorized(const httplib::Request& req) {
    if (req.has_header("Authorization")) return d.auth->CheckBearer(req.get_header_value("Authorization"));
    if (req.has_header("Cookie")) return d.auth->CheckCookie(req.get_header_value("Cookie"));
    return false;
  }

  std::shared_ptr<Robot> RobotOr404(const httplib::Request& req, httplib::Response& res) {
    const std::string id = req.matches.size() > 1 ? std::string(req.matches[1]) : "";
    if (!ValidRobotId(id)) {
      SendError(res, 400, "INVALID_ROBOT_ID", "robot id must be 1..64 characters of [A-Za-z0-9_.-]");
      return nullptr;
    }
    auto r = d.fleet->Find(id);
    if (!r) SendError(res, 404, "ROBOT_NOT_FOUND", "no robot '" + id + "' has published yet");
    return r;
  }

  api::ServiceHealth ServiceHealth() {
    api::ServiceHealth h;
    h.uptime_s = std::chrono::duration<double>(SteadyClock::now() - started).count();
    if (d.service_components) h.components = d.service_components();
    api::HealthComponent http;
    http.name = "http";
    http.message = "serving";
    http.values["sse_clients"] = sse_clients.load();
    http.values["port"] = port;
    h.components.push_back(http);
    for (const auto& c : h.components) h.level = api::Worst(h.level, c.level);
    for (const auto& r : d.fleet->All()) {
      auto v = r->View();
      h.robots.push_back(v->health);
      h.level = api::Worst(h.level, v->health.level);
    }
    return h;
  }

  std::string Metrics() {
    std::ostringstream m;
    m << "# HELP skygvins_up 1 while the server runs\n# TYPE skygvins_up gauge\nskygvins_up 1\n";
    m << "# HELP skygvins_uptime_seconds Seconds since start\n# TYPE skygvins_uptime_seconds gauge\n"
      << "skygvins_uptime_seconds " << std::chrono::duration<double>(SteadyClock::now() - started).count() << "\n";
    {
      std::lock_guard<std::mutex> lock(stat_mu);
      m << "# HELP skygvins_http_responses_total HTTP responses by status\n# TYPE skygvins_http_responses_total counter\n";
      for (const auto& [code, n] : responses) m << "skygvins_http_responses_total{code=\"" << code << "\"} " << n << "\n";
    }
    m << "# HELP skygvins_sse_clients Connected /v1/stream clients\n# TYPE skygvins_sse_clients gauge\nskygvins_sse_clients "
      << sse_clients.load() << "\n";
    const auto robots = d.fleet->All();
    m << "# HELP skygvins_robots Robots known to the server\n# TYPE skygvins_robots gauge\nskygvins_robots " << robots.size() << "\n";
    auto per_stream = [&](const char* name, const char* help, auto get) {
      m << "# HELP " << name << " " << help << "\n# TYPE " << name << " counter\n";
      for (const auto& r : robots) {
        for (int s = 0; s < dds::kNumStreams; ++s) {
          const auto& c = r->counters(static_cast<dds::Stream>(s));
          m << name << "{robot=\"" << Label(r->id()) << "\",stream=\"" << dds::StreamName(static_cast<dds::Stream>(s)) << "\"} "
            << get(c) << "\n";
        }
      }
    };
    per_stream("skygvins_samples_received_total", "Valid samples received per robot and stream",
               [](const StreamCounters& c) { return c.received.load(); });
    per_stream("skygvins_samples_accepted_total", "Samples the estimator took",
               [](const StreamCounters& c) { return c.accepted.load(); });
    per_stream("skygvins_samples_dropped_total", "Samples dropped by a full ingest queue (drop-newest)",
               [](const StreamCounters& c) { return c.dropped.load(); });
    per_stream("skygvins_samples_lost_total", "Gaps in writer sequence numbers (best-effort loss)",
               [](const StreamCounters& c) { return c.lost.load(); });
    m << "# HELP skygvins_samples_rejected_total Rejected samples per robot, sensor, stream and reason\n"
         "# TYPE skygvins_samples_rejected_total counter\n";
    for (const auto& r : robots) {
      for (const auto& [k, n] : r->Rejections()) {
        m << "skygvins_samples_rejected_total{robot=\"" << Label(r->id()) << "\",sensor=\"" << Label(k.sensor) << "\",stream=\""
          << k.stream << "\",reason=\"" << Label(k.reason) << "\"} " << n << "\n";
      }
    }
    for (const auto& [k, n] : d.fleet->OtherRejections()) {
      m << "skygvins_samples_rejected_total{robot=\"_other\",sensor=\"_other\",stream=\"" << k.first << "\",reason=\"" << k.second
        << "\"} " << n << "\n";
    }
    auto per_stream_gauge = [&](const char* name, const char* help, auto get) {
      m << "# HELP " << name << " " << help << "\n# TYPE " << name << " gauge\n";
      for (const auto& r : robots) {
        for (int s = 0; s < dds::kNumStreams; ++s) {
          const auto& c = r->counters(static_cast<dds::Stream>(s));
          if (c.received.load() == 0) continue;
          m << name << "{robot=\"" << Label(r->id()) << "\",stream=\"" << dds::StreamName(static_cast<dds::Stream>(s)) << "\"} "
            << get(c) << "\n";
        }
      }
    };
    per_stream_gauge("skygvins_stream_transit_max_seconds", "Longest publish (writer wall clock) to DDS reader delivery",
                     [](const StreamCounters& c) { return static_cast<double>(c.transit_max_ns.load()) * 1e-9; });
    per_stream_gauge("skygvins_stream_lag_max_seconds",
                     "Longest lag of a sample's stamp behind the robot's newest stamp when the worker took it",
                     [](const StreamCounters& c) { return static_cast<double>(c.lag_max_ns.load()) * 1e-9; });
    per_stream_gauge("skygvins_stream_feed_seconds_total", "Worker time in the estimator on this stream's samples",
                     [](const StreamCounters& c) { return static_cast<double>(c.feed_ns_total.load()) * 1e-9; });
    per_stream_gauge("skygvins_stream_feed_max_seconds", "Longest estimator call on one sample of this stream",
                     [](const StreamCounters& c) { return static_cast<double>(c.feed_max_ns.load()) * 1e-9; });
    m << "# HELP skygvins_worker_publish_seconds_total Worker time building snapshots for the API\n"
         "# TYPE skygvins_worker_publish_seconds_total counter\n";
    for (const auto& r : robots) {
      m << "skygvins_worker_publish_seconds_total{robot=\"" << Label(r->id()) << "\"} " << static_cast<double>(r->publish_ns_total()) * 1e-9
        << "\n";
    }
    m << "# HELP skygvins_queue_depth Ingest queue depth per robot\n# TYPE skygvins_queue_depth gauge\n";
    for (const auto& r : robots) m << "skygvins_queue_depth{robot=\"" << Label(r->id()) << "\"} " << r->queue_depth() << "\n";
    m << "# HELP skygvins_queue_high_water Highest ingest queue depth seen\n# TYPE skygvins_queue_high_water gauge\n";
    for (const auto& r : robots) m << "skygvins_queue_high_water{robot=\"" << Label(r->id()) << "\"} " << r->queue_high_water() << "\n";
    m << "# HELP skygvins_reorder_forced_total Samples released early by a full reorder buffer\n"
         "# TYPE skygvins_reorder_forced_total counter\n";
    for (const auto& r : robots) m << "skygvins_reorder_forced_total{robot=\"" << Label(r->id()) << "\"} " << r->reorder_forced() << "\n";
    m << "# HELP skygvins_solve_milliseconds CPU time of the latest solve\n# TYPE skygvins_solve_milliseconds gauge\n";
    for (const auto& r : robots) m << "skygvins_solve_milliseconds{robot=\"" << Label(r->id()) << "\"} " << r->last_solve_ms() << "\n";
    m << "# HELP skygvins_health_level Robot health: 0 OK, 1 WARN, 2 ERROR, 3 STALE\n# TYPE skygvins_health_level gauge\n";
    for (const auto& r : robots) m << "skygvins_health_level{robot=\"" << Label(r->id()) << "\"} " << static_cast<int>(r->View()->level) << "\n";
    m << "# HELP skygvins_pose_latency_seconds Publish (sensor sample written) to API-visible pose\n"
         "# TYPE skygvins_pose_latency_seconds summary\n";
    for (const auto& r : robots) {
      const auto lat = r->Latencies();
      for (double q : {0.5, 0.9, 0.99}) {
        m << "skygvins_pose_latency_seconds{robot=\"" << Label(r->id()) << "\",quantile=\"" << q << "\"} " << Quantile(lat, q) << "\n";
      }
      m << "skygvins_pose_latency_seconds_count{robot=\"" << Label(r->id()) << "\"} " << lat.size() << "\n";
    }
    // The same latency by stage (see PoseTrace): median per stage, and the mean per stage over the
    // slowest 1 % of poses (what the p99 is made of).
    m << "# HELP skygvins_pose_latency_stage_seconds Median of each stage of publish -> API-visible pose\n"
         "# TYPE skygvins_pose_latency_stage_seconds gauge\n";
    std::ostringstream slow;
    slow << "# HELP skygvins_pose_latency_slowest_stage_seconds Mean of each stage over the slowest 1 % of poses\n"
            "# TYPE skygvins_pose_latency_slowest_stage_seconds gauge\n";
    for (const auto& r : robots) {
      const auto traces = r->Traces();
      if (traces.empty()) continue;
      std::vector<double> total;
      for (const auto& t : traces) total.push_back(t.total);
      const double p99 = Quantile(total, 0.99);
      const std::pair<const char*, double PoseTrace::*> stages[] = {
          {"transit", &PoseTrace::transit}, {"queue", &PoseTrace::queue}, {"reorder", &PoseTrace::reorder},
          {"feed", &PoseTrace::feed},       {"visible", &PoseTrace::visible}};
      for (const auto& [name, field] : stages) {
        std::vector<double> v;
        double sum = 0;
        int n = 0;
        for (const auto& t : traces) {
          v.push_back(t.*field);
          if (t.total >= p99) {
            sum += t.*field;
            ++n;
          }
        }
        m << "skygvins_pose_latency_stage_seconds{robot=\"" << Label(r->id()) << "\",stage=\"" << name << "\"} " << Quantile(v, 0.5)
          << "\n";
        slow << "skygvins_pose_latency_slowest_stage_seconds{robot=\"" << Label(r->id()) << "\",stage=\"" << name << "\"} "
             << (n > 0 ? sum / n : 0.0) << "\n";
      }
    }
    m << slow.str();
    if (d.extra_metrics) m << d.extra_metrics();
    return m.str();
  }

  void Routes() {
    const auto& hc = d.config->http;
    svr.Get("/livez", [](const httplib::Request&, httplib::Response& res) { res.set_content("{\"status\":\"alive\"}", kJson); });
    svr.Get("/readyz", [this](const httplib::Request&, httplib::Response& res) {
      if (stopping.load() || (d.ready && !d.ready())) return SendError(res, 503, "NOT_READY", "not ready");
      res.set_content("{\"status\":\"ready\"}", kJson);
    });
    svr.Get("/metrics", [this](const httplib::Request&, httplib::Response& res) {
      res.set_content(Metrics(), "text/plain; version=0.0.4; charset=utf-8");
    });
    svr.Get("/v1/robots", [this](const httplib::Request&, httplib::Response& res) {
      std::vector<api::RobotSummary> list;
      for (const auto& r : d.fleet->All()) {
        auto v = r->View();
        list.push_back(api::RobotSummary{r->id(), v->state, v->level, v->t_ns, v->last_seen_s});
      }
      res.set_content(api::ToJson(list), kJson);
    });
    svr.Get("/v1/health", [this](const httplib::Request&, httplib::Response& res) {
      res.set_content(api::ToJson(ServiceHealth()), kJson);
    });
    svr.Get(R"(/v1/robots/([^/]+)/pose)", [this](const httplib::Request& req, httplib::Response& res) {
      if (auto r = RobotOr404(req, res)) {
        auto v = r->View();
        if (!v->has_pose) {
          api::Pose p;
          p.robot_id = r->id();
          p.state = v->state;
          res.set_content(api::ToJson(p), kJson);
          return;
        }
        res.set_content(v->PoseJson(SteadyClock::now()), kJson);
      }
    });
    svr.Get(R"(/v1/robots/([^/]+)/satellites)", [this](const httplib::Request& req, httplib::Response& res) {
      if (auto r = RobotOr404(req, res)) res.set_content(r->View()->satellites_json, kJson);
    });
    // Ground truth of replayed datasets, for display next to the estimate; ?since_ns= for increments.
    svr.Get(R"(/v1/robots/([^/]+)/groundtruth)", [this](const httplib::Request& req, httplib::Response& res) {
      int64_t since = 0;
      for (const auto& [k, v] : req.params) {
        if (k != "since_ns") return SendError(res, 400, "BAD_REQUEST", "unknown query parameter '" + k.substr(0, 64) + "'");
        if (v.empty() || v.size() > 19 || v.find_first_not_of("0123456789") != std::string::npos) {
          return SendError(res, 400, "BAD_REQUEST", "since_ns: expected a non-negative integer (ns), got '" + v.substr(0, 32) + "'");
        }
        since = std::stoll(v);
      }
      auto r = RobotOr404(req, res);
      if (!r) return;
      api::GroundTruth g;
      g.robot_id = r->id();
      if (!r->Truth(since, &g.points)) {
        return SendError(res, 404, "NO_GROUND_TRUTH", "robot '" + r->id() + "' has published no ground truth (only replayed datasets do)");
      }
      res.set_content(api::ToJson(g), kJson);
    });
    svr.Get(R"(/v1/robots/([^/]+)/health)", [this](const httplib::Request& req, httplib::Response& res) {
      if (auto r = RobotOr404(req, res)) res.set_content(r->View()->health_json, kJson);
    });
    svr.Get(R"(/v1/robots/([^/]+)/sky\.png)", [this](const httplib::Request& req, httplib::Response& res) {
      auto r = RobotOr404(req, res);
      if (!r) return;
      auto v = r->View();
      if (!v->sky) return SendError(res, 404, "NO_SKY_IMAGE", "robot '" + r->id() + "' has not sent a sky image yet");
      {
        std::lock_guard<std::mutex> lock(png_mu);
        auto it = png_cache.find(r->id());
        if (it != png_cache.end() && it->second.first == v->version) {
          res.set_content(it->second.second, "image/png");
          return;
        }
      }
      std::string png, error;
      if (!RenderSkyPng(*v->sky, v->satellites, &png, &error)) return SendError(res, 404, "NO_SKY_IMAGE", error);
      {
        std::lock_guard<std::mutex> lock(png_mu);
        png_cache[r->id()] = {v->version, png};
      }
      res.set_content(png, "image/png");
    });
    // Browser session: exchanges the token for an HttpOnly cookie (EventSource cannot send headers).
    svr.Post("/v1/session", [this](const httplib::Request& req, httplib::Response& res) {
      const std::string ct = req.get_header_value("Content-Type");
      if (ct.rfind("application/json", 0) != 0) {
        return SendError(res, 415, "UNSUPPORTED_MEDIA_TYPE", "POST /v1/session needs Content-Type: application/json");
      }
      json body = json::parse(req.body, nullptr, false);
      if (body.is_discarded() || !body.is_object() || !body.contains("token") || !body["token"].is_string()) {
        return SendError(res, 400, "BAD_REQUEST", "body must be {\"token\": \"...\"}");
      }
      if (!d.auth->CheckToken(body["token"].get<std::string>())) {
        res.set_header("WWW-Authenticate", "Bearer realm=\"skygvins\"");
        return SendError(res, 401, "UNAUTHORIZED", "invalid token");
      }
      const std::string id = d.auth->NewSession();
      res.set_header("Set-Cookie", std::string(kSessionCookie) + "=" + id + "; Path=/; HttpOnly; SameSite=Strict; Max-Age=" +
                                       std::to_string(static_cast<int64_t>(d.auth->ttl_s())));
      res.set_content("{\"expires_in_s\":" + std::to_string(static_cast<int64_t>(d.auth->ttl_s())) + "}", kJson);
    });
    svr.Delete("/v1/session", [this](const httplib::Request& req, httplib::Response& res) {
      d.auth->EndSession(req.get_header_value("Cookie"));
      res.set_header("Set-Cookie", std::string(kSessionCookie) + "=; Path=/; HttpOnly; SameSite=Strict; Max-Age=0");
      res.set_content("{}", kJson);
    });
    svr.Get("/v1/stream", [this, &hc](const httplib::Request& req, httplib::Response& res) {
      std::string robot;
      if (req.has_param("robot")) {
        robot = req.get_param_value("robot");
        if (!ValidRobotId(robot)) return SendError(res, 400, "INVALID_ROBOT_ID", "robot must be 1..64 characters of [A-Za-z0-9_.-]");
      }
      for (const auto& [k, v] : req.params) {
        if (k != "robot" && k != "events") return SendError(res, 400, "BAD_REQUEST", "unknown query parameter '" + k.substr(0, 64) + "'");
      }
      // Which event kinds: pose and health by default; satellites (one per GNSS epoch) on request.
      auto kinds = std::make_shared<std::vector<std::string>>(std::vector<std::string>{"pose", "health"});
      if (req.has_param("events")) {
        kinds->clear();
        std::stringstream list(req.get_param_value("events"));
        for (std::string k; std::getline(list, k, ',');) {
          if (k != "pose" && k != "health" && k != "satellites") {
            return SendError(res, 400, "BAD_REQUEST", "events: unknown event '" + k.substr(0, 32) + "' (pose, health, satellites)");
          }
          kinds->push_back(k);
        }
        if (kinds->empty()) return SendError(res, 400, "BAD_REQUEST", "events: empty list (pose, health, satellites)");
      }
      if (sse_clients.fetch_add(1) >= hc.max_sse_clients) {
        sse_clients--;
        res.set_header("Retry-After", "5");
        return SendError(res, 429, "TOO_MANY_STREAMS", "http.max_sse_clients streams are already open");
      }
      auto cursor = std::make_shared<uint64_t>(d.hub->head());
      auto first = std::make_shared<bool>(true);
      const auto heartbeat = std::chrono::milliseconds(static_cast<int64_t>(hc.sse_heartbeat_s * 1000));
      res.set_header("X-Accel-Buffering", "no");
      res.set_chunked_content_provider(
          "text/event-stream",
          [this, cursor, first, robot, kinds, heartbeat](size_t, httplib::DataSink& sink) {
            if (stopping.load() || d.hub->closed()) {
              sink.done();
              return true;
            }
            std::string out;
            if (*first) {
              out = "retry: 2000\n\n";
              *first = false;
            }
            std::vector<HubEvent> events;
            uint64_t missed = 0;
            d.hub->Wait(cursor.get(), &events, &missed, heartbeat);
            if (missed > 0) out += ": missed " + std::to_string(missed) + " events\n\n";
            for (const auto& e : events) {
              if (!robot.empty() && e.robot_id != robot) continue;
              if (std::find(kinds->begin(), kinds->end(), e.event) == kinds->end()) continue;
              out += "id: " + std::to_string(e.seq) + "\nevent: " + e.event + "\ndata: " + e.data + "\n\n";
            }
            if (out.empty()) out = ": ping\n\n";
            if (!sink.is_writable()) return false;
            return sink.write(out.data(), out.size());
          },
          [this](bool) { sse_clients--; });
    });
  }

  void Middleware() {
    const auto& hc = d.config->http;
    svr.set_pre_routing_handler([this, &hc](const httplib::Request& req, httplib::Response& res) {
      if (req.target.size() > static_cast<size_t>(hc.max_uri_bytes)) {
        SendError(res, 414, "URI_TOO_LONG", "request target longer than http.max_uri_bytes");
        return httplib::Server::HandlerResponse::Handled;
      }
      const RouteMatch m = MatchRoute(req.path, req.method);
      if (!m.probe) {
        int retry = 1;
        if (!limiter.Allow(req.remote_addr, &retry)) {
          res.set_header("Retry-After", std::to_string(retry));
          SendError(res, 429, "RATE_LIMITED", "too many requests; retry after " + std::to_string(retry) + " s");
          return httplib::Server::HandlerResponse::Handled;
        }
      }
      if (!m.api) return httplib::Server::HandlerResponse::Unhandled;  // static files
      const bool head = req.method == "HEAD";
      if (m.allow.find(head ? "GET" : req.method) == std::string::npos) {
        res.set_header("Allow", m.allow);
        SendError(res, 405, "METHOD_NOT_ALLOWED", req.method.substr(0, 16) + " not allowed here; allowed: " + m.allow);
        return httplib::Server::HandlerResponse::Handled;
      }
      if (!m.probe && !m.public_route && !Authorized(req)) {
        res.set_header("WWW-Authenticate", "Bearer realm=\"skygvins\"");
        SendError(res, 401, "UNAUTHORIZED", "missing or invalid bearer token");
        return httplib::Server::HandlerResponse::Handled;
      }
      return httplib::Server::HandlerResponse::Unhandled;
    });
    svr.set_error_handler([](const httplib::Request&, httplib::Response& res) {
      if (res.body.empty() || res.get_header_value("Content-Type") != kJson) {
        const std::string code = CodeForStatus(res.status);
        const std::string msg = code == "NOT_FOUND" ? "no such resource" : "request failed with HTTP " + std::to_string(res.status);
        res.set_content(api::ErrorJson(code, msg), kJson);
      }
    });
    svr.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
      SendError(res, 500, "INTERNAL", "internal error");  // no internals in the answer
    });
    svr.set_post_routing_handler([this](const httplib::Request&, httplib::Response& res) {
      std::lock_guard<std::mutex> lock(stat_mu);
      responses[res.status]++;
    });
    // Every response: no caching, no sniffing, no framing, no referrer; a strict CSP for the dashboard.
    svr.set_default_headers({{"Cache-Control", "no-store"},
                             {"X-Content-Type-Options", "nosniff"},
                             {"X-Frame-Options", "DENY"},
                             {"Referrer-Policy", "no-referrer"},
                             {"Cross-Origin-Resource-Policy", "same-origin"},
                             {"Content-Security-Policy", "default-src 'self'; img-src 'self' data:; frame-ancestors 'none'"}});
  }
};

HttpApi::HttpApi(HttpDeps deps) : impl_(std::make_unique<Impl>(std::move(deps))) {
  auto& im = *impl_;
  const auto& hc = im.d.config->http;
  const int threads = hc.threads;
  im.svr.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<size_t>(threads)); };
  im.svr.set_tcp_nodelay(true);
  im.svr.set_payload_max_length(static_cast<size_t>(hc.max_body_bytes));
  auto us = [](double s) { return static_cast<time_t>(std::llround(s * 1e6)); };
  im.svr.set_read_timeout(us(hc.read_timeout_s) / 1000000, us(hc.read_timeout_s) % 1000000);
  im.svr.set_write_timeout(us(hc.write_timeout_s) / 1000000, us(hc.write_timeout_s) % 1000000);
  im.svr.set_keep_alive_timeout(std::max<time_t>(1, static_cast<time_t>(std::lround(hc.keep_alive_timeout_s))));
  im.svr.set_keep_alive_max_count(static_cast<size_t>(hc.keep_alive_max_requests));
  im.Middleware();
  im.Routes();
  const std::string root = ResolveWebRoot(hc.web_root);
  if (!root.empty()) im.svr.set_mount_point("/", root);
}

HttpApi::~HttpApi() { Stop(); }

bool HttpApi::Bind(std::string* error) {
  auto& im = *impl_;
  const auto& hc = im.d.config->http;
  if (hc.port == 0) {
    im.port = im.svr.bind_to_any_port(hc.host);
  } else {
    im.port = im.svr.bind_to_port(hc.host, hc.port) ? hc.port : -1;
  }
  if (im.port <= 0) {
    *error = "http: cannot listen on " + hc.host + ":" + std::to_string(hc.port);
    return false;
  }
  return true;
}

int HttpApi::port() const { return impl_->port; }

void HttpApi::Serve() { impl_->svr.listen_after_bind(); }

void HttpApi::Stop() {
  if (!impl_ || impl_->stopping.exchange(true)) return;
  impl_->d.hub->Close();
  impl_->svr.stop();
}

}  // namespace skygvins::server
