#include "estimator/fusion/options.h"

#include <cmath>
#include <sstream>

namespace skygvins::fusion {
namespace {

bool Fail(std::string* why, const std::string& msg) {
  if (why) *why = msg;
  return false;
}

template <typename T>
std::string Kv(const char* key, T v, const char* what) {
  std::ostringstream os;
  os << key << " = " << v << ": " << what;
  return os.str();
}

bool UnitQuaternion(const Eigen::Quaterniond& q) {
  return q.coeffs().allFinite() && std::abs(q.norm() - 1.0) < 1e-6;
}

}  // namespace

const char* EstimatorModeName(EstimatorMode m) {
  switch (m) {
    case EstimatorMode::kVio: return "vio";
    case EstimatorMode::kGvins: return "gvins";
    case EstimatorMode::kSkyGvins: return "skygvins";
  }
  return "?";
}

bool EstimatorOptions::Validate(std::string* why) const {
  if (reorder_window_ns < 0 || reorder_window_ns > 5 * kNsPerSec)
    return Fail(why, Kv("reorder_window_ns", reorder_window_ns, "must be in [0, 5 s]"));
  if (max_buffered_inputs < 16 || max_buffered_inputs > 1'000'000)
    return Fail(why, Kv("max_buffered_inputs", max_buffered_inputs, "must be in [16, 1e6]"));
  if (max_clock_jump_ns <= reorder_window_ns)
    return Fail(why, Kv("max_clock_jump_ns", max_clock_jump_ns, "must exceed reorder_window_ns"));
  if (window_size < 4 || window_size > 50) return Fail(why, Kv("window_size", window_size, "must be in [4, 50]"));
  if (!(imu.rate_hz > 0.0 && imu.rate_hz <= 10000.0)) return Fail(why, Kv("imu.rate_hz", imu.rate_hz, "must be in (0, 10000]"));
  if (!(imu.gyro_noise > 0.0) || !(imu.accel_noise > 0.0) || !(imu.gyro_walk > 0.0) || !(imu.accel_walk > 0.0))
    return Fail(why, "imu noise densities (gyro_noise, accel_noise, gyro_walk, accel_walk) must be > 0");
  if (!(imu.gravity_m_s2 > 9.7 && imu.gravity_m_s2 < 9.9))
    return Fail(why, Kv("imu.gravity_m_s2", imu.gravity_m_s2, "must be in (9.7, 9.9)"));
  if (!(imu.max_gap_s > 0.0 && imu.max_gap_s <= 1.0)) return Fail(why, Kv("imu.max_gap_s", imu.max_gap_s, "must be in (0, 1]"));
  const GnssOptions& g = gnss;
  if (!(g.elevation_mask_deg >= 0.0 && g.elevation_mask_deg < 90.0))
    return Fail(why, Kv("gnss.elevation_mask_deg", g.elevation_mask_deg, "must be in [0, 90)"));
  if (!(g.los_elevation_mask_deg >= 0.0 && g.los_elevation_mask_deg <= g.elevation_mask_deg))
    return Fail(why, Kv("gnss.los_elevation_mask_deg", g.los_elevation_mask_deg, "must be in [0, elevation_mask_deg]"));
  if (!(g.default_code_std_m > 0.0) || !(g.default_doppler_std_hz > 0.0))
    return Fail(why, "gnss.default_code_std_m and gnss.default_doppler_std_hz must be > 0");
  if (g.std_from_cn0 && (!(g.code_std_at_ref_m > 0.0) || !(g.doppler_std_at_ref_hz > 0.0) ||
                         !(g.std_ref_cn0_dbhz > 0.0 && g.std_ref_cn0_dbhz < 80.0)))
    return Fail(why, "gnss.code_std_at_ref_m, gnss.doppler_std_at_ref_hz must be > 0 and gnss.std_ref_cn0_dbhz in (0, 80)");
  if (!(g.max_code_std_m > 0.0)) return Fail(why, Kv("gnss.max_code_std_m", g.max_code_std_m, "must be > 0"));
  if (!(g.max_doppler_std_hz > 0.0)) return Fail(why, Kv("gnss.max_doppler_std_hz", g.max_doppler_std_hz, "must be > 0"));
  if (!(g.min_lock_s >= 0.0 && g.min_lock_s <= 600.0))
    return Fail(why, Kv("gnss.min_lock_s", g.min_lock_s, "must be in [0, 600]"));
  if (g.min_lock_epochs < 0 || g.min_lock_epochs > 1000)
    return Fail(why, Kv("gnss.min_lock_epochs", g.min_lock_epochs, "must be in [0, 1000]"));
  if (!(g.max_ephemeris_age_s > 0.0) || !(g.max_glonass_ephemeris_age_s > 0.0))
    return Fail(why, "gnss.max_ephemeris_age_s and gnss.max_glonass_ephemeris_age_s must be > 0");
  if (!g.use_gps && !g.use_glonass && !g.use_galileo && !g.use_beidou && mode != EstimatorMode::kVio)
    return Fail(why, "gnss.use_*: every system disabled in a GNSS mode");
  if (g.min_satellites < 4 || g.min_satellites > 40)
    return Fail(why, Kv("gnss.min_satellites", g.min_satellites, "must be in [4, 40]"));
  if (!(g.max_gdop > 1.0)) return Fail(why, Kv("gnss.max_gdop", g.max_gdop, "must be > 1"));
  if (!(g.chi2_alpha > 0.0 && g.chi2_alpha < 0.5)) return Fail(why, Kv("gnss.chi2_alpha", g.chi2_alpha, "must be in (0, 0.5)"));
  if (!(g.stale_after_s > 0.0)) return Fail(why, Kv("gnss.stale_after_s", g.stale_after_s, "must be > 0"));
  if (!(g.huber_pr_m > 0.0)) return Fail(why, Kv("gnss.huber_pr_m", g.huber_pr_m, "must be > 0"));
  if (!(sky.max_image_offset_s >= 0.0 && sky.max_image_offset_s <= 5.0))
    return Fail(why, Kv("sky.max_image_offset_s", sky.max_image_offset_s, "must be in [0, 5]"));
  if (!(sky.max_mask_reuse_s >= sky.max_image_offset_s && sky.max_mask_reuse_s <= 5.0))
    return Fail(why, Kv("sky.max_mask_reuse_s", sky.max_mask_reuse_s, "must be in [sky.max_image_offset_s, 5]"));
  if (mode == EstimatorMode::kSkyGvins) {
    if (sky.method != "otsu" && sky.method != "local" && sky.method != "ours")
      return Fail(why, "sky.method = '" + sky.method + "': unknown segmentation method (otsu, local, ours)");
    std::string cam_why;
    if (!sky.camera.IsValid(&cam_why)) return Fail(why, "sky.camera: " + cam_why);
  }
  if (!UnitQuaternion(sky.q_b_sky)) return Fail(why, "sky.q_b_sky: must be a finite unit quaternion");
  if (forward.camera.width > 0) {
    std::string cam_why;
    if (!forward.camera.IsValid(&cam_why)) return Fail(why, "forward.camera: " + cam_why);
  }
  if (!UnitQuaternion(forward.q_b_c)) return Fail(why, "forward.q_b_c: must be a finite unit quaternion");
  if (!forward.p_b_c.allFinite()) return Fail(why, "forward.p_b_c: must be finite");
  if (!p_b_antenna.allFinite() || p_b_antenna.norm() > 10.0)
    return Fail(why, "p_b_antenna: must be finite and within 10 m of the body origin");
  return true;
}

bool ParseMode(std::string_view text, EstimatorOptions* options, std::string* why) {
  if (text == "vio") {
    options->mode = EstimatorMode::kVio;
    return true;
  }
  if (text == "gvins") {
    options->mode = EstimatorMode::kGvins;
    return true;
  }
  if (text == "skygvins") {
    options->mode = EstimatorMode::kSkyGvins;
    return true;
  }
  constexpr std::string_view kPrefix = "skygvins-";
  if (text.substr(0, kPrefix.size()) == kPrefix) {
    const std::string method(text.substr(kPrefix.size()));
    if (method == "otsu" || method == "local" || method == "ours") {
      options->mode = EstimatorMode::kSkyGvins;
      options->sky.method = method;
      return true;
    }
  }
  return Fail(why, "mode '" + std::string(text) +
                       "': expected vio, gvins, skygvins, skygvins-otsu, skygvins-local or skygvins-ours");
}

}  // namespace skygvins::fusion
