#pragma once
// Visual-inertial alignment (VINS-Mono / Qin & Shen 2017): from up-to-scale camera poses
// and IMU pre-integrations, solve the gyroscope bias, then velocities, gravity and metric
// scale by linear least squares, then refine gravity on its sphere.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "estimator/vio/preintegration.h"

namespace skygvins::vio {

struct AlignmentResult {
  bool ok = false;
  std::string reason;
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();      // gyroscope bias
  Eigen::Vector3d g_l = Eigen::Vector3d::Zero();     // gravity reaction (up) in the SfM frame
  double scale = 0.0;
  std::vector<Eigen::Vector3d> v_b;                  // velocity of each frame in its body frame
  double acc_excitation = 0.0;                       // std of mean accelerations [m/s^2]
  // Standard deviation of the scale from the final linear solve (residual variance times the
  // inverse normal matrix), relative to the scale: how well the window observes it.
  double scale_rel_sigma = 0.0;
};

// R_l_b / p_l_c: SfM poses of body rotation and camera position in the reference frame.
// pre[k] integrates from frame k-1 to frame k (pre[0] unused); they are re-propagated
// with the estimated gyroscope bias (accelerometer bias zero).
AlignmentResult AlignVisualInertial(const std::vector<Eigen::Matrix3d>& R_l_b,
                                    const std::vector<Eigen::Vector3d>& p_l_c,
                                    const Eigen::Vector3d& p_b_c,
                                    const std::vector<Preintegration*>& pre,
                                    const Eigen::Vector3d& bg_prior, double gravity);

}  // namespace skygvins::vio
