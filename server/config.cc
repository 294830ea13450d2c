#include "server/config.h"

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "server/validate.h"

namespace skygvins::server {

namespace {

struct Bad {
  std::string message;
};

using Setter = std::function<void(const YAML::Node&, const std::string& key)>;

std::string Scalar(const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) throw Bad{key + ": expected a scalar"};
  return n.Scalar();
}

template <class T>
T As(const YAML::Node& n, const std::string& key, const char* what) {
  if (!n.IsScalar()) throw Bad{key + ": expected " + what};
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw Bad{key + ": expected " + what + ", got '" + n.Scalar() + "'"};
  }
}

Setter Int(int* v) { return [v](const YAML::Node& n, const std::string& k) { *v = As<int>(n, k, "an integer"); }; }
Setter Int64(int64_t* v) { return [v](const YAML::Node& n, const std::string& k) { *v = As<int64_t>(n, k, "an integer"); }; }
Setter Dbl(double* v) {
  return [v](const YAML::Node& n, const std::string& k) {
    *v = As<double>(n, k, "a number");
    if (!std::isfinite(*v)) throw Bad{k + ": must be finite"};
  };
}
Setter Bool(bool* v) {
  return [v](const YAML::Node& n, const std::string& k) {
    const std::string s = Scalar(n, k);
    if (s == "true") *v = true;
    else if (s == "false") *v = false;
    else throw Bad{k + ": expected true or false, got '" + s + "'"};
  };
}
Setter Str(std::string* v) { return [v](const YAML::Node& n, const std::string& k) { *v = Scalar(n, k); }; }
Setter StrList(std::vector<std::string>* v) {
  return [v](const YAML::Node& n, const std::string& k) {
    if (!n.IsSequence()) throw Bad{k + ": expected a list"};
    v->clear();
    for (size_t i = 0; i < n.size(); ++i) v->push_back(Scalar(n[i], k + "[" + std::to_string(i) + "]"));
  };
}

void Section(const YAML::Node& node, const std::string& prefix, const std::map<std::string, Setter>& keys) {
  if (!node.IsMap()) throw Bad{prefix + ": expected a mapping"};
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string name = it->first.as<std::string>();
    const std::string key = prefix.empty() ? name : prefix + "." + name;
    auto k = keys.find(name);
    if (k == keys.end()) {
      std::string known;
      for (const auto& [kn, unused] : keys) known += (known.empty() ? "" : ", ") + kn;
      throw Bad{key + ": unknown key (known: " + known + ")"};
    }
    k->second(it->second, key);
  }
}

std::string Range(const std::string& key, double v, double lo, double hi) {
  if (v < lo || v > hi) {
    std::ostringstream s;
    s << key << ": must be in " << lo << ".." << hi << ", got " << v;
    return s.str();
  }
  return "";
}

}  // namespace

std::string ValidateConfig(const ServerConfig& c) {
  std::string e;
  auto chk = [&e](std::string s) {
    if (e.empty() && !s.empty()) e = std::move(s);
  };
  chk(c.http.host.empty() ? "http.host: must not be empty" : "");
  chk(Range("http.port", c.http.port, 0, 65535));
  chk(Range("http.threads", c.http.threads, 2, 256));
  chk(Range("http.max_sse_clients", c.http.max_sse_clients, 0, 1024));
  if (e.empty() && c.http.max_sse_clients >= c.http.threads) {
    e = "http.max_sse_clients: must be below http.threads (" + std::to_string(c.http.threads) +
        ") so streams cannot starve requests";
  }
  chk(Range("http.max_body_bytes", static_cast<double>(c.http.max_body_bytes), 0, 64 << 20));
  chk(Range("http.max_uri_bytes", c.http.max_uri_bytes, 64, 65536));
  chk(Range("http.read_timeout_s", c.http.read_timeout_s, 0.1, 300));
  chk(Range("http.write_timeout_s", c.http.write_timeout_s, 0.1, 300));
  chk(Range("http.keep_alive_timeout_s", c.http.keep_alive_timeout_s, 0.1, 300));
  chk(Range("http.keep_alive_max_requests", c.http.keep_alive_max_requests, 1, 1000000));
  chk(Range("http.rate_limit_rps", c.http.rate_limit_rps, 0.1, 1e7));
  chk(Range("http.rate_limit_burst", c.http.rate_limit_burst, 1, 1e7));
  chk(Range("http.sse_heartbeat_s", c.http.sse_heartbeat_s, 0.1, 60));
  chk(Range("auth.session_ttl_s", c.auth.session_ttl_s, 1, 86400 * 7));
  chk(Range("auth.min_token_length", c.auth.min_token_length, 8, 4096));
  if (e.empty() && c.auth.token_file.empty() && c.auth.token_env.empty()) {
    e = "auth: set auth.token_file or auth.token_env (the API always requires a token)";
  }
  if (e.empty()) e = dds::ValidateBusOptions(c.dds);
  chk(Range("robots.max_robots", c.robots.max_robots, 1, 10000));
  for (size_t i = 0; i < c.robots.allowed.size() && e.empty(); ++i) {
    if (!ValidRobotId(c.robots.allowed[i])) {
      e = "robots.allowed[" + std::to_string(i) + "]: '" + c.robots.allowed[i] + "' is not a valid robot id ([A-Za-z0-9_.-]{1,64})";
    }
  }
  chk(Range("robots.stale_after_s", c.robots.stale_after_s, 0.05, 3600));
  chk(Range("ingest.queue_capacity", c.ingest.queue_capacity, 16, 1 << 20));
  chk(Range("ingest.image_queue_capacity", c.ingest.image_queue_capacity, 1, 1024));
  if (e.empty() && c.ingest.image_queue_capacity > c.ingest.queue_capacity) {
    e = "ingest.image_queue_capacity: must not exceed ingest.queue_capacity";
  }
  chk(Range("ingest.reorder_window_s", c.ingest.reorder_window_s, 0, 10));
  chk(Range("ingest.reorder_capacity", c.ingest.reorder_capacity, 1, 1 << 20));
  chk(Range("ingest.max_future_s", c.ingest.max_future_s, 1, 86400 * 365.0));
  if (e.empty() && c.estimator.mode != "vio" && c.estimator.mode != "gvins" && c.estimator.mode != "skygvins") {
    e = "estimator.mode: must be vio, gvins or skygvins, got '" + c.estimator.mode + "'";
  }
  chk(Range("estimator.snapshot_interval_s", c.estimator.snapshot_interval_s, 0.001, 10));
  if (e.empty() && c.log_level != "debug" && c.log_level != "info" && c.log_level != "warn" && c.log_level != "error") {
    e = "log_level: must be debug, info, warn or error, got '" + c.log_level + "'";
  }
  return e;
}

std::string ParseConfig(const std::string& yaml_text, const std::string& source, ServerConfig* out) {
  ServerConfig c;
  try {
    YAML::Node root = YAML::Load(yaml_text);
    if (root.IsNull()) {
      // An empty file means "all defaults".
    } else {
      std::string transport = dds::TransportName(c.dds.transport);
      Section(root, "",
              {{"http",
                [&](const YAML::Node& n, const std::string& k) {
                  Section(n, k,
                          {{"host", Str(&c.http.host)},
                           {"port", Int(&c.http.port)},
                           {"threads", Int(&c.http.threads)},
                           {"max_sse_clients", Int(&c.http.max_sse_clients)},
                           {"max_body_bytes", Int64(&c.http.max_body_bytes)},
                           {"max_uri_bytes", Int(&c.http.max_uri_bytes)},
                           {"read_timeout_s", Dbl(&c.http.read_timeout_s)},
                           {"write_timeout_s", Dbl(&c.http.write_timeout_s)},
                           {"keep_alive_timeout_s", Dbl(&c.http.keep_alive_timeout_s)},
                           {"keep_alive_max_requests", Int(&c.http.keep_alive_max_requests)},
                           {"rate_limit_rps", Dbl(&c.http.rate_limit_rps)},
                           {"rate_limit_burst", Dbl(&c.http.rate_limit_burst)},
                           {"sse_heartbeat_s", Dbl(&c.http.sse_heartbeat_s)},
                           {"web_root", Str(&c.http.web_root)}});
                }},
               {"auth",
                [&](const YAML::Node& n, const std::string& k) {
                  Section(n, k,
                          {{"token_file", Str(&c.auth.token_file)},
                           {"token_env", Str(&c.auth.token_env)},
                           {"session_ttl_s", Dbl(&c.auth.session_ttl_s)},
                           {"min_token_length", Int(&c.auth.min_token_length)}});
                }},
               {"dds",
                [&](const YAML::Node& n, const std::string& k) {
                  Section(n, k,
                          {{"domain_id", Int(&c.dds.domain_id)},
                           {"transport", Str(&transport)},
                           {"interfaces", StrList(&c.dds.interfaces)},
                           {"qos_file", Str(&c.dds.qos_file)},
                           {"participant_name", Str(&c.dds.participant_name)}});
                }},
               {"robots",
                [&](const YAML::Node& n, const std::string& k) {
                  Section(n, k,
                          {{"max_robots", Int(&c.robots.max_robots)},
                           {"allowed", StrList(&c.robots.allowed)},
                           {"stale_after_s", Dbl(&c.robots.stale_after_s)}});
                }},
               {"ingest",
                [&](const YAML::Node& n, const std::string& k) {
                  Section(n, k,
                          {{"queue_capacity", Int(&c.ingest.queue_capacity)},
                           {"image_queue_capacity", Int(&c.ingest.image_queue_capacity)},
                           {"reorder_window_s", Dbl(&c.ingest.reorder_window_s)},
                           {"reorder_capacity", Int(&c.ingest.reorder_capacity)},
                           {"watermark", Bool(&c.ingest.watermark)},
                           {"max_future_s", Dbl(&c.ingest.max_future_s)}});
                }},
               {"estimator",
                [&](const YAML::Node& n, const std::string& k) {
                  Section(n, k,
                          {{"mode", Str(&c.estimator.mode)},
                           {"snapshot_interval_s", Dbl(&c.estimator.snapshot_interval_s)},
                           {"rig_file", Str(&c.estimator.rig_file)}});
                }},
               {"log_level", Str(&c.log_level)}});
      auto t = dds::ParseTransport(transport);
      if (!t) throw Bad{"dds.transport: must be shm, udp or shm+udp, got '" + transport + "'"};
      c.dds.transport = *t;
    }
  } catch (const Bad& b) {
    return source + ": " + b.message;
  } catch (const YAML::Exception& ex) {
    return source + ":" + std::to_string(ex.mark.line + 1) + ": YAML syntax error: " + ex.msg;
  }
  if (std::string e = ValidateConfig(c); !e.empty()) return source + ": " + e;
  *out = c;
  return "";
}

std::string LoadConfigFile(const std::string& path, ServerConfig* out) {
  std::ifstream f(path);
  if (!f) return path + ": cannot open configuration file";
  std::stringstream ss;
  ss << f.rdbuf();
  return ParseConfig(ss.str(), path, out);
}

}  // namespace skygvins::server
