#include "estimator/vio/preintegration.h"

#include <cmath>

namespace skygvins::vio {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Eigen::Quaterniond QuatExp(const Eigen::Vector3d& theta) {
  const double angle = theta.norm();
  if (angle < 1e-12) {
    Eigen::Quaterniond q(1.0, 0.5 * theta.x(), 0.5 * theta.y(), 0.5 * theta.z());
    return q.normalized();
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, theta / angle));
}

Preintegration::Preintegration(const Eigen::Vector3d& acc0, const Eigen::Vector3d& gyr0,
                               const Eigen::Vector3d& ba, const Eigen::Vector3d& bg,
                               const ImuNoise& noise)
    : noise_(noise), acc0_first_(acc0), gyr0_first_(gyr0), acc0_(acc0), gyr0_(gyr0),
      acc1_(acc0), gyr1_(gyr0), ba_(ba), bg_(bg) {
  // Noise is given as continuous-time densities; the per-step covariance is built in Step().
  noise_cov_.setZero();
}

void Preintegration::Push(double dt, const Eigen::Vector3d& acc, const Eigen::Vector3d& gyr) {
  if (!(dt > 0.0)) return;  // equal timestamps carry no motion (and would divide by zero)
  dts_.push_back({dt, acc, gyr});
  Step(dt, acc, gyr);
}

void Preintegration::Step(double dt, const Eigen::Vector3d& acc1, const Eigen::Vector3d& gyr1) {
  acc1_ = acc1;
  gyr1_ = gyr1;
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d a0 = acc0_ - ba_;
  const Eigen::Vector3d a1 = acc1_ - ba_;
  const Eigen::Vector3d w = 0.5 * (gyr0_ + gyr1_) - bg_;
  const Eigen::Matrix3d R0 = delta_q_.toRotationMatrix();
  const Eigen::Quaterniond q1 = (delta_q_ * QuatExp(w * dt)).normalized();
  const Eigen::Matrix3d R1 = q1.toRotationMatrix();
  const Eigen::Vector3d acc_mid = 0.5 * (R0 * a0 + R1 * a1);
  const Eigen::Vector3d p1 = delta_p_ + delta_v_ * dt + 0.5 * acc_mid * dt * dt;
  const Eigen::Vector3d v1 = delta_v_ + acc_mid * dt;

  // Linearized error-state transition of the mid-point step (own derivation, right
  // perturbation of Δq): x_{k+1} = F x_k + V n.
  const Eigen::Matrix3d Sa0 = Skew(a0), Sa1 = Skew(a1), Sw = Skew(w);
  const Eigen::Matrix3d Fr = I - Sw * dt;
  Mat15 F = Mat15::Zero();
  F.block<3, 3>(kP, kP) = I;
  F.block<3, 3>(kP, kR) = -0.25 * R0 * Sa0 * dt * dt - 0.25 * R1 * Sa1 * Fr * dt * dt;
  F.block<3, 3>(kP, kV) = I * dt;
  F.block<3, 3>(kP, kBa) = -0.25 * (R0 + R1) * dt * dt;
  F.block<3, 3>(kP, kBg) = 0.25 * R1 * Sa1 * dt * dt * dt;
  F.block<3, 3>(kR, kR) = Fr;
  F.block<3, 3>(kR, kBg) = -I * dt;
  F.block<3, 3>(kV, kR) = -0.5 * R0 * Sa0 * dt - 0.5 * R1 * Sa1 * Fr * dt;
  F.block<3, 3>(kV, kV) = I;
  F.block<3, 3>(kV, kBa) = -0.5 * (R0 + R1) * dt;
  F.block<3, 3>(kV, kBg) = 0.5 * R1 * Sa1 * dt * dt;
  F.block<3, 3>(kBa, kBa) = I;
  F.block<3, 3>(kBg, kBg) = I;

  Eigen::Matrix<double, 15, 18> V = Eigen::Matrix<double, 15, 18>::Zero();
  V.block<3, 3>(kP, 0) = 0.25 * R0 * dt * dt;
  V.block<3, 3>(kP, 3) = -0.125 * R1 * Sa1 * dt * dt * dt;
  V.block<3, 3>(kP, 6) = 0.25 * R1 * dt * dt;
  V.block<3, 3>(kP, 9) = V.block<3, 3>(kP, 3);
  V.block<3, 3>(kR, 3) = 0.5 * I * dt;
  V.block<3, 3>(kR, 9) = 0.5 * I * dt;
  V.block<3, 3>(kV, 0) = 0.5 * R0 * dt;
  V.block<3, 3>(kV, 3) = -0.25 * R1 * Sa1 * dt * dt;
  V.block<3, 3>(kV, 6) = 0.5 * R1 * dt;
  V.block<3, 3>(kV, 9) = V.block<3, 3>(kV, 3);
  V.block<3, 3>(kBa, 12) = I * dt;
  V.block<3, 3>(kBg, 15) = I * dt;

  // Per-sample variance of white noise with density n is n^2 / dt. Each sample enters two
  // mid-point steps; treating the halves as independent would halve the accumulated
  // variance (Σ ½dt(n_k + n_k+1) = dt Σ n_k), so each half gets 2 n^2 / dt.
  const double inv_dt = 1.0 / dt;
  const double qa = 2.0 * noise_.acc_n * noise_.acc_n * inv_dt;
  const double qg = 2.0 * noise_.gyr_n * noise_.gyr_n * inv_dt;
  Eigen::Matrix<double, 18, 1> q;
  q << qa, qa, qa, qg, qg, qg, qa, qa, qa, qg, qg, qg,
      Eigen::Vector3d::Constant(noise_.acc_w * noise_.acc_w * inv_dt),
      Eigen::Vector3d::Constant(noise_.gyr_w * noise_.gyr_w * inv_dt);
  noise_cov_ = q.asDiagonal();
  jacobian_ = F * jacobian_;
  covariance_ = F * covariance_ * F.transpose() + V * noise_cov_ * V.transpose();

  delta_p_ = p1;
  delta_q_ = q1;
  delta_v_ = v1;
  sum_dt_ += dt;
  acc0_ = acc1_;
  gyr0_ = gyr1_;
}

void Preintegration::Repropagate(const Eigen::Vector3d& ba, const Eigen::Vector3d& bg) {
  ba_ = ba;
  bg_ = bg;
  sum_dt_ = 0.0;
  acc0_ = acc0_first_;
  gyr0_ = gyr0_first_;
  delta_p_.setZero();
  delta_q_.setIdentity();
  delta_v_.setZero();
  jacobian_.setIdentity();
  covariance_.setZero();
  for (const Sample& s : dts_) Step(s.dt, s.acc, s.gyr);
}

void Preintegration::Append(const Preintegration& other) {
  for (const Sample& s : other.dts_) Push(s.dt, s.acc, s.gyr);
}

void Preintegration::Corrected(const Eigen::Vector3d& ba, const Eigen::Vector3d& bg, Eigen::Vector3d* dp,
                               Eigen::Quaterniond* dq, Eigen::Vector3d* dv) const {
  const Eigen::Vector3d dba = ba - ba_;
  const Eigen::Vector3d dbg = bg - bg_;
  *dq = (delta_q_ * QuatExp(jacobian_.block<3, 3>(kR, kBg) * dbg)).normalized();
  *dv = delta_v_ + jacobian_.block<3, 3>(kV, kBa) * dba + jacobian_.block<3, 3>(kV, kBg) * dbg;
  *dp = delta_p_ + jacobian_.block<3, 3>(kP, kBa) * dba + jacobian_.block<3, 3>(kP, kBg) * dbg;
}

Preintegration::Vec15 Preintegration::Evaluate(
    const Eigen::Vector3d& p_i, const Eigen::Quaterniond& q_i, const Eigen::Vector3d& v_i,
    const Eigen::Vector3d& ba_i, const Eigen::Vector3d& bg_i, const Eigen::Vector3d& p_j,
    const Eigen::Quaterniond& q_j, const Eigen::Vector3d& v_j, const Eigen::Vector3d& ba_j,
    const Eigen::Vector3d& bg_j) const {
  Eigen::Vector3d dp, dv;
  Eigen::Quaterniond dq;
  Corrected(ba_i, bg_i, &dp, &dq, &dv);
  const Eigen::Vector3d G(0.0, 0.0, noise_.gravity);
  const double T = sum_dt_;
  const Eigen::Matrix3d Rit = q_i.toRotationMatrix().transpose();
  Vec15 r;
  r.segment<3>(kP) = Rit * (p_j - p_i - v_i * T + 0.5 * G * T * T) - dp;
  Eigen::Quaterniond e = dq.conjugate() * (q_i.conjugate() * q_j);
  if (e.w() < 0) e.coeffs() = -e.coeffs();
  r.segment<3>(kR) = 2.0 * e.vec();
  r.segment<3>(kV) = Rit * (v_j - v_i + G * T) - dv;
  r.segment<3>(kBa) = ba_j - ba_i;
  r.segment<3>(kBg) = bg_j - bg_i;
  return r;
}

void Preintegration::Predict(const Eigen::Vector3d& p_i, const Eigen::Quaterniond& q_i,
                             const Eigen::Vector3d& v_i, const Eigen::Vector3d& ba_i,
                             const Eigen::Vector3d& bg_i, Eigen::Vector3d* p_j,
                             Eigen::Quaterniond* q_j, Eigen::Vector3d* v_j) const {
  Eigen::Vector3d dp, dv;
  Eigen::Quaterniond dq;
  Corrected(ba_i, bg_i, &dp, &dq, &dv);
  const Eigen::Vector3d G(0.0, 0.0, noise_.gravity);
  const double T = sum_dt_;
  *p_j = p_i + v_i * T - 0.5 * G * T * T + q_i * dp;
  *v_j = v_i - G * T + q_i * dv;
  *q_j = (q_i * dq).normalized();
}

}  // namespace skygvins::vio
