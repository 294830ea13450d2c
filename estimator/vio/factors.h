#pragma once
// Ceres pieces of the VIO window (internal to estimator/vio, also used by tests and by
// fusion when it builds marginalization terms): the pose manifold, the IMU factor and
// the inverse-depth reprojection factor.
#include <ceres/ceres.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>

#include "estimator/vio/preintegration.h"

namespace skygvins::vio {

// Pose block [p (3), q (x, y, z, w)], tangent [δp (3), δθ (3)], x ⊞ δ = (p + δp, q ⊗ Exp(δθ)).
class PoseManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 7; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

// 7x6 d(x ⊞ δ)/dδ at δ = 0, and its left pseudo-inverse (6x7) for a unit quaternion.
Eigen::Matrix<double, 7, 6> PosePlusJacobian(const double* x);
Eigen::Matrix<double, 6, 7> PosePlusJacobianPinv(const double* x);

// IMU pre-integration factor between states i and j: residual 15, blocks
// pose_i (7), speed_bias_i (9), pose_j (7), speed_bias_j (9). Weighted by the inverse
// square root of the pre-integration covariance. Jacobians by automatic differentiation.
// The Preintegration must outlive the cost function's evaluations.
ceres::CostFunction* CreateImuFactor(const Preintegration* preintegration);

// Inverse-depth reprojection of a feature first seen at state i (normalized bearing
// pt_i, z = 1) into state j (observed normalized pt_j). Residual 2 (normalized plane
// times sqrt_info), blocks pose_i (7), pose_j (7), inverse depth (1). Analytic Jacobians.
class ProjectionFactor final : public ceres::SizedCostFunction<2, 7, 7, 1> {
 public:
  ProjectionFactor(const Eigen::Vector3d& pt_i, const Eigen::Vector3d& pt_j,
                   const Eigen::Quaterniond& q_b_c, const Eigen::Vector3d& p_b_c,
                   double sqrt_info);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector3d pt_i_, pt_j_;
  Eigen::Matrix3d R_b_c_;
  Eigen::Vector3d p_b_c_;
  double sqrt_info_;
};

}  // namespace skygvins::vio

namespace skygvins::vio {

// Prior on the accelerometer bias of one speed-bias block [v, b_a, b_g] (9): residual 3,
// (b_a - ba0) / sigma. Used once at initialization: a monocular window driven along a
// straight line cannot tell a roll/pitch error from an accelerometer bias (the specific
// force only sees R^T g + b_a), so without it the solver wanders along that direction.
ceres::CostFunction* CreateAccBiasPriorFactor(const Eigen::Vector3d& ba0, double sigma);

// Gauge of a window without a marginalization prior: pins position (3) and yaw about world z
// (1) of one pose block at (p_ref, yaw of q_ref) with weight `sqrt_info`, and leaves roll and
// pitch free (fixing the whole pose would also fix the initial tilt). Residual 4.
ceres::CostFunction* CreatePositionYawGaugeFactor(const Eigen::Vector3d& p_ref,
                                                  const Eigen::Quaterniond& q_ref, double sqrt_info);

}  // namespace skygvins::vio
