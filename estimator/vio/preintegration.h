#pragma once
// IMU pre-integration between two frames (Forster et al. on-manifold pre-integration,
// mid-point discretization as in VINS-Mono): Δp (alpha), Δv (beta), Δq (gamma), their
// Jacobians with respect to the linearization biases and their covariance.
// Error-state order everywhere: [δα 0..2, δθ 3..5, δβ 6..8, δb_a 9..11, δb_g 12..14].
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "estimator/vio/vio_options.h"

namespace skygvins::vio {

class Preintegration {
 public:
  enum { kP = 0, kR = 3, kV = 6, kBa = 9, kBg = 12 };
  using Mat15 = Eigen::Matrix<double, 15, 15>;
  using Vec15 = Eigen::Matrix<double, 15, 1>;

  Preintegration(const Eigen::Vector3d& acc0, const Eigen::Vector3d& gyr0,
                 const Eigen::Vector3d& ba, const Eigen::Vector3d& bg, const ImuNoise& noise);

  // Integrates one more sample, dt seconds after the previous one (dt > 0).
  void Push(double dt, const Eigen::Vector3d& acc, const Eigen::Vector3d& gyr);
  // Re-integrates all stored samples with new linearization biases.
  void Repropagate(const Eigen::Vector3d& ba, const Eigen::Vector3d& bg);
  // Appends all samples of `other` (which must start where this one ends).
  void Append(const Preintegration& other);

  // Residual r = [r_p, r_θ, r_v, r_ba, r_bg] (unweighted), gravity g_w = (0, 0, -g).
  Vec15 Evaluate(const Eigen::Vector3d& p_i, const Eigen::Quaterniond& q_i,
                 const Eigen::Vector3d& v_i, const Eigen::Vector3d& ba_i,
                 const Eigen::Vector3d& bg_i, const Eigen::Vector3d& p_j,
                 const Eigen::Quaterniond& q_j, const Eigen::Vector3d& v_j,
                 const Eigen::Vector3d& ba_j, const Eigen::Vector3d& bg_j) const;
  // Predicts state j from state i (biases held at b_i).
  void Predict(const Eigen::Vector3d& p_i, const Eigen::Quaterniond& q_i,
               const Eigen::Vector3d& v_i, const Eigen::Vector3d& ba_i,
               const Eigen::Vector3d& bg_i, Eigen::Vector3d* p_j, Eigen::Quaterniond* q_j,
               Eigen::Vector3d* v_j) const;

  double sum_dt() const { return sum_dt_; }
  const Eigen::Vector3d& delta_p() const { return delta_p_; }
  const Eigen::Quaterniond& delta_q() const { return delta_q_; }
  const Eigen::Vector3d& delta_v() const { return delta_v_; }
  const Eigen::Vector3d& linearized_ba() const { return ba_; }
  const Eigen::Vector3d& linearized_bg() const { return bg_; }
  const Mat15& jacobian() const { return jacobian_; }
  const Mat15& covariance() const { return covariance_; }
  double gravity() const { return noise_.gravity; }
  const Eigen::Vector3d& last_acc() const { return acc1_; }
  const Eigen::Vector3d& last_gyr() const { return gyr1_; }
  int num_samples() const { return static_cast<int>(dts_.size()); }

  struct Sample {
    double dt;
    Eigen::Vector3d acc, gyr;
  };
  const std::vector<Sample>& samples() const { return dts_; }

 private:
  void Step(double dt, const Eigen::Vector3d& acc1, const Eigen::Vector3d& gyr1);
  // Δp, Δq, Δv corrected to first order for biases (ba, bg) instead of the linearization ones.
  void Corrected(const Eigen::Vector3d& ba, const Eigen::Vector3d& bg, Eigen::Vector3d* dp,
                 Eigen::Quaterniond* dq, Eigen::Vector3d* dv) const;

  ImuNoise noise_;
  Eigen::Vector3d acc0_first_, gyr0_first_;
  Eigen::Vector3d acc0_, gyr0_, acc1_, gyr1_;
  Eigen::Vector3d ba_, bg_;
  double sum_dt_ = 0.0;
  Eigen::Vector3d delta_p_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond delta_q_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d delta_v_ = Eigen::Vector3d::Zero();
  Mat15 jacobian_ = Mat15::Identity();
  Mat15 covariance_ = Mat15::Zero();
  Eigen::Matrix<double, 18, 18> noise_cov_;
  std::vector<Sample> dts_;
};

// Skew-symmetric matrix [v]x.
Eigen::Matrix3d Skew(const Eigen::Vector3d& v);
// Quaternion exp of a rotation vector (exact).
Eigen::Quaterniond QuatExp(const Eigen::Vector3d& theta);

}  // namespace skygvins::vio
