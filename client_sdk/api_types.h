#pragma once
// The JSON API's data types, shared by skygvins-server (which fills them) and the client SDK (which
// parses them): one definition, converted to and from JSON only in api_json.cc (see proto/openapi.yaml).
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace skygvins::api {

// ---- Errors are values -------------------------------------------------------------------------
enum class ErrorKind {
  kNetwork,          // connection refused/reset, DNS, ...
  kTimeout,          // no complete answer within the configured timeout
  kHttp,             // the server answered with a non-2xx status (see http_status, code)
  kParse,            // the body is not the JSON the API promises (garbage, truncated, wrong types)
  kInvalidArgument,  // caller passed something unusable (bad URL, empty robot id)
};
const char* ErrorKindName(ErrorKind k);

struct Error {
  ErrorKind kind = ErrorKind::kNetwork;
  int http_status = 0;  // 0 when no HTTP answer
  std::string code;     // API error code ("UNAUTHORIZED", "NOT_FOUND", ...) when the server sent one
  std::string message;
  std::string ToString() const;
};

template <class T>
class Result {
 public:
  Result(T v) : v_(std::move(v)) {}          // NOLINT: implicit on purpose
  Result(Error e) : v_(std::move(e)) {}      // NOLINT
  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  const T& value() const { return std::get<0>(v_); }
  T& value() { return std::get<0>(v_); }
  const Error& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
};

// ---- Health -----------------------------------------------------------------------------------
enum class Level { kOk = 0, kWarn = 1, kError = 2, kStale = 3 };
const char* LevelName(Level l);                          // "OK" "WARN" "ERROR" "STALE"
std::optional<Level> ParseLevel(const std::string& s);
// Worst of two levels: STALE > ERROR > WARN > OK.
Level Worst(Level a, Level b);

struct HealthComponent {
  std::string name;     // "imu", "camera", "gnss", "sky", "estimator", "ingest", ...
  Level level = Level::kOk;
  std::string message;
  std::map<std::string, double> values;  // rate_hz, age_s, rejected, queue_depth, solve_ms, ...
};

struct RobotHealth {
  std::string robot_id;
  Level level = Level::kOk;          // worst component
  std::string state;                 // estimator state
  std::string waiting_for;           // why the estimator is not (yet) producing GNSS_VIO; "" if not
  std::vector<HealthComponent> components;
};

struct ServiceHealth {
  Level level = Level::kOk;          // worst over components and robots
  double uptime_s = 0;
  std::vector<HealthComponent> components;  // server-wide (dds, http)
  std::vector<RobotHealth> robots;
};

// ---- Pose -------------------------------------------------------------------------------------
struct Pose {
  std::string robot_id;
  int64_t t_ns = 0;                  // sensor time of the estimate
  double age_s = 0;                  // server wall time since the estimate was produced
  std::string state;                 // INITIALIZING, VIO, GNSS_VIO, DEGRADED, LOST
  bool valid = false;                // false when the pose must not be trusted
  bool global = false;               // true when LLA/ECEF are observable (GNSS-anchored)
  std::string frame = "local";       // "enu": p_enu_m/q/v are in ENU of anchor_lla; "local": the
                                     // estimator's local world frame (z up, yaw arbitrary)
  double lat_deg = 0, lon_deg = 0, height_m = 0;  // WGS-84, valid when global
  std::array<double, 3> p_ecef_m{};
  std::array<double, 3> p_enu_m{};   // ENU of the anchor below
  std::array<double, 3> anchor_lla{};  // lat_deg, lon_deg, height_m of the ENU origin
  std::array<double, 4> q_enu_body{0, 0, 0, 1};  // Hamilton quaternion x, y, z, w (body -> ENU)
  std::array<double, 3> v_enu_mps{};
  std::array<double, 36> covariance{};  // 6x6 row-major over (p_enu [m], rotation [rad])
};

// ---- Satellites -------------------------------------------------------------------------------
struct Satellite {
  std::string sat;                   // "G05"
  std::string system;                // "GPS", "GLONASS", "GALILEO", "BEIDOU", "QZSS", "SBAS"
  int prn = 0;
  double az_deg = 0, el_deg = 0;
  bool in_image = false;             // pixel is inside the sky image
  double u_px = 0, v_px = 0;
  std::string verdict;               // "LOS", "NLOS", "UNKNOWN"
  std::string reason;                // machine-readable use reason ("USED", "NLOS", "LOW_ELEVATION", ...)
  std::string detail;                // human-readable verdict reason ("non-sky pixel", ...)
  bool used = false;                 // entered the solution
  double cn0_dbhz = 0;
  std::optional<double> residual_m;  // pseudorange residual after the solve
};

struct SatelliteList {
  std::string robot_id;
  int64_t t_ns = 0;
  bool mask_valid = false;
  std::string mask_reason;           // why the sky mask is not used, "" when valid
  std::vector<Satellite> satellites;
};

// ---- Ground truth (replayed datasets that have it; evaluation and display only) ---------------
struct TruthPoint {
  int64_t t_ns = 0;
  std::array<double, 3> p_ecef_m{};  // body position, WGS-84 ECEF
};
struct GroundTruth {
  std::string robot_id;
  std::vector<TruthPoint> points;    // oldest first, at most ~10 Hz
};

// ---- Robots -----------------------------------------------------------------------------------
struct RobotSummary {
  std::string robot_id;
  std::string state;
  Level level = Level::kOk;
  int64_t t_ns = 0;                  // latest estimate time, 0 if none
  double last_seen_s = 0;            // wall seconds since the last accepted sample
};

// ---- Stream events (SSE) ----------------------------------------------------------------------
struct StreamEvent {
  std::string event;                 // "pose", "health" or "satellites" (/v1/stream?events=)
  std::optional<Pose> pose;
  std::optional<RobotHealth> health;
  std::optional<SatelliteList> satellites;
};

}  // namespace skygvins::api
