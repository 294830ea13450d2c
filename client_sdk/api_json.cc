#include "client_sdk/api_json.h"

#include <climits>
#include <cmath>
#include <concepts>
#include <cstdint>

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

// ---- one field list per type ------------------------------------------------------------------
// Each API type's JSON fields are listed once (FieldsOf below) and walked by two visitors: Encoder
// (server side) and Decoder (strict client side), so a field cannot be added to one and not the
// other. A visitor sees v(key, member) for every field and v.Object(key, fn) for a nested object.
namespace {

template <class V, class T> requires std::same_as<std::remove_const_t<T>, HealthComponent>
void FieldsOf(V& v, T& x) { v("name", x.name); v("level", x.level); v("message", x.message); v("values", x.values); }

template <class V, class T> requires std::same_as<std::remove_const_t<T>, RobotHealth>
void FieldsOf(V& v, T& x) {
  v("robot_id", x.robot_id); v("level", x.level); v("state", x.state); v("waiting_for", x.waiting_for);
  v("components", x.components);
}

template <class V, class T> requires std::same_as<std::remove_const_t<T>, ServiceHealth>
void FieldsOf(V& v, T& x) { v("level", x.level); v("uptime_s", x.uptime_s); v("components", x.components); v("robots", x.robots); }

template <class V, class T> requires std::same_as<std::remove_const_t<T>, Pose>
void FieldsOf(V& v, T& x) {
  v("robot_id", x.robot_id); v("t_ns", x.t_ns); v("age_s", x.age_s); v("state", x.state); v("valid", x.valid);
  v("global", x.global); v("frame", x.frame);
  v.Object("lla", [&](auto& w) { w("lat_deg", x.lat_deg); w("lon_deg", x.lon_deg); w("height_m", x.height_m); });
  v("p_ecef_m", x.p_ecef_m); v("p_enu_m", x.p_enu_m); v("anchor_lla", x.anchor_lla); v("q_enu_body", x.q_enu_body);
  v("v_enu_mps", x.v_enu_mps); v("covariance", x.covariance);
}

template <class V, class T> requires std::same_as<std::remove_const_t<T>, Satellite>
void FieldsOf(V& v, T& x) {
  v("sat", x.sat); v("system", x.system); v("prn", x.prn); v("az_deg", x.az_deg); v("el_deg", x.el_deg);
  v("in_image", x.in_image); v("u_px", x.u_px); v("v_px", x.v_px); v("verdict", x.verdict); v("reason", x.reason);
  v("detail", x.detail); v("used", x.used); v("cn0_dbhz", x.cn0_dbhz); v("residual_m", x.residual_m);
}

template <class V, class T> requires std::same_as<std::remove_const_t<T>, SatelliteList>
void FieldsOf(V& v, T& x) {
  v("robot_id", x.robot_id); v("t_ns", x.t_ns); v("mask_valid", x.mask_valid); v("mask_reason", x.mask_reason);
  v("satellites", x.satellites);
}

template <class V, class T> requires std::same_as<std::remove_const_t<T>, RobotSummary>
void FieldsOf(V& v, T& x) {
  v("robot_id", x.robot_id); v("state", x.state); v("level", x.level); v("t_ns", x.t_ns); v("last_seen_s", x.last_seen_s);
}

template <class V, class T> requires std::same_as<std::remove_const_t<T>, TruthPoint>
void FieldsOf(V& v, T& x) { v("t_ns", x.t_ns); v("p_ecef_m", x.p_ecef_m); }

template <class V, class T> requires std::same_as<std::remove_const_t<T>, GroundTruth>
void FieldsOf(V& v, T& x) { v("robot_id", x.robot_id); v("points", x.points); }

// ---- encoding ---------------------------------------------------------------------------------
// JSON has no NaN/Inf: non-finite numbers are encoded as null (the schema marks them nullable).
json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

struct Encoder {
  json& j;
  void operator()(const char* k, const std::string& v) { j[k] = v; }
  void operator()(const char* k, double v) { j[k] = Num(v); }
  void operator()(const char* k, bool v) { j[k] = v; }
  void operator()(const char* k, int v) { j[k] = v; }
  void operator()(const char* k, int64_t v) { j[k] = v; }
  void operator()(const char* k, Level v) { j[k] = LevelName(v); }
  void operator()(const char* k, const std::optional<double>& v) { j[k] = v ? Num(*v) : json(nullptr); }
  template <size_t N>
  void operator()(const char* k, const std::array<double, N>& a) {
    json arr = json::array();
    for (double x : a) arr.push_back(Num(x));
    j[k] = std::move(arr);
  }
  void operator()(const char* k, const std::map<std::string, double>& m) {
    json o = json::object();
    for (const auto& [key, x] : m) o[key] = Num(x);
    j[k] = std::move(o);
  }
  template <class T>
  void operator()(const char* k, const std::vector<T>& list) {
    json arr = json::array();
    for (const T& x : list) arr.push_back(json(x));
    j[k] = std::move(arr);
  }
  template <class F>
  void Object(const char* k, F&& f) {
    json o = json::object();
    Encoder e{o};
    f(e);
    j[k] = std::move(o);
  }
};

template <class T>
void Encode(json& j, const T& x) {
  j = json::object();
  Encoder e{j};
  FieldsOf(e, x);
}

}  // namespace

void to_json(json& j, const HealthComponent& v) { Encode(j, v); }
void to_json(json& j, const RobotHealth& v) { Encode(j, v); }
void to_json(json& j, const ServiceHealth& v) { Encode(j, v); }
void to_json(json& j, const Pose& v) { Encode(j, v); }
void to_json(json& j, const Satellite& v) { Encode(j, v); }
void to_json(json& j, const SatelliteList& v) { Encode(j, v); }
void to_json(json& j, const RobotSummary& v) { Encode(j, v); }
void to_json(json& j, const TruthPoint& v) { Encode(j, v); }

std::string ToJson(const Pose& v) { return json(v).dump(); }
std::string ToJson(const GroundTruth& v) {
  json j;
  Encode(j, v);
  return j.dump();
}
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

std::string Join(const std::string& path, const char* key) { return path.empty() ? key : path + "." + key; }

const json& Field(const json& o, const char* key, const std::string& path) {
  if (!o.is_object()) throw Bad{(path.empty() ? "response" : path) + ": expected an object"};
  auto it = o.find(key);
  if (it == o.end()) throw Bad{Join(path, key) + ": missing"};
  return *it;
}

double NumOrNan(const json& v, const std::string& where) {
  if (v.is_null()) return std::nan("");
  if (!v.is_number()) throw Bad{where + ": expected a number"};
  return v.get<double>();
}

// Reads the fields FieldsOf lists from object `o` (at `path`, for error messages).
struct Decoder {
  const json& o;
  std::string path;

  const json& F(const char* k) const { return Field(o, k, path); }
  [[noreturn]] void Fail(const char* k, const char* what) const { throw Bad{Join(path, k) + ": expected " + what}; }

  void operator()(const char* k, std::string& v) const {
    const json& j = F(k);
    if (!j.is_string()) Fail(k, "a string");
    v = j.get<std::string>();
  }
  void operator()(const char* k, double& v) const { v = NumOrNan(F(k), Join(path, k)); }
  void operator()(const char* k, bool& v) const {
    const json& j = F(k);
    if (!j.is_boolean()) Fail(k, "a boolean");
    v = j.get<bool>();
  }
  void operator()(const char* k, int64_t& v) const {
    const json& j = F(k);
    if (!j.is_number_integer()) Fail(k, "an integer");
    v = j.get<int64_t>();
  }
  void operator()(const char* k, int& v) const {
    int64_t x = 0;
    (*this)(k, x);
    if (x < INT32_MIN || x > INT32_MAX) Fail(k, "a 32-bit integer");
    v = static_cast<int>(x);
  }
  void operator()(const char* k, Level& v) const {
    std::string s;
    (*this)(k, s);
    auto l = ParseLevel(s);
    if (!l) Fail(k, "OK, WARN, ERROR or STALE");
    v = *l;
  }
  void operator()(const char* k, std::optional<double>& v) const {
    const json& j = F(k);
    v.reset();
    if (!j.is_null()) v = NumOrNan(j, Join(path, k));
  }
  template <size_t N>
  void operator()(const char* k, std::array<double, N>& a) const {
    const json& j = F(k);
    const std::string where = Join(path, k);
    if (!j.is_array() || j.size() != N) throw Bad{where + ": expected an array of " + std::to_string(N) + " numbers"};
    for (size_t i = 0; i < N; ++i) a[i] = NumOrNan(j[i], where + "[" + std::to_string(i) + "]");
  }
  void operator()(const char* k, std::map<std::string, double>& m) const {
    const json& j = F(k);
    if (!j.is_object()) Fail(k, "an object");
    for (auto it = j.begin(); it != j.end(); ++it) m[it.key()] = NumOrNan(it.value(), Join(path, k) + "." + it.key());
  }
  template <class T>
  void operator()(const char* k, std::vector<T>& list) const {
    const json& j = F(k);
    if (!j.is_array()) Fail(k, "an array");
    list.clear();
    for (size_t i = 0; i < j.size(); ++i) {
      T x;
      Decoder d{j[i], Join(path, k) + "[" + std::to_string(i) + "]"};
      FieldsOf(d, x);
      list.push_back(std::move(x));
    }
  }
  template <class Fn>
  void Object(const char* k, Fn&& f) const {
    Decoder d{F(k), Join(path, k)};
    f(d);
  }
};

template <class T>
T DecodeAs(const json& j, const std::string& path) {
  T x;
  Decoder d{j, path};
  FieldsOf(d, x);
  return x;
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
  return Decode<Pose>(body, [](const json& j) { return DecodeAs<Pose>(j, "pose"); });
}

Result<SatelliteList> ParseSatellites(std::string_view body) {
  return Decode<SatelliteList>(body, [](const json& j) { return DecodeAs<SatelliteList>(j, "satellites"); });
}

Result<GroundTruth> ParseGroundTruth(std::string_view body) {
  return Decode<GroundTruth>(body, [](const json& j) { return DecodeAs<GroundTruth>(j, "groundtruth"); });
}

Result<RobotHealth> ParseRobotHealth(std::string_view body) {
  return Decode<RobotHealth>(body, [](const json& j) { return DecodeAs<RobotHealth>(j, "health"); });
}

Result<ServiceHealth> ParseServiceHealth(std::string_view body) {
  return Decode<ServiceHealth>(body, [](const json& j) { return DecodeAs<ServiceHealth>(j, "health"); });
}

Result<std::vector<RobotSummary>> ParseRobots(std::string_view body) {
  return Decode<std::vector<RobotSummary>>(body, [](const json& j) {
    std::vector<RobotSummary> out;
    Decoder{j, ""}("robots", out);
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
      e.pose = DecodeAs<Pose>(j, "pose");
    } else if (event == "health") {
      e.health = DecodeAs<RobotHealth>(j, "health");
    } else if (event == "satellites") {
      e.satellites = DecodeAs<SatelliteList>(j, "satellites");
    } else {
      throw Bad{"unknown event '" + event + "'"};
    }
    return e;
  });
}

}  // namespace skygvins::api
