#pragma once
// Options of the Sky-GVINS estimator (one plain struct with defaults and a validator, as
// ceres::Solver::Options::IsValid). Parsing from files lives outside the core.
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/camera/camera_params.h"
#include "estimator/common/time.h"
#include "estimator/vio/vio_options.h"

namespace skygvins::fusion {

// vio: camera + IMU only. gvins: + GNSS with the elevation mask only (GVINS). skygvins: + the sky
// mask (satellites back-projected into the segmented sky image; NLOS dropped).
enum class EstimatorMode : uint8_t { kVio = 0, kGvins, kSkyGvins };
const char* EstimatorModeName(EstimatorMode m);  // "vio", "gvins", "skygvins"

struct GnssOptions {
  // Used in gvins mode and as the UNKNOWN fallback. GVINS' shipped configs use 30 deg
  // (gnss_elevation_thres); on the simulated canyons 15 deg is the stronger baseline (seed 1,
  // 360 s, gvins ATE: street01 0.96 m at 15 vs 1.06 m at 30, street02 0.82 vs 0.82).
  double elevation_mask_deg = 15.0;
  double los_elevation_mask_deg = 5.0;     // satellites the sky mask calls LOS still need this
  double default_code_std_m = 1.0;         // when the receiver reports no code std (RINEX)
  double default_doppler_std_hz = 0.2;     // when the receiver reports no Doppler std and no C/N0
  // When the receiver reports no standard deviations (RINEX carries none) but C/N0, derive them
  // as a tracking receiver does (u-blox RAWX prStdev/doStdev grow as C/N0 drops): thermal-noise
  // DLL/FLL jitter scales with 1/sqrt(C/N0) (Kaplan & Hegarty, Understanding GPS, 2nd ed., 5.6;
  // the sigma-epsilon model, Hartinger & Brunner 1999, GPS Solutions 2(4)):
  //   std = ref_std * sqrt(10^((ref_cn0 - C/N0) / 10)).
  // Used by every GNSS mode (GVINS weights and pre-gates by the receiver std; this is that std).
  bool std_from_cn0 = true;
  double std_ref_cn0_dbhz = 45.0;
  double code_std_at_ref_m = 0.5;          // low-cost L1 receiver at 45 dB-Hz (simulator default too)
  double doppler_std_at_ref_hz = 0.1;
  double max_code_std_m = 2.0;             // GVINS pre-gating (ALGORITHMS.md)
  double max_doppler_std_hz = 2.0;         // GVINS pre-gating
  // Consecutive epochs tracked with code/Doppler std within the limits above (GVINS: 20; a failed
  // std gate or a lock-time decrease restarts the count).
  int min_lock_epochs = 20;
  double min_lock_s = 2.0;                 // or tracked this long (>= 2 epochs): 20 epochs of 10 Hz
  double max_ephemeris_age_s = 7200.0;     // |t - toe| for GPS/Galileo/BeiDou (RTKLIB 7200 s GPS)
  double max_glonass_ephemeris_age_s = 1800.0;  // RTKLIB
  bool use_gps = true, use_glonass = true, use_galileo = true, use_beidou = true;
  int min_satellites = 5;                  // below: GNSS factors skipped (GEOMETRY)
  double max_gdop = 30.0;                  // RTKLIB pntpos
  double chi2_alpha = 0.001;               // fault detection significance (RTKLIB)
  // Our additions to GVINS, which has neither (GVINS estimator: GNSS factors without a loss
  // function, SPP without fault detection; ALGORITHMS.md): a chi-square + leave-one-out fault
  // exclusion pass after the sky mask, and a Huber loss on the window's GNSS factors.
  // Unset: the mode's default, off in gvins (the paper's baseline) and on in skygvins; set them
  // to run an ablation (e.g. gvins with both: what our additions give without the sky mask).
  std::optional<bool> fault_exclusion;
  std::optional<bool> robust_loss;
  double huber_whitened = 2.0;             // Huber threshold, sigmas of the whitened residual
  // With fault exclusion, once the window fuses tightly: every pseudorange of a new epoch is
  // tested against the window's prediction (antenna from the VIO state, clocks from the newest
  // fused epoch plus drift, a common offset removed by the median) and dropped beyond this many
  // sigmas (code sigma and the window's position sigma along the line of sight). In a canyon an
  // epoch has too few satellites for the snapshot chi-square test; the window predicts the range
  // to decimetres. 0 = off. 3 measured on seeds 1-3, 360 s (bench/table3/README.md, session 12):
  // skygvins-local street02 0.278 / 0.637 / 1.02 -> 0.238 / 0.371 / 0.657 m, otsu and ours within
  // -2..+1 % elsewhere; 2 cost 17 % on street03 seed 3 (otsu 0.096 -> 0.111 m).
  double innovation_gate_sigma = 3.0;
  double innovation_max_clock_age_s = 1.0;  // older newest fused epoch: no prediction, no test
  // Every mode, as GVINS: a constellation's receiver clock stays in the window's epochs once
  // measured and is chained (bias-drift factor) through epochs without its satellites
  // (GnssWindowOptions::chain_all_clocks). false: the chain breaks where the system is unseen.
  bool chain_all_clocks = true;
  double stale_after_s = 3.0;              // GNSS considered absent after this gap (sensor time)
  // After the three-step GNSS-VI initialization, put pseudorange/Doppler/clock factors into the
  // VIO window (tight coupling, GVINS). false: keep aligning the VIO trajectory loosely.
  bool tight_coupling = true;
};

struct SkyOptions {
  std::string method = "otsu";             // segmentation method name the sky module knows
  double max_image_offset_s = 0.25;        // nearest sky image must be within this of the epoch
  // Else the latest earlier image is reused with the current attitude if at most this old (a
  // 1 Hz sky camera then gates every 10 Hz GNSS epoch; must be >= max_image_offset_s).
  double max_mask_reuse_s = 1.0;
  // Back-projection test (sky module): a satellite is LOS if at least los_min_sky_fraction of
  // the (2r+1)^2 pixels around its projection are sky, r = neighbourhood_radius_px. Used as
  // given when attitude_sigma_deg = 0.
  int neighbourhood_radius_px = 3;
  double los_min_sky_fraction = 0.5;
  // Optional pixel margin from the attitude uncertainty (0 = off, the default): a satellite is
  // LOS only if every pixel within r = ceil(margin_sigmas * attitude_sigma * f) of its projection
  // is sky (f: the sky camera's focal length in px/rad; a rotation error moves a projection by at
  // most ~f * angle), otherwise NLOS. 0.15 deg x 3 is the converged VIO's attitude error on the
  // simulated street01 (back-projection error p99 4.4 px) -> r = 5 px. Measured (seed 1, 360 s):
  // NLOS recall 0.90 -> 0.95 but 4x more LOS rejected, and ATE 0.87 -> 1.62 m (street01),
  // 0.66 -> 1.26 m (street02): the satellites grazing roof edges along the street are the ones
  // that hold the height, so it stays off (bench/table3/README.md).
  double attitude_sigma_deg = 0.0;
  double margin_sigmas = 3.0;
  // Verdicts need a known attitude: a satellite whose projection has a 1-sigma pixel error above
  // this (from the estimate's rotation covariance: the VIO's body tilt/yaw and the yaw offset psi
  // of the GNSS-VI alignment, pushed through the fisheye's Jacobian) gets UNKNOWN and falls back
  // to the elevation mask; 0 = off. A car driving straight cannot tell roll/pitch from
  // accelerometer bias (README, VIO), so until its first turn the VIO's tilt is off by about
  // |b_a,horizontal| / g: street01 seed 90210 (|b_a,h| = 0.40 m/s^2) has 2.3-2.9 deg of tilt
  // error for 140 s, ~25 px at the sky camera, and the mask then calls LOS satellites NLOS.
  // 3 px = the LOS neighbourhood radius above: beyond it the pixel tested is not the satellite's.
  // There the VIO reports 5-6 px (then 3.5 px) of sigma until the turn at 140 s, 1.5-1.8 px after
  // (its covariance is overconfident early, conservative late; 3 px lies between). Measured
  // (360 s, skygvins-otsu): false NLOS 437 -> 96, NLOS precision 0.47 -> 0.77, recall 0.85 ->
  // 0.87, ATE 0.551 -> 0.470 m (gvins 0.514 m). Off by default (0): the same covariance keeps the
  // mask off for the first 1-2 minutes of every run (no NLOS verdict at all in a 60 s street01 run,
  // the demo or the dashboard), and street02 seed 1 measured worse with it (0.602 -> 0.670 m).
  // Enable with --set sky.max_attitude_sigma_px=3.
  double max_attitude_sigma_px = 0.0;
  camera::CameraParams camera = camera::ReferenceSkyFisheye();  // sky camera intrinsics
  // Rotation of the sky camera in the body (IMU) frame; default: optical axis up (camera z = body z).
  Eigen::Quaterniond q_b_sky = Eigen::Quaterniond::Identity();
};

struct ImuOptions {
  double rate_hz = 200.0;
  double gyro_noise = 1.7e-4;     // rad/s/sqrt(Hz)
  double accel_noise = 2.0e-3;    // m/s^2/sqrt(Hz)
  double gyro_walk = 1.9e-5;      // rad/s^2/sqrt(Hz)
  double accel_walk = 3.0e-3;     // m/s^3/sqrt(Hz)
  double gravity_m_s2 = 9.81;
  double max_gap_s = 0.1;         // never integrate across a larger gap
};

struct CameraOptions {
  camera::CameraParams camera;    // forward camera intrinsics; width 0 = not configured
  Eigen::Quaterniond q_b_c = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p_b_c = Eigen::Vector3d::Zero();
  double pixel_noise_px = 1.0;    // feature track noise sigma
};

struct EstimatorOptions {
  EstimatorMode mode = EstimatorMode::kSkyGvins;
  TimeNs reorder_window_ns = 100'000'000;     // inputs within 100 ms of the newest are re-sorted
  int max_buffered_inputs = 4096;              // reorder buffer bound (drop oldest when full)
  TimeNs max_clock_jump_ns = 10 * kNsPerSec;   // larger jumps of a sensor clock reset the estimator
  int window_size = 10;                        // keyframes in the sliding window
  // Solver iterations per window solve; unset: the mode's default (ResolveModeDefaults).
  // GNSS modes 30 (GVINS NUM_ITERATIONS is 8). Measured (street02 seed 1, first 140 s,
  // skygvins-otsu): 30 instead of 8 takes the 0.6 m height step at 130.8 s and most of the
  // -1.2 m height bias at 80-125 s away (ATE 0.909 -> 0.537 m): DOGLEG with 8 iterations does
  // not converge along the weak height + common-clock direction of a canyon. With Ceres' default
  // function tolerance 1e-6, 360 s skygvins-otsu, 8 iterations / 1e-4 -> 30 / 1e-6: street02
  // seed 1 0.621 -> 0.469 m, street01 seed 90210 0.624 -> 0.478 m (bench/table3/README.md).
  // vio mode: the VIO's own defaults (vio::VioOptions: 8 iterations, tolerance 1e-4), so
  // `skygvins run --mode vio` and bench/vio run the same solver. Key window_max_iterations.
  std::optional<int> window_max_iterations;
  // Relative cost decrease that ends a window solve early (vio::VioOptions::function_tolerance);
  // unset: 1e-6 in GNSS modes, the VIO's 1e-4 in vio mode. Key window_function_tolerance.
  std::optional<double> window_function_tolerance;
  // First-estimate Jacobians on the blocks of the marginalization prior, from this long after
  // (re)initialization on (vio::VioOptions::first_estimate_*; 0 s: from the first prior).
  // Keys window_first_estimates (true/false), window_first_estimate_delay_s.
  bool window_first_estimates = vio::VioOptions().first_estimate_jacobians;
  double window_first_estimate_delay_s = vio::VioOptions().first_estimate_delay_s;
  // Standard deviation (px at vio::VioOptions::focal_for_info) of a feature observation in the
  // window's reprojection factors; 0 = from the track noise (forward.pixel_noise_px, at least
  // 1 px). Key window_reprojection_sigma_px.
  double window_reprojection_sigma_px = 0.0;
  ImuOptions imu;
  CameraOptions forward;
  SkyOptions sky;
  GnssOptions gnss;
  // Antenna position in the body frame (lever arm), metres.
  Eigen::Vector3d p_b_antenna = Eigen::Vector3d::Zero();

  // True if usable; otherwise *why names the first bad field ("gnss.elevation_mask_deg = 95: ...").
  bool Validate(std::string* why) const;
};

// Parses "vio", "gvins", "skygvins" and the command's "skygvins-<method>" (sets sky.method).
bool ParseMode(std::string_view text, EstimatorOptions* options, std::string* why);

// The mode's defaults for every unset option (fault_exclusion, robust_loss, window solver): what
// the estimator runs.
EstimatorOptions ResolveModeDefaults(EstimatorOptions options);

// Sets one option from "key=value" (ablations and experiments from the command line). Keys:
// gnss.fault_exclusion, gnss.robust_loss (true/false/1/0/default), gnss.chain_all_clocks
// (true/false/1/0), gnss.huber_whitened,
// gnss.elevation_mask_deg, gnss.los_elevation_mask_deg, sky.neighbourhood_radius_px,
// sky.los_min_sky_fraction, sky.attitude_sigma_deg, sky.margin_sigmas, sky.max_attitude_sigma_px,
// sky.max_mask_reuse_s, sky.max_image_offset_s, window_max_iterations, window_function_tolerance
// (both also "default"), window_first_estimates (true/false), window_first_estimate_delay_s,
// window_reprojection_sigma_px.
// Unknown keys and bad values fail with *why naming the key; Validate() still checks ranges.
bool SetOption(std::string_view key_value, EstimatorOptions* options, std::string* why);

}  // namespace skygvins::fusion
