#pragma once
// Plain input/output types of the VIO module (no Ceres, no OpenCV).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "estimator/common/time.h"

namespace skygvins::vio {

// One IMU sample in the body (IMU) frame: angular rate [rad/s], specific force [m/s^2].
struct ImuSample {
  TimeNs t_ns = 0;
  Eigen::Vector3d gyr_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d acc_b = Eigen::Vector3d::Zero();
};

// One tracked feature in one frame, in (distorted) pixels of the forward camera.
struct FeatureObservation {
  uint64_t id = 0;
  double u = 0.0;
  double v = 0.0;
};

// All tracks of one camera frame.
struct FeatureFrame {
  TimeNs t_ns = 0;
  std::vector<FeatureObservation> features;
};

// A borrowed 8-bit grayscale image (row-major, `stride` bytes per row).
struct GrayImageView {
  int width = 0;
  int height = 0;
  int stride = 0;
  const uint8_t* data = nullptr;
};

// Why an input was refused. Every refusal carries one of these and a message.
enum class InputError {
  kOk = 0,
  kNonFinite,    // NaN or Inf in a field
  kOutOfOrder,   // timestamp not after the previous one of the same sensor
  kDuplicate,    // same timestamp as the previous one of the same sensor
  kBadTime,      // zero/negative timestamp, or a jump beyond the configured maximum
  kBadImage,     // null data, bad size or stride
  kNoCamera,     // pixels given but no camera model configured
  kQueueFull,    // frame waits for IMU data that does not arrive (oldest dropped)
  kInvalidField, // a field out of its domain (e.g. duplicate feature id in one frame)
};
const char* ToString(InputError e);

struct InputStatus {
  InputError error = InputError::kOk;
  std::string message;  // names the field and value, empty when ok
  bool ok() const { return error == InputError::kOk; }
};

// Estimator state machine.
enum class VioState {
  kWaitingForData,  // no camera frame with IMU yet
  kInitializing,    // window filling / SfM / alignment not finished (see reasons)
  kTracking,        // sliding-window optimization running
};
const char* ToString(VioState s);

// One keyframe state of the window, world frame = gravity-aligned local frame (z up).
struct WindowState {
  TimeNs t_ns = 0;
  Eigen::Vector3d p_w_b = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();
};

// Latest pose, propagated with IMU samples after the last solve.
struct PoseEstimate {
  TimeNs t_ns = 0;
  bool valid = false;  // false while initializing, after a reset, or when propagated too long
  Eigen::Vector3d p_w_b = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();
  // Covariance of [δp_w (3), δθ_b (3)] (rotation error on the right, body frame). It is
  // relative to the oldest window keyframe (VIO cannot observe global position and yaw)
  // plus the IMU propagation since the newest keyframe.
  Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Identity();
};

// Timing and outcome of one window solve (wall clock and thread CPU time).
struct SolveTiming {
  TimeNs t_ns = 0;
  double build_ms = 0.0;     // problem construction
  double solve_ms = 0.0;     // ceres::Solve
  double marginalize_ms = 0.0;
  double total_ms = 0.0;     // whole frame processing, including front end bookkeeping
  double solve_cpu_ms = 0.0; // thread CPU time of ceres::Solve (robust to a loaded machine)
  double total_cpu_ms = 0.0; // thread CPU time of the whole frame processing
  int iterations = 0;
  bool usable = true;        // false: step rejected, previous estimate kept
  int num_features = 0;      // features with a depth in the problem
  // Fraction of reprojection residuals within 3 sigma after the solve (the rest is mostly
  // switched off by the robust loss); 1 when the window had none.
  double visual_inlier_ratio = 1.0;
  int outliers_removed = 0;  // features dropped after the solve (VioOptions::outlier_reprojection_px)
  double prior_gauge_leak = 0.0;  // after this frame's marginalization (see VioHealth)
};

// Health summary; `reasons` explains every non-tracking state and every reset.
struct VioHealth {
  VioState state = VioState::kWaitingForData;
  std::vector<std::string> reasons;  // current reasons (e.g. "too little parallax: 4.1 px < 10 px")
  int num_resets = 0;                // failure-triggered re-initializations so far
  std::string last_reset_reason;     // empty if none
  int rejected_imu = 0;
  int rejected_frames = 0;
  std::string last_rejection;        // message of the last rejected input
  int tracked_features = 0;          // in the newest frame
  int unusable_solves = 0;
  double visual_inlier_ratio = 1.0;
  int outliers_removed = 0;  // features dropped after the solve (VioOptions::outlier_reprojection_px)  // of the last solve (see SolveTiming)
  // Information of the marginalization prior along the 4 VIO gauge directions (position, yaw)
  // relative to its total, |H U| / |H| (0 for a consistent prior; grows when re-linearized
  // states give it spurious yaw information). -1: prior holds blocks of a factor provider.
  double prior_gauge_leak = 0.0;
  // Priors dropped because they referenced a block that is neither a window state nor a live
  // provider block (freed memory); the reason is in `reasons` of that solve and here.
  int stale_priors_dropped = 0;
  std::string last_stale_prior;
};

}  // namespace skygvins::vio
