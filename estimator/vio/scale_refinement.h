#pragma once
// Inertial-only refinement of scale, gravity direction and accelerometer bias over the keyframes
// since initialization (the idea of ORB-SLAM3's inertial-only optimizations after its inertial
// initialization, Campos et al. 2021, Sec. V-B, here as one linear least squares): the visual
// trajectory is held fixed up to a scale s and a small world tilt, and every keyframe pair's
// pre-integrated Δp, Δv must be explained by it with velocities, one b_a (with a prior) and g.
// A window that started in constant acceleration cannot tell scale from tilt (the alignment's
// scale sigma is then 1-2); over a longer stretch with turns and speed changes it can.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "estimator/vio/preintegration.h"

namespace skygvins::vio {

struct ScaleRefinementInput {
  // Keyframe body poses in the world frame (z up), oldest first.
  std::vector<Eigen::Vector3d> p_w_b;
  std::vector<Eigen::Matrix3d> R_w_b;
  // pre[k] integrates from keyframe k-1 to k (pre[0] unused), bg[k] the gyroscope bias then.
  std::vector<const Preintegration*> pre;
  std::vector<Eigen::Vector3d> bg;
  Eigen::Vector3d ba_prior = Eigen::Vector3d::Zero();
  double ba_sigma = 0.2;  // m/s^2 per axis
  double gravity = 9.81;
};

struct ScaleRefinementResult {
  bool ok = false;
  std::string reason;
  double scale = 1.0;            // multiply positions (about any point) by it
  double scale_rel_sigma = 0.0;  // 1-sigma of scale / scale (residual-scaled covariance)
  Eigen::Matrix3d R_c = Eigen::Matrix3d::Identity();  // tilt correction (about world x and y)
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> v_w;  // velocities in the corrected world (R_c applied)
  double span_s = 0.0;
};

// Needs at least 4 keyframes. The corrected trajectory is p' = R_c s (p - c) + c for any c,
// R' = R_c R, v' = v_w, b_a' = ba.
ScaleRefinementResult RefineScale(const ScaleRefinementInput& in);

}  // namespace skygvins::vio
