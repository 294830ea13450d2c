#include "estimator/fusion/gnss_factors.h"

#include <cmath>

namespace skygvins::fusion {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Eigen::Matrix3d RotZ(double psi) { return Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

// Ambient (1x7) Jacobian from the tangent one [d/dp (3), d/dtheta (3)].
void PoseAmbient(const Eigen::Matrix<double, 1, 3>& jp, const Eigen::Matrix<double, 1, 3>& jth, const double* q,
                 double* out) {
  Eigen::Map<Eigen::Matrix<double, 1, 7>> J(out);
  J.head<3>() = jp;
  J.tail<4>() = 4.0 * jth * QuaternionPlusJacobian(q).transpose();
}

struct Interp {
  Eigen::Vector3d p_w;
  Eigen::Matrix3d R_i, R_j;
};

Interp Antenna(const double* pose_i, const double* pose_j, double tau, const Eigen::Vector3d& l) {
  Interp o;
  const Eigen::Map<const Eigen::Vector3d> p_i(pose_i), p_j(pose_j);
  o.R_i = Eigen::Map<const Eigen::Quaterniond>(pose_i + 3).normalized().toRotationMatrix();
  o.R_j = Eigen::Map<const Eigen::Quaterniond>(pose_j + 3).normalized().toRotationMatrix();
  o.p_w = (1.0 - tau) * (p_i + o.R_i * l) + tau * (p_j + o.R_j * l);
  return o;
}

}  // namespace

Eigen::Matrix<double, 4, 3> QuaternionPlusJacobian(const double* q) {
  // q (x) [0.5 dtheta, 1]: vector part w/2 dtheta + v x dtheta / 2, scalar -v.dtheta / 2.
  const Eigen::Vector3d v(q[0], q[1], q[2]);
  const double w = q[3];
  Eigen::Matrix<double, 4, 3> M;
  M.topRows<3>() = 0.5 * (w * Eigen::Matrix3d::Identity() + Skew(v));
  M.row(3) = -0.5 * v.transpose();
  return M;
}

// ------------------------------------------------------------------ pseudorange

PseudorangeFactor::PseudorangeFactor(const GnssMeasurement& m, double tau, const Eigen::Vector3d& lever_arm_b,
                                     const Eigen::Matrix3d& R_ecef_enu)
    : sat_p_(m.sat_p_ecef),
      rho_(m.pseudorange_m),
      inv_sigma_(1.0 / m.pr_sigma_m),
      tau_(tau),
      lever_(lever_arm_b),
      R_ecef_enu_(R_ecef_enu) {}

bool PseudorangeFactor::Evaluate(double const* const* x, double* residuals, double** jacobians) const {
  const double* pose_i = x[0];
  const double* pose_j = x[1];
  const double psi = x[2][0];
  const Eigen::Map<const Eigen::Vector3d> anchor(x[3]);
  const double dt = x[4][0];
  const Interp a = Antenna(pose_i, pose_j, tau_, lever_);
  const Eigen::Matrix3d Rz = RotZ(psi);
  const Eigen::Matrix3d A = R_ecef_enu_ * Rz;
  const Eigen::Vector3d p_e = anchor + A * a.p_w;
  const Eigen::Vector3d d = sat_p_ - p_e;
  const double range = d.norm();
  if (!(range > 1.0) || !std::isfinite(range)) return false;
  const Eigen::Vector3d u = d / range;
  residuals[0] = (range + dt - rho_) * inv_sigma_;
  if (!jacobians) return true;
  const Eigen::Matrix<double, 1, 3> dr_dpe = -u.transpose() * inv_sigma_;
  if (jacobians[0]) {
    const Eigen::Matrix<double, 1, 3> jp = dr_dpe * A * (1.0 - tau_);
    const Eigen::Matrix<double, 1, 3> jth = -dr_dpe * A * (1.0 - tau_) * a.R_i * Skew(lever_);
    PoseAmbient(jp, jth, pose_i + 3, jacobians[0]);
  }
  if (jacobians[1]) {
    const Eigen::Matrix<double, 1, 3> jp = dr_dpe * A * tau_;
    const Eigen::Matrix<double, 1, 3> jth = -dr_dpe * A * tau_ * a.R_j * Skew(lever_);
    PoseAmbient(jp, jth, pose_j + 3, jacobians[1]);
  }
  if (jacobians[2]) jacobians[2][0] = (dr_dpe * R_ecef_enu_ * Rz * Skew(Eigen::Vector3d::UnitZ()) * a.p_w).value();
  if (jacobians[3]) {
    Eigen::Map<Eigen::Matrix<double, 1, 3>> J(jacobians[3]);
    J = dr_dpe;
  }
  if (jacobians[4]) jacobians[4][0] = inv_sigma_;
  return true;
}

// ------------------------------------------------------------------ Doppler

DopplerFactor::DopplerFactor(const GnssMeasurement& m, double tau, const Eigen::Vector3d& lever_arm_b,
                             const Eigen::Matrix3d& R_ecef_enu)
    : sat_p_(m.sat_p_ecef),
      sat_v_(m.sat_v_ecef),
      rr_(m.range_rate_mps),
      inv_sigma_(1.0 / m.rr_sigma_mps),
      tau_(tau),
      lever_(lever_arm_b),
      omega_(m.omega_b),
      R_ecef_enu_(R_ecef_enu) {}

bool DopplerFactor::Evaluate(double const* const* x, double* residuals, double** jacobians) const {
  const double* pose_i = x[0];
  const double* sb_i = x[1];
  const double* pose_j = x[2];
  const double* sb_j = x[3];
  const double psi = x[4][0];
  const Eigen::Map<const Eigen::Vector3d> anchor(x[5]);
  const double ddt = x[6][0];
  const Interp a = Antenna(pose_i, pose_j, tau_, lever_);
  // Antenna velocity: body velocity plus the lever arm's rotation, R (omega x l), interpolated
  // as the position is.
  const Eigen::Vector3d wl = omega_.cross(lever_);
  const Eigen::Vector3d v_w = (1.0 - tau_) * (Eigen::Map<const Eigen::Vector3d>(sb_i) + a.R_i * wl) +
                              tau_ * (Eigen::Map<const Eigen::Vector3d>(sb_j) + a.R_j * wl);
  const Eigen::Matrix3d Rz = RotZ(psi);
  const Eigen::Matrix3d A = R_ecef_enu_ * Rz;
  const Eigen::Vector3d p_e = anchor + A * a.p_w;
  const Eigen::Vector3d v_e = A * v_w;
  const Eigen::Vector3d d = sat_p_ - p_e;
  const double range = d.norm();
  if (!(range > 1.0) || !std::isfinite(range)) return false;
  const Eigen::Vector3d u = d / range;
  const Eigen::Vector3d dv = sat_v_ - v_e;
  residuals[0] = (u.dot(dv) + ddt - rr_) * inv_sigma_;
  if (!jacobians) return true;
  // d r / d p_e through the line of sight: -(dv^T (I - u u^T)) / range.
  const Eigen::Matrix<double, 1, 3> g =
      -(dv.transpose() * (Eigen::Matrix3d::Identity() - u * u.transpose())) / range * inv_sigma_;
  const Eigen::Matrix<double, 1, 3> dr_dve = -u.transpose() * inv_sigma_;
  if (jacobians[0]) {
    const Eigen::Matrix<double, 1, 3> jp = g * A * (1.0 - tau_);
    const Eigen::Matrix<double, 1, 3> jth =
        -(g * A * a.R_i * Skew(lever_) + dr_dve * A * a.R_i * Skew(wl)) * (1.0 - tau_);
    PoseAmbient(jp, jth, pose_i + 3, jacobians[0]);
  }
  if (jacobians[1]) {
    Eigen::Map<Eigen::Matrix<double, 1, 9>> J(jacobians[1]);
    J.setZero();
    J.head<3>() = dr_dve * A * (1.0 - tau_);
  }
  if (jacobians[2]) {
    const Eigen::Matrix<double, 1, 3> jp = g * A * tau_;
    const Eigen::Matrix<double, 1, 3> jth = -(g * A * a.R_j * Skew(lever_) + dr_dve * A * a.R_j * Skew(wl)) * tau_;
    PoseAmbient(jp, jth, pose_j + 3, jacobians[2]);
  }
  if (jacobians[3]) {
    Eigen::Map<Eigen::Matrix<double, 1, 9>> J(jacobians[3]);
    J.setZero();
    J.head<3>() = dr_dve * A * tau_;
  }
  if (jacobians[4]) {
    const Eigen::Matrix3d dA = R_ecef_enu_ * Rz * Skew(Eigen::Vector3d::UnitZ());
    jacobians[4][0] = (g * dA * a.p_w).value() + (dr_dve * dA * v_w).value();
  }
  if (jacobians[5]) {
    Eigen::Map<Eigen::Matrix<double, 1, 3>> J(jacobians[5]);
    J = g;
  }
  if (jacobians[6]) jacobians[6][0] = inv_sigma_;
  return true;
}

// ------------------------------------------------------------------ clock

ClockBiasDriftFactor::ClockBiasDriftFactor(double dt_s, double sigma_m) : dt_(dt_s), inv_sigma_(1.0 / sigma_m) {}

bool ClockBiasDriftFactor::Evaluate(double const* const* x, double* residuals, double** jacobians) const {
  residuals[0] = (x[1][0] - x[0][0] - 0.5 * (x[2][0] + x[3][0]) * dt_) * inv_sigma_;
  if (jacobians) {
    if (jacobians[0]) jacobians[0][0] = -inv_sigma_;
    if (jacobians[1]) jacobians[1][0] = inv_sigma_;
    if (jacobians[2]) jacobians[2][0] = -0.5 * dt_ * inv_sigma_;
    if (jacobians[3]) jacobians[3][0] = -0.5 * dt_ * inv_sigma_;
  }
  return true;
}

ClockDriftSmoothnessFactor::ClockDriftSmoothnessFactor(double dt_s, double sigma_ddt)
    : inv_sigma_(1.0 / (sigma_ddt * std::sqrt(std::max(dt_s, 1e-3)))) {}

bool ClockDriftSmoothnessFactor::Evaluate(double const* const* x, double* residuals, double** jacobians) const {
  residuals[0] = (x[1][0] - x[0][0]) * inv_sigma_;
  if (jacobians) {
    if (jacobians[0]) jacobians[0][0] = -inv_sigma_;
    if (jacobians[1]) jacobians[1][0] = inv_sigma_;
  }
  return true;
}

}  // namespace skygvins::fusion
