#include "client_sdk/client.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <random>

#include <httplib.h>

#include "client_sdk/api_json.h"

namespace skygvins::api {

namespace {

bool ValidUrl(const std::string& url) { return url.rfind("http://", 0) == 0 && url.size() > 7; }

std::unique_ptr<httplib::Client> MakeHttp(const ClientOptions& o) {
  auto c = std::make_unique<httplib::Client>(o.server_url);
  const auto ct = o.connect_timeout.count();
  const auto rt = o.read_timeout.count();
  c->set_connection_timeout(ct / 1000, (ct % 1000) * 1000);
  c->set_read_timeout(rt / 1000, (rt % 1000) * 1000);
  c->set_write_timeout(rt / 1000, (rt % 1000) * 1000);
  c->set_keep_alive(false);
  return c;
}

httplib::Headers AuthHeaders(const ClientOptions& o) {
  httplib::Headers h{{"Accept", "application/json"}};
  if (!o.token.empty()) h.emplace("Authorization", "Bearer " + o.token);
  return h;
}

Error FromHttplib(httplib::Error e) {
  if (e == httplib::Error::Read || e == httplib::Error::ConnectionTimeout) {
    return Error{ErrorKind::kTimeout, 0, "", "no complete answer: " + httplib::to_string(e)};
  }
  return Error{ErrorKind::kNetwork, 0, "", httplib::to_string(e)};
}

bool Retryable(const Error& e) {
  if (e.kind == ErrorKind::kNetwork || e.kind == ErrorKind::kTimeout) return true;
  return e.kind == ErrorKind::kHttp && (e.http_status == 429 || e.http_status >= 500);
}

// Full jitter (AWS architecture blog "Exponential Backoff And Jitter"): uniform in [0, min(cap, base*2^n)].
std::chrono::milliseconds Backoff(const ClientOptions& o, int attempt) {
  thread_local std::mt19937_64 rng{std::random_device{}()};
  const double cap = static_cast<double>(o.backoff_max.count());
  const double ceil = std::min(cap, static_cast<double>(o.backoff_initial.count()) * std::pow(2.0, attempt));
  std::uniform_real_distribution<double> d(0.0, std::max(1.0, ceil));
  return std::chrono::milliseconds(static_cast<int64_t>(d(rng)));
}

std::string EncodePath(const std::string& id) {
  std::string out;
  for (unsigned char c : id) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.') {
      out += static_cast<char>(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof(buf), "%%%02X", c);
      out += buf;
    }
  }
  return out;
}

}  // namespace

Client::Client(ClientOptions options) : options_(std::move(options)) {
  if (options_.max_attempts < 1) options_.max_attempts = 1;
}
Client::~Client() = default;

Result<std::string> Client::get(const std::string& path) const {
  if (!ValidUrl(options_.server_url)) {
    return Error{ErrorKind::kInvalidArgument, 0, "", "server_url must be http://host:port, got '" + options_.server_url + "'"};
  }
  Error last{ErrorKind::kNetwork, 0, "", "no attempt made"};
  for (int attempt = 0; attempt < options_.max_attempts; ++attempt) {
    if (attempt > 0) {
      auto wait = Backoff(options_, attempt - 1);
      std::this_thread::sleep_for(wait);
    }
    auto http = MakeHttp(options_);
    auto res = http->Get(path, AuthHeaders(options_));
    if (!res) {
      last = FromHttplib(res.error());
    } else if (res->status >= 200 && res->status < 300) {
      return res->body;
    } else {
      last = Error{ErrorKind::kHttp, res->status, "", "HTTP " + std::to_string(res->status)};
      std::string code, message;
      if (ParseErrorBody(res->body, &code, &message)) {
        last.code = code;
        last.message = message;
      }
      if (res->status == 429 && res->has_header("Retry-After")) {
        const long s = std::strtol(res->get_header_value("Retry-After").c_str(), nullptr, 10);
        if (s > 0 && attempt + 1 < options_.max_attempts) {
          std::this_thread::sleep_for(std::min<std::chrono::milliseconds>(std::chrono::seconds(s), options_.backoff_max));
        }
      }
    }
    if (!Retryable(last)) break;
  }
  return last;
}

namespace {
template <class T, class F>
Result<T> GetAndParse(const Client& c, const std::string& path, F&& parse) {
  Result<std::string> body = c.get(path);
  if (!body.ok()) return body.error();
  return parse(body.value());
}
}  // namespace

Result<std::vector<RobotSummary>> Client::robots() const {
  return GetAndParse<std::vector<RobotSummary>>(*this, "/v1/robots", ParseRobots);
}

Result<Pose> Client::pose(const std::string& id) const {
  if (id.empty()) return Error{ErrorKind::kInvalidArgument, 0, "", "robot id is empty"};
  return GetAndParse<Pose>(*this, "/v1/robots/" + EncodePath(id) + "/pose", ParsePose);
}

Result<SatelliteList> Client::satellites(const std::string& id) const {
  if (id.empty()) return Error{ErrorKind::kInvalidArgument, 0, "", "robot id is empty"};
  return GetAndParse<SatelliteList>(*this, "/v1/robots/" + EncodePath(id) + "/satellites", ParseSatellites);
}

Result<GroundTruth> Client::groundtruth(const std::string& id) const {
  if (id.empty()) return Error{ErrorKind::kInvalidArgument, 0, "", "robot id is empty"};
  return GetAndParse<GroundTruth>(*this, "/v1/robots/" + EncodePath(id) + "/groundtruth", ParseGroundTruth);
}

Result<RobotHealth> Client::health(const std::string& id) const {
  if (id.empty()) return Error{ErrorKind::kInvalidArgument, 0, "", "robot id is empty"};
  return GetAndParse<RobotHealth>(*this, "/v1/robots/" + EncodePath(id) + "/health", ParseRobotHealth);
}

Result<ServiceHealth> Client::health() const {
  return GetAndParse<ServiceHealth>(*this, "/v1/health", ParseServiceHealth);
}

std::unique_ptr<Subscription> Client::subscribe(EventFn on_event, ErrorFn on_error, const std::string& robot_id) const {
  std::unique_ptr<Subscription> sub(new Subscription());
  Subscription* s = sub.get();
  ClientOptions o = options_;
  const std::string path = robot_id.empty() ? "/v1/stream" : "/v1/stream?robot=" + EncodePath(robot_id);
  sub->thread_ = std::thread([s, o, path, on_event, on_error]() {
    int attempt = 0;
    while (!s->stop_.load()) {
      auto http = MakeHttp(o);
      // The server sends a comment line at least every second, so a silent stream is a dead one.
      http->set_read_timeout(std::max<int64_t>(2, o.read_timeout.count() / 1000), 0);
      std::string buf, event = "message", data;
      httplib::Headers h = AuthHeaders(o);
      h.emplace("Accept", "text/event-stream");
      auto res = http->Get(
          path, h,
          [&](const httplib::Response& r) {
            if (r.status != 200) return false;
            s->connected_ = true;
            attempt = 0;
            return !s->stop_.load();
          },
          [&](const char* d, size_t n) {
            buf.append(d, n);
            if (buf.size() > (4u << 20)) return false;  // a line this long is not our protocol
            size_t pos;
            while ((pos = buf.find('\n')) != std::string::npos) {
              std::string line = buf.substr(0, pos);
              buf.erase(0, pos + 1);
              if (!line.empty() && line.back() == '\r') line.pop_back();
              if (line.empty()) {
                if (!data.empty()) {
                  auto ev = ParseStreamEvent(event, data);
                  if (ev.ok()) {
                    s->events_++;
                    if (on_event) on_event(ev.value());
                  } else if (on_error) {
                    on_error(ev.error());
                  }
                }
                event = "message";
                data.clear();
              } else if (line.rfind("event:", 0) == 0) {
                event = line.substr(line.size() > 6 && line[6] == ' ' ? 7 : 6);
              } else if (line.rfind("data:", 0) == 0) {
                data += line.substr(line.size() > 5 && line[5] == ' ' ? 6 : 5);
              }
            }
            return !s->stop_.load();
          });
      s->connected_ = false;
      if (s->stop_.load()) break;
      if (on_error) {
        if (!res && res.error() != httplib::Error::Canceled) {
          on_error(FromHttplib(res.error()));
        } else if (res && res->status != 200) {
          Error e{ErrorKind::kHttp, res->status, "", "stream refused"};
          std::string code, msg;
          if (ParseErrorBody(res->body, &code, &msg)) e.code = code, e.message = msg;
          on_error(e);
        }
      }
      // Reconnect with backoff, waking up early when stopped.
      auto wait = Backoff(o, attempt++);
      auto until = std::chrono::steady_clock::now() + wait;
      while (!s->stop_.load() && std::chrono::steady_clock::now() < until) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
  });
  return sub;
}

Subscription::~Subscription() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

}  // namespace skygvins::api
