#pragma once
// Plain input and output types of the Sky-GVINS estimator facade (estimator/fusion/estimator.h).
// Light on purpose: Eigen and std only, no Ceres or OpenCV.
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/common/geodesy.h"
#include "estimator/common/sat_id.h"
#include "estimator/common/time.h"

namespace skygvins::fusion {

// ---------------------------------------------------------------------------------------------
// Inputs (sensor time t_ns, int64 ns, one clock for every sensor of a robot).

struct ImuSample {
  TimeNs t_ns = 0;
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();   // body (IMU) frame
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();   // specific force, body frame
};

// One tracked feature in one frame: raw (distorted) pixel of the forward camera.
struct FeatureObservation {
  uint64_t id = 0;
  double u = 0.0;
  double v = 0.0;
};

struct FeatureFrame {
  TimeNs t_ns = 0;
  std::vector<FeatureObservation> features;
};

// Non-owning view of an 8-bit row-major image. The estimator copies what it keeps; the caller's
// buffer may be reused after the call returns.
enum class PixelFormat : uint8_t { kGray8 = 0, kBgr8, kRgb8 };
struct ImageView {
  TimeNs t_ns = 0;
  int width = 0;
  int height = 0;
  int stride_bytes = 0;  // bytes per row, >= width * channels
  PixelFormat format = PixelFormat::kGray8;
  const uint8_t* data = nullptr;
  int channels() const { return format == PixelFormat::kGray8 ? 1 : 3; }
};

// ---------------------------------------------------------------------------------------------
// Input status: every Add* call says whether the input was taken and, if not, why.

enum class InputReason : uint8_t {
  kAccepted = 0,
  kNonFinite,        // NaN/Inf in a field
  kBadTimestamp,     // zero or negative t_ns
  kLate,             // older than the reorder window allows (processing already passed it)
  kDuplicate,        // same (sensor, t_ns) seen before
  kClockJump,        // t_ns jumped beyond the configured bound (forward or back): the estimator
                     // reset itself explicitly (counted in Snapshot().resets) and took the input
  kInvalidSize,      // empty / oversized / inconsistent dimensions
  kInvalidValue,     // finite but physically impossible (negative std, PRN out of range, ...)
  kIgnoredByMode,    // valid but unused in the configured mode (e.g. GNSS in vio mode); not an error
  kBufferFull,       // reorder buffer at capacity: the oldest pending input was dropped to make room
};
inline constexpr int kNumInputReasons = 10;
const char* InputReasonName(InputReason r);  // "ACCEPTED", "NON_FINITE", "LATE", ...

struct InputStatus {
  InputReason reason = InputReason::kAccepted;
  std::string message;  // human-readable, names the field and value
  // Taken (possibly unused in this mode, or after a reported reset).
  bool ok() const {
    return reason == InputReason::kAccepted || reason == InputReason::kIgnoredByMode ||
           reason == InputReason::kClockJump;
  }
};

// ---------------------------------------------------------------------------------------------
// Per-satellite bookkeeping (kept for every satellite of the latest processed GNSS epoch).

enum class SkyVerdict : uint8_t { kUnknown = 0, kLos, kNlos };
const char* SkyVerdictName(SkyVerdict v);  // "UNKNOWN", "LOS", "NLOS"

// Why a satellite was or was not used. kUsed means it contributed pseudorange (and Doppler if
// present) to the latest solve.
enum class SatReason : uint8_t {
  kUsed = 0,
  kNonFinite,          // a measurement field is NaN/Inf
  kNoEphemeris,        // no broadcast ephemeris for this satellite
  kStaleEphemeris,     // nearest ephemeris outside its validity window
  kUnhealthy,          // ephemeris health flag set
  kUnsupportedSystem,  // QZSS/SBAS or a system disabled in the options
  kCodeStd,            // code standard deviation above the limit
  kDopplerStd,         // Doppler standard deviation above the limit (GVINS drops the satellite)
  kLockTime,           // tracked for fewer epochs / less time than required
  kLowElevation,       // below the elevation mask
  kNlos,               // sky mask says NLOS
  kFdeExcluded,        // excluded by the chi-square / leave-one-out pass
  kGeometry,           // too few satellites / GDOP too large for this epoch: GNSS skipped
  kNotInitialized,     // no position yet to compute elevation / back-projection
  kModeVio,            // estimator runs in vio mode
  kInnovation,         // pseudorange far from the window's prediction (GnssOptions::innovation_gate_sigma)
};
const char* SatReasonName(SatReason r);  // "USED", "NO_EPHEMERIS", "NLOS", "FDE_EXCLUDED", ...

struct SatelliteRecord {
  SatId id;
  double az_rad = 0.0;
  double el_rad = 0.0;
  bool has_azel = false;
  bool has_pixel = false;        // back-projected into the sky image
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  SkyVerdict verdict = SkyVerdict::kUnknown;
  std::string verdict_reason;    // e.g. "sky pixel", "non-sky pixel", "no sky image within 0.2 s", "mask invalid: too dark"
  SatReason reason = SatReason::kNotInitialized;
  bool used = false;
  double cn0_dbhz = 0.0;
  double pr_residual_m = 0.0;        // a-posteriori pseudorange residual (0 when not evaluated)
  double doppler_residual_mps = 0.0; // a-posteriori range-rate residual
  bool has_residual = false;
};

// ---------------------------------------------------------------------------------------------
// Estimator state, health and the snapshot consumers read.

enum class EstimatorState : uint8_t { kInitializing = 0, kVio, kGnssVio, kDegraded, kLost };
const char* EstimatorStateName(EstimatorState s);  // "INITIALIZING", "VIO", "GNSS_VIO", "DEGRADED", "LOST"

enum class HealthLevel : uint8_t { kOk = 0, kWarn, kError, kStale };
const char* HealthLevelName(HealthLevel l);  // "OK", "WARN", "ERROR", "STALE"
// Worst of two levels: STALE > ERROR > WARN > OK.
HealthLevel WorstLevel(HealthLevel a, HealthLevel b);

struct ComponentHealth {
  std::string name;  // "imu", "camera", "gnss", "sky", "ephemeris", "estimator", "solver"
  HealthLevel level = HealthLevel::kOk;
  std::string message;
  std::vector<std::pair<std::string, double>> values;  // e.g. {"rate_hz", 199.8}, {"age_s", 0.01}
};

struct PoseEstimate {
  TimeNs t_ns = 0;
  bool valid = false;           // the local pose can be trusted
  // Local world frame w (z up, origin and yaw arbitrary until GNSS-VI alignment).
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_p_w = Eigen::Matrix3d::Identity();
  // Global pose (valid once anchored in ECEF).
  bool global_valid = false;
  Eigen::Vector3d anchor_ecef = Eigen::Vector3d::Zero();  // origin of the ENU frame used below
  double yaw_offset_rad = 0.0;                             // psi: rotation about up taking w into ENU
  Eigen::Vector3d p_enu = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_ecef = Eigen::Vector3d::Zero();
  Lla lla;
  Eigen::Quaterniond q_enu_b = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_enu = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_p_enu = Eigen::Matrix3d::Identity();   // m^2
  Eigen::Matrix3d cov_v_enu = Eigen::Matrix3d::Identity();   // (m/s)^2
  Eigen::Matrix3d cov_rot = Eigen::Matrix3d::Identity();     // rad^2, tangent of q_enu_b (or q_w_b)
};

struct EstimatorSnapshot {
  PoseEstimate pose;
  EstimatorState state = EstimatorState::kInitializing;
  std::string state_reason;  // why it waits / degrades, never just "not ready"
  TimeNs gnss_epoch_t_ns = 0;              // epoch the satellites below belong to (0: none yet)
  std::vector<SatelliteRecord> satellites;
  int num_used_satellites = 0;
  TimeNs sky_image_t_ns = 0;               // sky image used for the verdicts (0: none)
  std::vector<ComponentHealth> health;
  HealthLevel overall = HealthLevel::kOk;  // worst of health
  double last_solve_ms = 0.0;              // CPU time of the latest solve
  int64_t resets = 0;                      // explicit resets / re-initializations so far
  std::string last_reset_reason;
};

}  // namespace skygvins::fusion
