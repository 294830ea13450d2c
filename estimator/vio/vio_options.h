#pragma once
// Configuration of the VIO module: a plain struct with defaults and a validator.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

namespace skygvins::vio {

// Continuous-time IMU noise densities (Kalibr convention: a sample at rate f has standard
// deviation n * sqrt(f)). Defaults: ADIS16448 datasheet values as in the EuRoC/Kalibr
// imu.yaml, inflated x2 for unmodelled effects (a common practice with Kalibr values).
struct ImuNoise {
  double acc_n = 4.0e-3;   // m/s^2/sqrt(Hz)    (EuRoC 2.0e-3)
  double gyr_n = 3.4e-4;   // rad/s/sqrt(Hz)    (EuRoC 1.7e-4)
  double acc_w = 6.0e-3;   // m/s^3/sqrt(Hz)    (EuRoC 3.0e-3) bias random walk
  double gyr_w = 3.8e-5;   // rad/s^2/sqrt(Hz)  (EuRoC 1.9e-5)
  double gravity = 9.81;   // m/s^2 magnitude
};

// Front end (image tracking) parameters; the defaults are GVINS/VINS-Mono's.
struct FrontEndOptions {
  int max_features = 150;          // GVINS feature_tracker max_cnt
  double min_distance_px = 30.0;   // GVINS min_dist
  double ransac_threshold_px = 1.0;  // GVINS F_threshold
  int klt_window = 21;             // VINS-Mono cv::Size(21,21)
  int klt_pyramid_levels = 3;      // VINS-Mono maxLevel
  double corner_quality = 0.01;    // goodFeaturesToTrack qualityLevel (VINS-Mono)
  // Drift control (issue 5). Frame-to-frame KLT re-takes its template every frame, so its
  // sub-pixel errors add up along a track (front_end_accuracy, road patches: 0.42 px after 1
  // frame, 2.2 px after 10; +1.6 % flow bias per step, which the VIO reads as a scale error).
  // With a reference, each frame-to-frame result is only a prediction that is refined against the
  // patch the feature had where it was detected (or last re-anchored); errors no longer add up.
  // 0 = off (frame to frame only, VINS-Mono), 1 = translation-only refinement, 2 = affine warp
  // (inverse compositional image alignment, Baker & Matthews 2004), which also follows the
  // perspective stretch of road patches under forward motion. Mode 2 with the defaults below,
  // front_end_accuracy s1 30-60 s, road drift median at age 10: street03 2.01 -> 0.58 px, bridge01
  // 2.25 -> 0.45 px; VIO from images, 150 s s1 (bench/vio_images): street03 2.55 -> 0.50 % of
  // distance, bridge01 1.38 -> 0.26 %.
  // Off by default: on a pure sub-pixel shift of synthetic images its p95 error is 0.18 px (the
  // affine part fits the blur of bilinear interpolation), above the 0.1 px the KLT meets.
  int reference_mode = 0;
  // Odd side of the reference patch: 31 and 21 drift alike on rendered road (street03 age 10: 0.58,
  // 0.52 px), 15 more; 31 was the best of the three in VIO from images (150 s s1, street03 /
  // bridge01: 0.50 / 0.26 %; 21: 0.26 / 0.65 %).
  int reference_patch_px = 31;
  // A feature is re-anchored on the current frame (new reference patch at its refined position)
  // after this many frames (0 = never) ...
  int reference_max_age = 0;
  // ... when the affine warp stretches or shrinks the patch by more than this factor ...
  double reference_max_scale = 2.0;
  // The refinement fails when it leaves the image, does not converge, ends with a zero-mean
  // normalized correlation below reference_min_zncc, or moves the KLT prediction further than
  // reference_max_correction_px.
  double reference_min_zncc = 0.8;
  double reference_max_correction_px = 2.0;
  // Where the refinement fails: true = the feature is dropped (its track ends), false = the
  // frame-to-frame result is kept and re-anchored (one frame-to-frame step of drift).
  // Dropping: street03 150 s 0.70 -> 0.50 %, bridge01 0.47 -> 0.26 % (patch 31).
  bool reference_drop_failed = true;
  bool subpixel_corners = false;   // cv::cornerSubPix on new corners (5x5 window)
  // Long-baseline epipolar test (issue 5, depth-edge corners). A corner where a nearer surface
  // occludes a farther one is no fixed 3D point: it slides along the occluding contour by a fraction
  // of a pixel per frame, within the frame-to-frame RANSAC's 1 px, but the slide adds up. Every frame,
  // a fundamental-matrix RANSAC between this frame and the one epipolar_span_frames back (tracks alive
  // in both, undistorted to the virtual 460 px pinhole as the frame-to-frame RANSAC) drops the tracks
  // further than epipolar_threshold_px from their epipolar line; the corner may be detected again as a
  // new feature (hiding it instead was worse, 3 of 3 s1 runs). 0 = off (the default).
  // Span 5, 1 px, front_end_accuracy 30-60 s: observations in depth-edge tracks whose best 3D point
  // fits worse than 2 px, street01 s1 11.2 -> 3.9 %, bridge01 s1 4.8 -> 0.7 %; it also ends 7-28 % of
  // the background tracks that live 5 frames (bridge01). VIO from images, 300 s, images/tracks ATE
  // (bench/vio/README.md, session 10): mean of 9 runs 3.11 -> 2.48x, better on 7 of 9; worse on
  // bridge01 s90210 (1.49 -> 2.10x) and street03 s90210 (0.70 -> 0.78x), hence off.
  int epipolar_span_frames = 0;
  double epipolar_threshold_px = 1.0;
};

// Failure detection bounds (GVINS estimator.cpp failureDetection).
struct FailureOptions {
  double max_acc_bias = 2.5;        // m/s^2
  double max_gyr_bias = 1.0;        // rad/s
  double max_translation_jump = 5.0;  // m between consecutive solves
  double max_z_jump = 1.0;          // m
  double max_rotation_jump_deg = 50.0;
  int min_tracked_features = 2;     // tracked with depth in the newest frame (VINS-Mono: 2)
  // IMU-only runaway: the window keeps solving but the robust loss has switched most visual
  // residuals off. Failure when fewer than min_visual_inlier_ratio of them are within 3 sigma
  // for max_low_inlier_solves consecutive solves (0 = check off).
  double min_visual_inlier_ratio = 0.3;
  int max_low_inlier_solves = 10;
};

struct VioOptions {
  int window_size = 10;             // keyframes (window holds window_size + 1 states)
  double keyframe_parallax_px = 10.0;  // GVINS MIN_PARALLAX
  int keyframe_min_tracks = 20;     // fewer tracked features than this -> keyframe (VINS-Mono)
  // Focal length (px) that converts pixel thresholds and the pixel sigma to the normalized
  // plane: VINS-Mono's nominal FOCAL_LENGTH 460 for every camera (default), or 0 = the camera's
  // own focal length at the image centre (420 px on the simulated camera; one 300 s street01
  // run diverged with it, so it is not the default until VIO robustness is fixed).
  double focal_for_info = 460.0;
  double reprojection_sigma_px = 1.5;  // VINS-Mono sqrt_info = FOCAL_LENGTH / 1.5
  double cauchy_scale = 1.0;        // robust loss on vision (GVINS)
  // After each usable solve, drop the features whose mean reprojection error (pixels at
  // focal_for_info) exceeds this, as VINS-Mono's outliersRejection (3 px); the front end keeps
  // tracking them and they come back as new features. 0 = off (default).
  double outlier_reprojection_px = 0.0;
  int max_iterations = 8;           // GVINS
  // Stop a window solve once an iteration lowers the cost by less than this fraction (Ceres
  // function_tolerance; its default 1e-6 kept every solve at max_iterations). 1e-4 halves the
  // iterations (7.8 -> 4.3 per solve on street01) with no loss of accuracy over the 12-run VIO
  // bench (bench/vio/README.md).
  double function_tolerance = 1e-4;
  // Wall-clock budget per window solve. 0 (default) = none: the solve is capped by
  // max_iterations only, so a run is reproducible and independent of machine load. A real-time
  // deployment may set GVINS's 0.04 s; results then depend on CPU load.
  double max_solver_time_s = 0.0;
  // Joint covariance of the newest state with the providers' blocks (fusion: the global
  // position's marginal) at most once per this much data time, because it costs a full
  // Jacobian evaluation and a dense factorization; 0 = after every solve.
  double provider_covariance_period_s = 1.0;
  // First-estimate Jacobians also for the providers' blocks in the prior (anchor, yaw offset,
  // clocks) and for the providers' factors on every block in the prior. Off: measured neutral
  // (360 s seed 1, ATE street01 gvins 0.305 -> 0.305, otsu 0.218 -> 0.220, street02 gvins
  // 0.665 -> 0.635, otsu 0.291 -> 0.304 m; NEES 22 -> 17, 12 -> 10, 45 -> 38, 6 -> 7) at ~5 % CPU.
  bool provider_first_estimates = false;
  double bias_reintegrate_acc = 0.10;  // re-integrate when |Δba| exceeds (VINS-Mono repropagate)
  double bias_reintegrate_gyr = 0.01;  // rad/s
  double max_imu_gap_s = 0.5;       // never integrate across a longer gap (reset instead)
  double max_propagation_s = 2.0;   // latest pose invalid when propagated longer than this
  int max_pending_frames = 20;      // frames waiting for IMU before the oldest is dropped
  double init_min_parallax_px = 30.0;  // SfM relative-pose parallax (VINS-Mono relativePose)
  int init_min_correspondences = 20;   // VINS-Mono relativePose
  double init_min_acc_excitation = 0.25;  // m/s^2 std of mean accelerations (VINS-Mono)
  // Prior (per-axis sigma, m/s^2) on the accelerometer bias at initialization, kept in the
  // marginalization prior; 0 = none (VINS-Mono). Without it a vehicle driving straight leaves
  // roll/pitch vs. accelerometer bias unobservable and the window drifts along it (street01 s1:
  // 6 deg pitch error for 140 s, 27 m of height). 0.2 m/s^2 ~ 20 mg, a MEMS turn-on bias bound;
  // ORB-SLAM3 (Campos et al. 2021) likewise puts a prior on b_a in its inertial initialization.
  double init_acc_bias_sigma = 0.2;
  // Alignment plausibility: reject (and retry on the next frame) when the scale's relative
  // standard deviation from the alignment's least squares exceeds this (0 = no check), or
  // when a window velocity exceeds init_max_speed (m/s).
  double init_max_scale_rel_sigma = 0.0;
  double init_max_speed = 70.0;  // m/s, ~250 km/h: above any road vehicle
  // Keyframe parallax while initializing (0 = keyframe_parallax_px): a larger value spreads
  // the initial window over more time, so that the alignment sees more acceleration.
  double init_keyframe_parallax_px = 0.0;
  // First-estimate Jacobians (first_estimates.h) for every factor on a block of the prior.
  // 12-run bench (bench/vio/README.md, 300 s, 3 scenarios x 4 seeds, tolerance 1e-4): with FEJ
  // from 15 s on, all 12 runs within 0.5 % of distance (worst 0.415 %, bridge01 seed 90210);
  // without, street03 seed 777 drifts to 0.899 % (the prior's relinearized scale/tilt).
  bool first_estimate_jacobians = true;
  // ... from this long after (re)initialization on: until then the window is still correcting
  // the alignment's scale and tilt, and first estimates taken there would freeze their errors.
  double first_estimate_delay_s = 15.0;
  // ... and re-taken for a block whose estimate has moved further than this from it (0 = never).
  double first_estimate_max_rotation_deg = 0.0;
  double first_estimate_max_velocity = 0.0;  // m/s
  bool compute_covariance = true;   // pose covariance of the newest keyframe after every solve
  // Camera extrinsics: camera in body (IMU) frame.
  Eigen::Quaterniond q_b_c = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p_b_c = Eigen::Vector3d::Zero();
  ImuNoise imu;
  FrontEndOptions front_end;
  FailureOptions failure;

  // Returns true if valid; otherwise fills `why` with the offending field and value.
  bool IsValid(std::string* why) const;
};

}  // namespace skygvins::vio
