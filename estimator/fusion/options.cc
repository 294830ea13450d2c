#include "estimator/fusion/options.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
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
  if (window_function_tolerance && !(*window_function_tolerance > 0.0 && *window_function_tolerance < 1.0))
    return Fail(why, Kv("window_function_tolerance", *window_function_tolerance, "must be in (0, 1)"));
  if (window_max_iterations && (*window_max_iterations < 1 || *window_max_iterations > 100))
    return Fail(why, Kv("window_max_iterations", *window_max_iterations, "must be in [1, 100]"));
  if (!(window_first_estimate_delay_s >= 0.0 && window_first_estimate_delay_s <= 3600.0))
    return Fail(why, Kv("window_first_estimate_delay_s", window_first_estimate_delay_s, "must be in [0, 3600] s"));
  if (!(window_reprojection_sigma_px >= 0.0 && window_reprojection_sigma_px <= 100.0))
    return Fail(why, Kv("window_reprojection_sigma_px", window_reprojection_sigma_px, "must be in [0, 100] px (0 = from the track noise)"));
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
  if (!(g.huber_whitened > 0.0)) return Fail(why, Kv("gnss.huber_whitened", g.huber_whitened, "must be > 0"));
  if (!(g.innovation_gate_sigma == 0.0 || (g.innovation_gate_sigma >= 1.0 && g.innovation_gate_sigma <= 100.0)))
    return Fail(why, Kv("gnss.innovation_gate_sigma", g.innovation_gate_sigma, "must be 0 (off) or in [1, 100]"));
  if (!(g.innovation_max_clock_age_s > 0.0 && g.innovation_max_clock_age_s <= 10.0))
    return Fail(why, Kv("gnss.innovation_max_clock_age_s", g.innovation_max_clock_age_s, "must be in (0, 10]"));
  if (sky.neighbourhood_radius_px < 0 || sky.neighbourhood_radius_px > 64)
    return Fail(why, Kv("sky.neighbourhood_radius_px", sky.neighbourhood_radius_px, "must be in [0, 64]"));
  if (!(sky.attitude_sigma_deg >= 0.0 && sky.attitude_sigma_deg <= 10.0))
    return Fail(why, Kv("sky.attitude_sigma_deg", sky.attitude_sigma_deg, "must be in [0, 10]"));
  if (!(sky.margin_sigmas >= 0.0 && sky.margin_sigmas <= 10.0))
    return Fail(why, Kv("sky.margin_sigmas", sky.margin_sigmas, "must be in [0, 10]"));
  if (!(sky.max_attitude_sigma_px >= 0.0 && sky.max_attitude_sigma_px <= 1000.0))
    return Fail(why, Kv("sky.max_attitude_sigma_px", sky.max_attitude_sigma_px, "must be in [0, 1000]"));
  if (!(sky.los_min_sky_fraction > 0.0 && sky.los_min_sky_fraction <= 1.0))
    return Fail(why, Kv("sky.los_min_sky_fraction", sky.los_min_sky_fraction, "must be in (0, 1]"));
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

EstimatorOptions ResolveModeDefaults(EstimatorOptions o) {
  // gvins reproduces GVINS (no fault exclusion, no robust loss on GNSS factors); skygvins adds both.
  const bool ours = o.mode == EstimatorMode::kSkyGvins;
  if (!o.gnss.fault_exclusion) o.gnss.fault_exclusion = ours;
  if (!o.gnss.robust_loss) o.gnss.robust_loss = ours;
  // Window solver: the VIO's own defaults in vio mode; GNSS modes need more iterations and a
  // tighter tolerance along the weak height + common-clock direction (options.h).
  const bool gnss = o.mode != EstimatorMode::kVio;
  const vio::VioOptions v;
  if (!o.window_max_iterations) o.window_max_iterations = gnss ? 30 : v.max_iterations;
  if (!o.window_function_tolerance) o.window_function_tolerance = gnss ? 1e-6 : v.function_tolerance;
  return o;
}

namespace {

bool ParseBool(std::string_view v, std::optional<bool>* out) {
  if (v == "true" || v == "1" || v == "on") {
    *out = true;
  } else if (v == "false" || v == "0" || v == "off") {
    *out = false;
  } else if (v == "default") {
    out->reset();
  } else {
    return false;
  }
  return true;
}

bool ParseNumber(std::string_view v, double* out) {
  const std::string s(v);
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(x)) return false;
  *out = x;
  return true;
}

}  // namespace

bool SetOption(std::string_view kv, EstimatorOptions* o, std::string* why) {
  const size_t eq = kv.find('=');
  if (eq == std::string_view::npos || eq == 0)
    return Fail(why, "option '" + std::string(kv) + "': expected key=value");
  const std::string_view key = kv.substr(0, eq), value = kv.substr(eq + 1);
  const std::string k(key);
  std::optional<bool>* flag = key == "gnss.fault_exclusion" ? &o->gnss.fault_exclusion
                              : key == "gnss.robust_loss"   ? &o->gnss.robust_loss
                                                            : nullptr;
  if (flag) {
    if (!ParseBool(value, flag)) return Fail(why, k + " = '" + std::string(value) + "': expected true, false or default");
    return true;
  }
  if (key == "gnss.chain_all_clocks" || key == "window_first_estimates") {
    std::optional<bool> b;
    if (!ParseBool(value, &b) || !b) return Fail(why, k + " = '" + std::string(value) + "': expected true or false");
    (key == "window_first_estimates" ? o->window_first_estimates : o->gnss.chain_all_clocks) = *b;
    return true;
  }
  if ((key == "window_max_iterations" || key == "window_function_tolerance") && value == "default") {
    if (key == "window_max_iterations") o->window_max_iterations.reset();
    else o->window_function_tolerance.reset();
    return true;
  }
  double* number = key == "gnss.huber_whitened"           ? &o->gnss.huber_whitened
                   : key == "gnss.innovation_gate_sigma"  ? &o->gnss.innovation_gate_sigma
                   : key == "gnss.innovation_max_clock_age_s" ? &o->gnss.innovation_max_clock_age_s
                   : key == "gnss.elevation_mask_deg"     ? &o->gnss.elevation_mask_deg
                   : key == "gnss.los_elevation_mask_deg" ? &o->gnss.los_elevation_mask_deg
                   : key == "sky.los_min_sky_fraction"    ? &o->sky.los_min_sky_fraction
                   : key == "sky.attitude_sigma_deg"      ? &o->sky.attitude_sigma_deg
                   : key == "sky.margin_sigmas"           ? &o->sky.margin_sigmas
                   : key == "sky.max_attitude_sigma_px"   ? &o->sky.max_attitude_sigma_px
                   : key == "sky.max_mask_reuse_s"        ? &o->sky.max_mask_reuse_s
                   : key == "sky.max_image_offset_s"      ? &o->sky.max_image_offset_s
                   : key == "window_first_estimate_delay_s" ? &o->window_first_estimate_delay_s
                   : key == "window_reprojection_sigma_px" ? &o->window_reprojection_sigma_px
                                                          : nullptr;
  double x = 0.0;
  if (number || key == "sky.neighbourhood_radius_px" || key == "window_max_iterations" ||
      key == "window_function_tolerance") {
    if (!ParseNumber(value, &x)) return Fail(why, k + " = '" + std::string(value) + "': expected a number");
    if (number) {
      *number = x;
    } else if (key == "window_function_tolerance") {
      o->window_function_tolerance = x;
    } else {
      if (x != std::floor(x) || std::abs(x) > 1e6) return Fail(why, k + " = '" + std::string(value) + "': expected an integer");
      if (key == "window_max_iterations") o->window_max_iterations = static_cast<int>(x);
      else o->sky.neighbourhood_radius_px = static_cast<int>(x);
    }
    return true;
  }
  return Fail(why, "option '" + k + "' unknown (gnss.fault_exclusion, gnss.robust_loss, gnss.chain_all_clocks, "
                   "gnss.huber_whitened, gnss.innovation_gate_sigma, gnss.innovation_max_clock_age_s, "
                   "gnss.elevation_mask_deg, gnss.los_elevation_mask_deg, sky.neighbourhood_radius_px, "
                   "sky.los_min_sky_fraction, sky.attitude_sigma_deg, sky.margin_sigmas, sky.max_attitude_sigma_px, "
                   "sky.max_mask_reuse_s, sky.max_image_offset_s, window_max_iterations, window_function_tolerance, "
                   "window_first_estimates, window_first_estimate_delay_s, window_reprojection_sigma_px)");
}

}  // namespace skygvins::fusion
