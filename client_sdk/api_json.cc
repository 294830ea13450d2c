#include "client_sdk/api_json.h"

#include <cmath>

#include <nlohmann/json.hpp>

namespace skygvins::api {

using nlohmann::json;

const char* ErrorKindName(ErrorKind k) {
  switch (k) {
    case ErrorKind::kNetwork: return "NETWORK";
    case ErrorKind::kTimeout: return "TIMEOUT";
    case ErrorKind::kHttp: return "HTTP";
    case ErrorKind::kParse: return "PARSE";
    case ErrorKind::kInvalidArgument: return "INVALID_ARGUMENT";
  }
  return "?";
}

std::string Error::ToString() const {
  std::string s = ErrorKindName(kind);
  if (http_status != 0) s += " " + std::to_string(http_status);
  if (!code.empty()) s += " " + code;
  if (!message.empty()) s += ": " + message;
  return s;
}

const char* LevelName(Level l) {
  switch (l) {
    case Level::kOk: return "OK";
    case Level::kWarn: return "WARN";
    case Level::kError: return "ERROR";
    case Level::kStale: return "STALE";
  }
  return "?";
}

std::optional<Level> ParseLevel(const std::string& s) {
  if (s == "OK") return Level::kOk;
  if (s == "WARN") return Level::kWarn;
  if (s == "ERROR") return Level::kError;
  if (s == "STALE") return Level::kStale;
  return std::nullopt;
}

Level Worst(Level a, Level b) { return static_cast<int>(a) >= static_cast<int>(b) ? a : b; }

// ---- encoding ---------------------------------------------------------------------------------
namespace {
// JSON has no NaN/Inf: non-finite numbers are encoded as null (the schema marks them nullable).
json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
template <size_t N>
json Arr(const std::array<double, N>& a) {
  json j = json::array();
  for (double v : a) j.push_back(Num(v));
  return j;
}
}  // namespace

void to_json(json& j, const HealthComponent& v) {
  json vals = json::object();
  for (const auto& [k, x] : v.values) vals[k] = Num(x);
  j = json{{"name", v.name}, {"level", LevelName(v.level)}, {"message", v.message}, {"values", vals}};
}

void to_json(json& j, const RobotHealth& v) {
  j = json{{"robot_id", v.robot_id}, {"level", LevelName(v.level)}, {"state", v.state},
           {"waiting_for", v.waiting_for}, {"components", v.components}};
}

void to_json(json& j, const ServiceHealth& v) {
  j = json{{"level", LevelName(v.level)}, {"uptime_s", Num(v.uptime_s)}, {"components", v.components},
           {"robots", v.robots}};
}

void to_json(json& j, const Pose& v) {
  j = json{{"robot_id", v.robot_id},
           {"t_ns", v.t_ns},
           {"age_s", Num(v.age_s)},
           {"state", v.state},
           {"valid", v.valid},
           {"global", v.global},
           {"frame", v.frame},
           {"lla", {{"lat_deg", Num(v.lat_deg)}, {"lon_deg", Num(v.lon_deg)}, {"height_m", Num(v.height_m)}}},
           {"p_ecef_m", Arr(v.p_ecef_m)},
           {"p_enu_m", Arr(v.p_enu_m)},
           {"anchor_lla", Arr(v.anchor_lla)},
           {"q_enu_body", Arr(v.q_enu_body)},
           {"v_enu_mps", Arr(v.v_enu_mps)},
           {"covariance", Arr(v.covariance)}};
}

void to_json(json& j, const Satellite& v) {
  j = json{{"sat", v.sat},         {"system", v.system},     {"prn", v.prn},
           {"az_deg", Num(v.az_deg)}, {"el_deg", Num(v.el_deg)}, {"in_image", v.in_image},
           {"u_px", Num(v.u_px)},  {"v_px", Num(v.v_px)},    {"verdict", v.verdict},
           {"reason", v.reason},   {"detail", v.detail},     {"used", v.used},         {"cn0_dbhz", Num(v.cn0_dbhz)},
           {"residual_m", v.residual_m ? Num(*v.residual_m) : json(nullptr)}};
}

void to_json(json& j, const SatelliteList& v) {
  j = json{{"robot_id", v.robot_id}, {"t_ns", v.t_ns}, {"mask_valid", v.mask_valid},
           {"mask_reason", v.mask_reason}, {"satellites", v.satellites}};
}

void to_json(json& j, const RobotSummary& v) {
  j = json{{"robot_id", v.robot_id}, {"state", v.state}, {"level", LevelName(v.level)}, {"t_ns", v.t_ns},
           {"last_seen_s", Num(v.last_seen_s)}};
}

void to_json(json& j, const TruthPoint& v) { j = json{{"t_ns", v.t_ns}, {"p_ecef_m", Arr(v.p_ecef_m)}}; }

std::string ToJson(const Pose& v) { return json(v).dump(); }
std::string ToJson(const GroundTruth& v) { return json{{"robot_id", v.robot_id}, {"points", v.points}}.dump(); }
std::string ToJson(const SatelliteList& v) { return json(v).dump(); }
std::string ToJson(const RobotHealth& v) { return json(v).dump(); }
std::string ToJson(const ServiceHealth& v) { return json(v).dump(); }
std::string ToJson(const std::vector<RobotSummary>& v) { return json{{"robots", v}}.dump(); }

std::string ErrorJson(const std::string& code, const std::string& message) {
  return json{{"error", {{"code", code}, {"message", message}}}}.dump();
}

// ---- strict decoding --------------------------------------------------------------------------
namespace {

struct Bad {
  std::string message;
};

const json& Field(const json& o, const char* key, const std::string& path) {
  if (!o.is_object()) throw Bad{path + ": expected an object"};
  auto it = o.find(key);
  if (it == o.end()) throw Bad{path + "." + key + ": missing"};
  return *it;
}

std::string Str(const json& o, const char* key, const std::string& path) {
  const json& v = Field(o, key, path);
  if (!v.is_string()) throw Bad{path + "." + key + ": expected a string"};
  return v.get<std::string>();
}

double NumOrNan(const json& v, const std::string& where) {
  if (v.is_null()) return std::nan("");
  if (!v.is_number()) throw Bad{where + ": expected a number"};
  return v.get<double>();
}

double Dbl(const json& o, const char* key, const std::string& path) {
  return NumOrNan(Field(o, key, path), path + "." + key);
}

int64_t Int(const json& o, const char* key, const std::string& path) {
  const json& v = Field(o, key, path);
  if (!v.is_number_integer()) throw Bad{path + "." + key + ": expected an integer"};
  return v.get<int64_t>();
}

bool Bool(const json& o, const char* key, const std::string& path) {
  const json& v = Field(o, key, path);
  if (!v.is_boolean()) throw Bad{path + "." + key + ": expected a boolean"};
  return v.get<bool>();
}

template <size_t N>
std::array<double, N> Arr(const json& o, const char* key, const std::string& path) {
  const json& v = Field(o, key, path);
  const std::string where = path + "." + key;
  if (!v.is_array() || v.size() != N) throw Bad{where + ": expected an array of " + std::to_string(N) + " numbers"};
  std::array<double, N> a{};
  for (size_t i = 0; i < N; ++i) a[i] = NumOrNan(v[i], where + "[" + std::to_string(i) + "]");
  return a;
}

Level Lvl(const json& o, const char* key, const std::string& path) {
  auto l = ParseLevel(Str(o, key, path));
  if (!l) throw Bad{path + "." + key + ": expected OK, WARN, ERROR or STALE"};
  return *l;
}

const json& ArrayField(const json& o, const char* key, const std::string& path) {
  const json& v = Field(o, key, path);
  if (!v.is_array()) throw Bad{path + "." + key + ": expected an array"};
  return v;
}

HealthComponent DecodeComponent(const json& o, const std::string& p) {
  HealthComponent c;
  c.name = Str(o, "name", p);
  c.level = Lvl(o, "level", p);
  c.message = Str(o, "message", p);
  const json& vals = Field(o, "values", p);
  if (!vals.is_object()) throw Bad{p + ".values: expected an object"};
  for (auto it = vals.begin(); it != vals.end(); ++it) c.values[it.key()] = NumOrNan(it.value(), p + ".values." + it.key());
  return c;
}

std::vector<HealthComponent> DecodeComponents(const json& o, const std::string& p) {
  std::vector<HealthComponent> out;
  const json& a = ArrayField(o, "components", p);
  for (size_t i = 0; i < a.size(); ++i) out.push_back(DecodeComponent(a[i], p + ".components[" + std::to_string(i) + "]"));
  return out;
}

RobotHealth DecodeRobotHealth(const json& o, const std::string& p) {
  RobotHealth h;
  h.robot_id = Str(o, "robot_id", p);
  h.level = Lvl(o, "level", p);
  h.state = Str(o, "state", p);
  h.waiting_for = Str(o, "waiting_for", p);
  h.components = DecodeComponents(o, p);
  return h;
}

Pose DecodePose(const json& o, const std::string& p) {
  Pose v;
  v.robot_id = Str(o, "robot_id", p);
  v.t_ns = Int(o, "t_ns", p);
  v.age_s = Dbl(o, "age_s", p);
  v.state = Str(o, "state", p);
  v.valid = Bool(o, "valid", p);
  v.global = Bool(o, "global", p);
  v.frame = Str(o, "frame", p);
  const json& lla = Field(o, "lla", p);
  v.lat_deg = Dbl(lla, "lat_deg", p + ".lla");
  v.lon_deg = Dbl(lla, "lon_deg", p + ".lla");
  v.height_m = Dbl(lla, "height_m", p + ".lla");
  v.p_ecef_m = Arr<3>(o, "p_ecef_m", p);
  v.p_enu_m = Arr<3>(o, "p_enu_m", p);
  v.anchor_lla = Arr<3>(o, "anchor_lla", p);
  v.q_enu_body = Arr<4>(o, "q_enu_body", p);
  v.v_enu_mps = Arr<3>(o, "v_enu_mps", p);
  v.covariance = Arr<36>(o, "covariance", p);
  return v;
}

Satellite DecodeSatellite(const json& o, const std::string& p) {
  Satellite s;
  s.sat = Str(o, "sat", p);
  s.system = Str(o, "system", p);
  s.prn = static_cast<int>(Int(o, "prn", p));
  s.az_deg = Dbl(o, "az_deg", p);
  s.el_deg = Dbl(o, "el_deg", p);
  s.in_image = Bool(o, "in_image", p);
  s.u_px = Dbl(o, "u_px", p);
  s.v_px = Dbl(o, "v_px", p);
  s.verdict = Str(o, "verdict", p);
  s.reason = Str(o, "reason", p);
  s.detail = Str(o, "detail", p);
  s.used = Bool(o, "used", p);
  s.cn0_dbhz = Dbl(o, "cn0_dbhz", p);
  const json& r = Field(o, "residual_m", p);
  if (!r.is_null()) s.residual_m = NumOrNan(r, p + ".residual_m");
  return s;
}

template <class T, class F>
Result<T> Decode(std::string_view body, F&& f) {
  json j = json::parse(body.begin(), body.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return Error{ErrorKind::kParse, 0, "", "response is not valid JSON (" + std::to_string(body.size()) + " bytes)"};
  try {
    return f(j);
  } catch (const Bad& b) {
    return Error{ErrorKind::kParse, 0, "", b.message};
  } catch (const std::exception& e) {  // nlohmann type errors (e.g. integer overflow)
    return Error{ErrorKind::kParse, 0, "", e.what()};
  }
}

}  // namespace

Result<Pose> ParsePose(std::string_view body) {
  return Decode<Pose>(body, [](const json& j) { return DecodePose(j, "pose"); });
}

namespace {
SatelliteList DecodeSatelliteList(const json& j) {
  SatelliteList l;
  l.robot_id = Str(j, "robot_id", "satellites");
  l.t_ns = Int(j, "t_ns", "satellites");
  l.mask_valid = Bool(j, "mask_valid", "satellites");
  l.mask_reason = Str(j, "mask_reason", "satellites");
  const json& a = ArrayField(j, "satellites", "satellites");
  for (size_t i = 0; i < a.size(); ++i) l.satellites.push_back(DecodeSatellite(a[i], "satellites[" + std::to_string(i) + "]"));
  return l;
}
}  // namespace

Result<SatelliteList> ParseSatellites(std::string_view body) {
  return Decode<SatelliteList>(body, [](const json& j) { return DecodeSatelliteList(j); });
}

Result<GroundTruth> ParseGroundTruth(std::string_view body) {
  return Decode<GroundTruth>(body, [](const json& j) {
    GroundTruth g;
    g.robot_id = Str(j, "robot_id", "groundtruth");
    const json& a = ArrayField(j, "points", "groundtruth");
    for (size_t i = 0; i < a.size(); ++i) {
      const std::string p = "groundtruth.points[" + std::to_string(i) + "]";
      TruthPoint t;
      t.t_ns = Int(a[i], "t_ns", p);
      t.p_ecef_m = Arr<3>(a[i], "p_ecef_m", p);
      g.points.push_back(t);
    }
    return g;
  });
}

Result<RobotHealth> ParseRobotHealth(std::string_view body) {
  return Decode<RobotHealth>(body, [](const json& j) { return DecodeRobotHealth(j, "health"); });
}

Result<ServiceHealth> ParseServiceHealth(std::string_view body) {
  return Decode<ServiceHealth>(body, [](const json& j) {
    ServiceHealth h;
    h.level = Lvl(j, "level", "health");
    h.uptime_s = Dbl(j, "uptime_s", "health");
    h.components = DecodeComponents(j, "health");
    const json& a = ArrayField(j, "robots", "health");
    for (size_t i = 0; i < a.size(); ++i) h.robots.push_back(DecodeRobotHealth(a[i], "health.robots[" + std::to_string(i) + "]"));
    return h;
  });
}

Result<std::vector<RobotSummary>> ParseRobots(std::string_view body) {
  return Decode<std::vector<RobotSummary>>(body, [](const json& j) {
    std::vector<RobotSummary> out;
    const json& a = ArrayField(j, "robots", "");
    for (size_t i = 0; i < a.size(); ++i) {
      const std::string p = "robots[" + std::to_string(i) + "]";
      RobotSummary r;
      r.robot_id = Str(a[i], "robot_id", p);
      r.state = Str(a[i], "state", p);
      r.level = Lvl(a[i], "level", p);
      r.t_ns = Int(a[i], "t_ns", p);
      r.last_seen_s = Dbl(a[i], "last_seen_s", p);
      out.push_back(r);
    }
    return out;
  });
}

bool ParseErrorBody(std::string_view body, std::string* code, std::string* message) {
  json j = json::parse(body.begin(), body.end(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) return false;
  auto it = j.find("error");
  if (it == j.end() || !it->is_object()) return false;
  auto c = it->find("code");
  auto m = it->find("message");
  if (c == it->end() || !c->is_string()) return false;
  *code = c->get<std::string>();
  *message = (m != it->end() && m->is_string()) ? m->get<std::string>() : "";
  return true;
}

Result<StreamEvent> ParseStreamEvent(const std::string& event, std::string_view data) {
  return Decode<StreamEvent>(data, [&](const json& j) {
    StreamEvent e;
    e.event = event;
    if (event == "pose") {
      e.pose = DecodePose(j, "pose");
    } else if (event == "health") {
      e.health = DecodeRobotHealth(j, "health");
    } else if (event == "satellites") {
      e.satellites = DecodeSatelliteList(j);
    } else {
      throw Bad{"unknown event '" + event + "'"};
    }
    return e;
  });
}

}  // namespace skygvins::api
