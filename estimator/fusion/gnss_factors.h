#pragma once
// GNSS factors of the Sky-GVINS window (GVINS formulation, our own derivation), analytic Jacobians.
//
// A GNSS epoch at time t lies between keyframes i and j (ratio tau = (t - t_i)/(t_j - t_i)); the
// receiver antenna in the local world frame is interpolated linearly:
//   p_w(t) = (1 - tau)(p_i + R_i l) + tau (p_j + R_j l),   l = antenna lever arm in the body frame
//   v_w(t) = (1 - tau) v_i + tau v_j
// and mapped to ECEF with the yaw offset psi (rotation about the ENU up axis taking w into ENU)
// and the anchor (origin of w in ECEF):
//   p_ecef = anchor + R_ecef_enu Rz(psi) p_w(t),   v_ecef = R_ecef_enu Rz(psi) v_w(t)
// R_ecef_enu is evaluated at a fixed reference point given at construction (the coarse anchor);
// over a few kilometres its change is below 1e-3 rad and it is refreshed on re-anchoring.
//
// Pseudorange (metres, whitened by sigma):  r = (|s - p_ecef| + dt_sys - rho_corr) / sigma
// Doppler (range rate, m/s):                r = (e.(v_s - v_ecef) + ddt - rr_corr) / sigma
// where rho_corr / rr_corr are corrected for satellite clock, TGD, ionosphere, troposphere and
// Sagnac (the satellite position is already rotated to the reception-time ECEF frame).
//
// Parameter blocks (VIO's layout): pose [p (3), q (x y z w)] with a right-perturbation tangent,
// speed-bias [v, ba, bg] (9), psi (1), anchor_ecef (3), clock bias of the satellite's system (1, m),
// clock drift (1, m/s). Jacobians are w.r.t. the ambient parameters such that J * PlusJacobian
// equals the tangent Jacobian.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <ceres/sized_cost_function.h>

#include "estimator/fusion/gnss_frontend.h"

namespace skygvins::fusion {

// d(q (x) Exp(dtheta)) / d dtheta at 0 for q = (x, y, z, w), and its pseudo-inverse 4 M^T.
Eigen::Matrix<double, 4, 3> QuaternionPlusJacobian(const double* q_xyzw);

class PseudorangeFactor final : public ceres::SizedCostFunction<1, 7, 7, 1, 3, 1> {
 public:
  PseudorangeFactor(const GnssMeasurement& m, double tau, const Eigen::Vector3d& lever_arm_b,
                    const Eigen::Matrix3d& R_ecef_enu);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector3d sat_p_;
  double rho_;
  double inv_sigma_;
  double tau_;
  Eigen::Vector3d lever_;
  Eigen::Matrix3d R_ecef_enu_;
};

class DopplerFactor final : public ceres::SizedCostFunction<1, 7, 9, 7, 9, 1, 3, 1> {
 public:
  DopplerFactor(const GnssMeasurement& m, double tau, const Eigen::Vector3d& lever_arm_b,
                const Eigen::Matrix3d& R_ecef_enu);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector3d sat_p_, sat_v_;
  double rr_;
  double inv_sigma_;
  double tau_;
  Eigen::Vector3d lever_;
  Eigen::Vector3d omega_;  // body angular rate at the epoch (GnssMeasurement::omega_b)
  Eigen::Matrix3d R_ecef_enu_;
};

// Receiver clock: bias-drift consistency between consecutive epochs k and k+1,
//   r = (dt_{k+1} - dt_k - 0.5 (d_k + d_{k+1}) dT) / sigma_dt,
// blocks dt_k (1), dt_{k+1} (1), d_k (1), d_{k+1} (1).
class ClockBiasDriftFactor final : public ceres::SizedCostFunction<1, 1, 1, 1, 1> {
 public:
  ClockBiasDriftFactor(double dt_s, double sigma_m);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  double dt_;
  double inv_sigma_;
};

// Drift smoothness r = (d_{k+1} - d_k) / (sigma_ddt * sqrt(dT)) (GVINS sigma_ddt 0.1 m/s/sqrt(s)).
class ClockDriftSmoothnessFactor final : public ceres::SizedCostFunction<1, 1, 1> {
 public:
  ClockDriftSmoothnessFactor(double dt_s, double sigma_ddt);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  double inv_sigma_;
};

}  // namespace skygvins::fusion
