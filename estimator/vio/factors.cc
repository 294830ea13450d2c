#include "estimator/vio/factors.h"

#include <ceres/rotation.h>

namespace skygvins::vio {
namespace {

// 0.5 * d(q ⊗ [1, δθ/2]) / dδθ in (x, y, z, w) coefficient order (4x3).
Eigen::Matrix<double, 4, 3> QuatPlusJacobian(const double* q) {
  const double qx = q[0], qy = q[1], qz = q[2], qw = q[3];
  Eigen::Matrix<double, 4, 3> M;
  M << qw, -qz, qy,  //
      qz, qw, -qx,   //
      -qy, qx, qw,   //
      -qx, -qy, -qz;
  return 0.5 * M;
}

// The unweighted 15-vector residual; ImuFactor whitens it and its Jacobians in double
// precision (whitening inside the Jets costs a 15x15 product over 32-wide duals).
struct ImuResidual {
  explicit ImuResidual(const Preintegration* pre) : pre_(pre) {}

  template <typename T>
  bool operator()(const T* pose_i, const T* sb_i, const T* pose_j, const T* sb_j, T* res) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    Eigen::Map<const V3> Pi(pose_i), Vi(sb_i), Bai(sb_i + 3), Bgi(sb_i + 6);
    Eigen::Map<const V3> Pj(pose_j), Vj(sb_j), Baj(sb_j + 3), Bgj(sb_j + 6);
    const Eigen::Quaternion<T> Qi = Eigen::Map<const Eigen::Quaternion<T>>(pose_i + 3).normalized();
    const Eigen::Quaternion<T> Qj = Eigen::Map<const Eigen::Quaternion<T>>(pose_j + 3).normalized();
    const Eigen::Matrix<double, 15, 15>& J = pre_->jacobian();
    const V3 dba = Bai - pre_->linearized_ba().cast<T>();
    const V3 dbg = Bgi - pre_->linearized_bg().cast<T>();
    const V3 dtheta = J.block<3, 3>(Preintegration::kR, Preintegration::kBg).cast<T>() * dbg;
    T aa[3] = {dtheta.x(), dtheta.y(), dtheta.z()};
    T qwxyz[4];
    ceres::AngleAxisToQuaternion(aa, qwxyz);
    const Eigen::Quaternion<T> corr(qwxyz[0], qwxyz[1], qwxyz[2], qwxyz[3]);
    const Eigen::Quaternion<T> dq = pre_->delta_q().cast<T>() * corr;
    const V3 dv = pre_->delta_v().cast<T>() +
                  J.block<3, 3>(Preintegration::kV, Preintegration::kBa).cast<T>() * dba +
                  J.block<3, 3>(Preintegration::kV, Preintegration::kBg).cast<T>() * dbg;
    const V3 dp = pre_->delta_p().cast<T>() +
                  J.block<3, 3>(Preintegration::kP, Preintegration::kBa).cast<T>() * dba +
                  J.block<3, 3>(Preintegration::kP, Preintegration::kBg).cast<T>() * dbg;
    const T dt = T(pre_->sum_dt());
    const V3 G(T(0), T(0), T(pre_->gravity()));
    const Eigen::Quaternion<T> Qi_inv = Qi.conjugate();
    Eigen::Matrix<T, 15, 1> r;
    r.template segment<3>(0) = Qi_inv * (Pj - Pi - Vi * dt + T(0.5) * G * dt * dt) - dp;
    Eigen::Quaternion<T> e = dq.conjugate() * (Qi_inv * Qj);
    if (e.w() < T(0)) e.coeffs() = -e.coeffs();
    r.template segment<3>(3) = T(2) * e.vec();
    r.template segment<3>(6) = Qi_inv * (Vj - Vi + G * dt) - dv;
    r.template segment<3>(9) = Baj - Bai;
    r.template segment<3>(12) = Bgj - Bgi;
    Eigen::Map<Eigen::Matrix<T, 15, 1>> out(res);
    out = r;
    return true;
  }

  const Preintegration* pre_;
};

class ImuFactor final : public ceres::SizedCostFunction<15, 7, 9, 7, 9> {
 public:
  explicit ImuFactor(const Preintegration* pre) : raw_(new ImuResidual(pre)) {
    const Eigen::Matrix<double, 15, 15> info = pre->covariance().inverse();
    sqrt_info_ = Eigen::LLT<Eigen::Matrix<double, 15, 15>>(info).matrixL().transpose();
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    if (!raw_.Evaluate(parameters, residuals, jacobians)) return false;
    Eigen::Map<Eigen::Matrix<double, 15, 1>> r(residuals);
    r = (sqrt_info_ * r).eval();
    if (jacobians) {
      static constexpr int kSizes[4] = {7, 9, 7, 9};
      for (int b = 0; b < 4; ++b) {
        if (!jacobians[b]) continue;
        Eigen::Map<Eigen::Matrix<double, 15, Eigen::Dynamic, Eigen::RowMajor>> J(jacobians[b], 15, kSizes[b]);
        J = (sqrt_info_ * J).eval();
      }
    }
    return true;
  }

 private:
  ceres::AutoDiffCostFunction<ImuResidual, 15, 7, 9, 7, 9> raw_;
  Eigen::Matrix<double, 15, 15> sqrt_info_;
};

}  // namespace

Eigen::Matrix<double, 7, 6> PosePlusJacobian(const double* x) {
  Eigen::Matrix<double, 7, 6> J = Eigen::Matrix<double, 7, 6>::Zero();
  J.block<3, 3>(0, 0).setIdentity();
  J.block<4, 3>(3, 3) = QuatPlusJacobian(x + 3);
  return J;
}

Eigen::Matrix<double, 6, 7> PosePlusJacobianPinv(const double* x) {
  // For a unit quaternion M^T M = I/4, so pinv(M) = 4 M^T.
  Eigen::Matrix<double, 6, 7> J = Eigen::Matrix<double, 6, 7>::Zero();
  J.block<3, 3>(0, 0).setIdentity();
  J.block<3, 4>(3, 3) = 4.0 * QuatPlusJacobian(x + 3).transpose();
  return J;
}

bool PoseManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  Eigen::Map<const Eigen::Vector3d> p(x), dp(delta), dth(delta + 3);
  Eigen::Map<const Eigen::Quaterniond> q(x + 3);
  Eigen::Map<Eigen::Vector3d> p_out(x_plus_delta);
  Eigen::Map<Eigen::Quaterniond> q_out(x_plus_delta + 3);
  p_out = p + dp;
  q_out = (q * QuatExp(dth)).normalized();
  return true;
}

bool PoseManifold::PlusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>> J(jacobian);
  J = PosePlusJacobian(x);
  return true;
}

bool PoseManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  Eigen::Map<const Eigen::Quaterniond> qy(y + 3), qx(x + 3);
  Eigen::Map<Eigen::Vector3d> dp(y_minus_x), dth(y_minus_x + 3);
  dp = Eigen::Map<const Eigen::Vector3d>(y) - Eigen::Map<const Eigen::Vector3d>(x);
  const Eigen::AngleAxisd aa(qx.conjugate() * qy);
  double angle = aa.angle();
  Eigen::Vector3d axis = aa.axis();
  if (angle > M_PI) angle -= 2.0 * M_PI;
  dth = angle * axis;
  return true;
}

bool PoseManifold::MinusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> J(jacobian);
  J = PosePlusJacobianPinv(x);
  return true;
}

ceres::CostFunction* CreateImuFactor(const Preintegration* preintegration) {
  return new ImuFactor(preintegration);
}

ProjectionFactor::ProjectionFactor(const Eigen::Vector3d& pt_i, const Eigen::Vector3d& pt_j,
                                   const Eigen::Quaterniond& q_b_c, const Eigen::Vector3d& p_b_c,
                                   double sqrt_info)
    : pt_i_(pt_i), pt_j_(pt_j), R_b_c_(q_b_c.toRotationMatrix()), p_b_c_(p_b_c),
      sqrt_info_(sqrt_info) {}

namespace {

// Ambient (2x7) Jacobian from the tangent one (2x6) of a pose block: J6 * PosePlusJacobianPinv,
// written out (the rotation part is 2 J_θ M^T for M = 2 QuatPlusJacobian).
void PoseTangentToAmbient(const Eigen::Matrix<double, 2, 6>& J6, const double* x, double* out) {
  Eigen::Map<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>> J(out);
  J.leftCols<3>() = J6.leftCols<3>();
  J.rightCols<4>().noalias() = J6.rightCols<3>() * (4.0 * QuatPlusJacobian(x + 3).transpose());
}

}  // namespace

bool ProjectionFactor::Evaluate(double const* const* parameters, double* residuals,
                                double** jacobians) const {
  Eigen::Map<const Eigen::Vector3d> Pi(parameters[0]), Pj(parameters[1]);
  const Eigen::Quaterniond Qi = Eigen::Map<const Eigen::Quaterniond>(parameters[0] + 3).normalized();
  const Eigen::Quaterniond Qj = Eigen::Map<const Eigen::Quaterniond>(parameters[1] + 3).normalized();
  const double inv_dep = parameters[2][0];
  const Eigen::Matrix3d Ri = Qi.toRotationMatrix(), Rj = Qj.toRotationMatrix();
  const Eigen::Vector3d pc_i = pt_i_ / inv_dep;
  const Eigen::Vector3d pb_i = R_b_c_ * pc_i + p_b_c_;
  const Eigen::Vector3d pw = Ri * pb_i + Pi;
  const Eigen::Vector3d pb_j = Rj.transpose() * (pw - Pj);
  const Eigen::Vector3d pc_j = R_b_c_.transpose() * (pb_j - p_b_c_);
  const double z = pc_j.z();
  Eigen::Map<Eigen::Vector2d> r(residuals);
  r = sqrt_info_ * (pc_j.head<2>() / z - pt_j_.head<2>());
  if (!jacobians) return true;
  Eigen::Matrix<double, 2, 3> reduce;
  reduce << 1.0 / z, 0.0, -pc_j.x() / (z * z), 0.0, 1.0 / z, -pc_j.y() / (z * z);
  reduce *= sqrt_info_;
  const Eigen::Matrix3d Rcb_Rjt = R_b_c_.transpose() * Rj.transpose();
  if (jacobians[0]) {
    Eigen::Matrix<double, 2, 6> J6;
    J6.leftCols<3>() = reduce * Rcb_Rjt;
    J6.rightCols<3>() = J6.leftCols<3>() * Ri * -Skew(pb_i);
    PoseTangentToAmbient(J6, parameters[0], jacobians[0]);
  }
  if (jacobians[1]) {
    Eigen::Matrix<double, 2, 6> J6;
    J6.leftCols<3>() = -reduce * Rcb_Rjt;
    J6.rightCols<3>() = reduce * R_b_c_.transpose() * Skew(pb_j);
    PoseTangentToAmbient(J6, parameters[1], jacobians[1]);
  }
  if (jacobians[2]) {
    Eigen::Map<Eigen::Vector2d> J(jacobians[2]);
    J = reduce * Rcb_Rjt * Ri * R_b_c_ * pt_i_ * (-1.0 / (inv_dep * inv_dep));
  }
  return true;
}

namespace {

struct AccBiasPrior {
  AccBiasPrior(const Eigen::Vector3d& ba0, double sigma) : ba0_(ba0), inv_sigma_(1.0 / sigma) {}
  template <typename T>
  bool operator()(const T* sb, T* res) const {
    for (int k = 0; k < 3; ++k) res[k] = T(inv_sigma_) * (sb[3 + k] - T(ba0_[k]));
    return true;
  }
  Eigen::Vector3d ba0_;
  double inv_sigma_;
};

struct PositionYawGauge {
  PositionYawGauge(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, double w)
      : p_(p), q_inv_(q.conjugate()), w_(w) {}
  template <typename T>
  bool operator()(const T* pose, T* res) const {
    for (int k = 0; k < 3; ++k) res[k] = T(w_) * (pose[k] - T(p_[k]));
    const Eigen::Quaternion<T> q = Eigen::Map<const Eigen::Quaternion<T>>(pose + 3).normalized();
    // World-frame rotation error q q_ref^-1; its z component is the yaw error.
    Eigen::Quaternion<T> e = q * q_inv_.cast<T>();
    if (e.w() < T(0)) e.coeffs() = -e.coeffs();
    res[3] = T(w_) * T(2) * e.z();
    return true;
  }
  Eigen::Vector3d p_;
  Eigen::Quaterniond q_inv_;
  double w_;
};

}  // namespace

ceres::CostFunction* CreateAccBiasPriorFactor(const Eigen::Vector3d& ba0, double sigma) {
  return new ceres::AutoDiffCostFunction<AccBiasPrior, 3, 9>(new AccBiasPrior(ba0, sigma));
}

ceres::CostFunction* CreatePositionYawGaugeFactor(const Eigen::Vector3d& p_ref,
                                                  const Eigen::Quaterniond& q_ref, double sqrt_info) {
  return new ceres::AutoDiffCostFunction<PositionYawGauge, 4, 7>(
      new PositionYawGauge(p_ref, q_ref, sqrt_info));
}

}  // namespace skygvins::vio
