#include <cmath>
#include <sstream>

#include "estimator/vio/vio_options.h"
#include "estimator/vio/vio_types.h"

namespace skygvins::vio {

const char* ToString(InputError e) {
  switch (e) {
    case InputError::kOk: return "OK";
    case InputError::kNonFinite: return "NON_FINITE";
    case InputError::kOutOfOrder: return "OUT_OF_ORDER";
    case InputError::kDuplicate: return "DUPLICATE";
    case InputError::kBadTime: return "BAD_TIME";
    case InputError::kBadImage: return "BAD_IMAGE";
    case InputError::kNoCamera: return "NO_CAMERA";
    case InputError::kQueueFull: return "QUEUE_FULL";
    case InputError::kInvalidField: return "INVALID_FIELD";
  }
  return "UNKNOWN";
}

const char* ToString(VioState s) {
  switch (s) {
    case VioState::kWaitingForData: return "WAITING_FOR_DATA";
    case VioState::kInitializing: return "INITIALIZING";
    case VioState::kTracking: return "TRACKING";
  }
  return "UNKNOWN";
}

namespace {
bool Positive(double v) { return std::isfinite(v) && v > 0; }
bool NonNegativeFinite(double v) { return std::isfinite(v) && v >= 0; }
}  // namespace

bool VioOptions::IsValid(std::string* why) const {
  std::ostringstream e;
  auto fail = [&](const char* field, double value, const char* need) {
    e << "vio." << field << " = " << value << " (" << need << ")";
    if (why) *why = e.str();
    return false;
  };
  if (window_size < 4 || window_size > 50) return fail("window_size", window_size, "needs 4..50");
  if (!Positive(keyframe_parallax_px)) return fail("keyframe_parallax_px", keyframe_parallax_px, "needs > 0");
  if (keyframe_min_tracks < 0) return fail("keyframe_min_tracks", keyframe_min_tracks, "needs >= 0");
  if (!NonNegativeFinite(focal_for_info))
    return fail("focal_for_info", focal_for_info, "needs >= 0 (0 = from the camera model)");
  if (!Positive(reprojection_sigma_px)) return fail("reprojection_sigma_px", reprojection_sigma_px, "needs > 0");
  if (!Positive(cauchy_scale)) return fail("cauchy_scale", cauchy_scale, "needs > 0");
  if (!NonNegativeFinite(outlier_reprojection_px))
    return fail("outlier_reprojection_px", outlier_reprojection_px, "needs >= 0 (0 = off)");
  if (max_iterations < 1) return fail("max_iterations", max_iterations, "needs >= 1");
  if (!(function_tolerance > 0.0 && function_tolerance < 1.0))
    return fail("function_tolerance", function_tolerance, "needs to be in (0, 1)");
  if (!NonNegativeFinite(provider_covariance_period_s))
    return fail("provider_covariance_period_s", provider_covariance_period_s, "needs >= 0 (0 = after every solve)");
  if (!NonNegativeFinite(max_solver_time_s))
    return fail("max_solver_time_s", max_solver_time_s, "needs >= 0 (0 = no wall-clock budget)");
  if (!Positive(bias_reintegrate_acc)) return fail("bias_reintegrate_acc", bias_reintegrate_acc, "needs > 0");
  if (!Positive(bias_reintegrate_gyr)) return fail("bias_reintegrate_gyr", bias_reintegrate_gyr, "needs > 0");
  if (!Positive(max_imu_gap_s)) return fail("max_imu_gap_s", max_imu_gap_s, "needs > 0");
  if (!Positive(max_propagation_s)) return fail("max_propagation_s", max_propagation_s, "needs > 0");
  if (max_pending_frames < 1) return fail("max_pending_frames", max_pending_frames, "needs >= 1");
  if (!Positive(init_min_parallax_px)) return fail("init_min_parallax_px", init_min_parallax_px, "needs > 0");
  if (init_min_correspondences < 8) return fail("init_min_correspondences", init_min_correspondences, "needs >= 8");
  if (!NonNegativeFinite(init_acc_bias_sigma))
    return fail("init_acc_bias_sigma", init_acc_bias_sigma, "needs >= 0 (0 = no prior)");
  if (!NonNegativeFinite(init_max_scale_rel_sigma))
    return fail("init_max_scale_rel_sigma", init_max_scale_rel_sigma, "needs >= 0 (0 = no check)");
  if (!NonNegativeFinite(init_keyframe_parallax_px))
    return fail("init_keyframe_parallax_px", init_keyframe_parallax_px, "needs >= 0 (0 = keyframe_parallax_px)");
  if (!NonNegativeFinite(first_estimate_delay_s))
    return fail("first_estimate_delay_s", first_estimate_delay_s, "needs >= 0");
  if (!NonNegativeFinite(first_estimate_max_rotation_deg))
    return fail("first_estimate_max_rotation_deg", first_estimate_max_rotation_deg, "needs >= 0 (0 = never)");
  if (!NonNegativeFinite(first_estimate_max_velocity))
    return fail("first_estimate_max_velocity", first_estimate_max_velocity, "needs >= 0 (0 = never)");
  if (!Positive(init_max_speed)) return fail("init_max_speed", init_max_speed, "needs > 0");
  if (!(init_min_acc_excitation >= 0)) return fail("init_min_acc_excitation", init_min_acc_excitation, "needs >= 0");
  if (!q_b_c.coeffs().allFinite() || std::abs(q_b_c.norm() - 1.0) > 1e-6)
    return fail("q_b_c.norm", q_b_c.norm(), "needs a unit quaternion");
  if (!p_b_c.allFinite()) return fail("p_b_c", p_b_c.norm(), "needs finite values");
  if (!Positive(imu.acc_n)) return fail("imu.acc_n", imu.acc_n, "needs > 0");
  if (!Positive(imu.gyr_n)) return fail("imu.gyr_n", imu.gyr_n, "needs > 0");
  if (!Positive(imu.acc_w)) return fail("imu.acc_w", imu.acc_w, "needs > 0");
  if (!Positive(imu.gyr_w)) return fail("imu.gyr_w", imu.gyr_w, "needs > 0");
  if (!(imu.gravity > 9.0 && imu.gravity < 10.5)) return fail("imu.gravity", imu.gravity, "needs 9..10.5 m/s^2");
  if (front_end.max_features < 8) return fail("front_end.max_features", front_end.max_features, "needs >= 8");
  if (!(front_end.min_distance_px >= 0)) return fail("front_end.min_distance_px", front_end.min_distance_px, "needs >= 0");
  if (!Positive(front_end.ransac_threshold_px)) return fail("front_end.ransac_threshold_px", front_end.ransac_threshold_px, "needs > 0");
  if (front_end.klt_window < 3 || front_end.klt_window % 2 == 0) return fail("front_end.klt_window", front_end.klt_window, "needs odd >= 3");
  if (front_end.klt_pyramid_levels < 0 || front_end.klt_pyramid_levels > 8) return fail("front_end.klt_pyramid_levels", front_end.klt_pyramid_levels, "needs 0..8");
  if (!(front_end.corner_quality > 0 && front_end.corner_quality < 1)) return fail("front_end.corner_quality", front_end.corner_quality, "needs (0, 1)");
  if (front_end.reference_mode < 0 || front_end.reference_mode > 2)
    return fail("front_end.reference_mode", front_end.reference_mode, "needs 0 (off), 1 (translation) or 2 (affine)");
  if (front_end.reference_patch_px < 5 || front_end.reference_patch_px % 2 == 0)
    return fail("front_end.reference_patch_px", front_end.reference_patch_px, "needs odd >= 5");
  if (front_end.reference_max_age < 0)
    return fail("front_end.reference_max_age", front_end.reference_max_age, "needs >= 0 (0 = never)");
  if (!(front_end.reference_max_scale > 1.0 && std::isfinite(front_end.reference_max_scale)))
    return fail("front_end.reference_max_scale", front_end.reference_max_scale, "needs > 1");
  if (!(front_end.reference_min_zncc >= -1.0 && front_end.reference_min_zncc < 1.0))
    return fail("front_end.reference_min_zncc", front_end.reference_min_zncc, "needs -1 <= value < 1");
  if (!Positive(front_end.reference_max_correction_px))
    return fail("front_end.reference_max_correction_px", front_end.reference_max_correction_px, "needs > 0");
  if (front_end.epipolar_span_frames < 0)
    return fail("front_end.epipolar_span_frames", front_end.epipolar_span_frames, "needs >= 0 (0 = off)");
  if (!Positive(front_end.epipolar_threshold_px))
    return fail("front_end.epipolar_threshold_px", front_end.epipolar_threshold_px, "needs > 0");
  if (!Positive(failure.max_acc_bias)) return fail("failure.max_acc_bias", failure.max_acc_bias, "needs > 0");
  if (!Positive(failure.max_gyr_bias)) return fail("failure.max_gyr_bias", failure.max_gyr_bias, "needs > 0");
  if (!Positive(failure.max_translation_jump)) return fail("failure.max_translation_jump", failure.max_translation_jump, "needs > 0");
  if (!Positive(failure.max_z_jump)) return fail("failure.max_z_jump", failure.max_z_jump, "needs > 0");
  if (!Positive(failure.max_rotation_jump_deg)) return fail("failure.max_rotation_jump_deg", failure.max_rotation_jump_deg, "needs > 0");
  if (!(failure.min_visual_inlier_ratio >= 0 && failure.min_visual_inlier_ratio <= 1))
    return fail("failure.min_visual_inlier_ratio", failure.min_visual_inlier_ratio, "needs 0..1");
  if (failure.max_low_inlier_solves < 0)
    return fail("failure.max_low_inlier_solves", failure.max_low_inlier_solves, "needs >= 0 (0 = off)");
  if (failure.min_tracked_features < 0) return fail("failure.min_tracked_features", failure.min_tracked_features, "needs >= 0");
  return true;
}

}  // namespace skygvins::vio
