#include "estimator/vio/scale_refinement.h"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

namespace skygvins::vio {
namespace {

constexpr int kIterations = 3;  // re-linearize the tilt (small-angle) a few times

// One linear solve for [u_0 .. u_{n-1} (3 each), s, θ_x, θ_y, b_a] with rotations R and
// positions p held fixed; u are velocities in the (uncorrected) world of p and R.
// α_ij(b_a) = R_i^T (s (p_j - p_i) - u_i T + ½ (G + [G]x B θ) T²)
// β_ij(b_a) = R_i^T (u_j - u_i + (G + [G]x B θ) T)
// where G = (0, 0, g) is the gravity reaction and R_c^T G ≈ G + [G]x B θ (R_c = Exp(B θ)).
bool Solve(const ScaleRefinementInput& in, const std::vector<Eigen::Vector3d>& p,
           const std::vector<Eigen::Matrix3d>& R, Eigen::VectorXd* x, double* var_s) {
  const int n = static_cast<int>(p.size());
  const int dim = 3 * n + 6, is = 3 * n, it = 3 * n + 1, iba = 3 * n + 3;
  const Eigen::Vector3d G(0, 0, in.gravity);
  Eigen::Matrix<double, 3, 2> B = Eigen::Matrix<double, 3, 2>::Zero();
  B(0, 0) = B(1, 1) = 1.0;
  const Eigen::Matrix<double, 3, 2> GB = Skew(G) * B;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(dim, dim);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(dim);
  struct Pair {
    Eigen::Matrix<double, 6, Eigen::Dynamic> H;
    Eigen::Matrix<double, 6, 1> z;
    Eigen::Matrix<double, 6, 6> W;
    std::vector<int> cols;
  };
  std::vector<Pair> pairs;
  for (int k = 1; k < n; ++k) {
    const Preintegration& pr = *in.pre[k];
    const double T = pr.sum_dt();
    const auto& J = pr.jacobian();
    const Eigen::Vector3d dbg = in.bg[k] - pr.linearized_bg();
    const Eigen::Matrix3d Jp_ba = J.block<3, 3>(Preintegration::kP, Preintegration::kBa);
    const Eigen::Matrix3d Jv_ba = J.block<3, 3>(Preintegration::kV, Preintegration::kBa);
    const Eigen::Vector3d alpha = pr.delta_p() + J.block<3, 3>(Preintegration::kP, Preintegration::kBg) * dbg;
    const Eigen::Vector3d beta = pr.delta_v() + J.block<3, 3>(Preintegration::kV, Preintegration::kBg) * dbg;
    const Eigen::Matrix3d Rit = R[k - 1].transpose();
    // Local columns: u_i (3), u_j (3), s, θ (2), b_a (3).
    Pair q;
    q.H.setZero(6, 12);
    q.H.block<3, 3>(0, 0) = -T * Rit;
    q.H.block<3, 1>(0, 6) = Rit * (p[k] - p[k - 1]);
    q.H.block<3, 2>(0, 7) = 0.5 * T * T * Rit * GB;
    q.H.block<3, 3>(0, 9) = -Jp_ba;
    q.z.head<3>() = alpha - Jp_ba * pr.linearized_ba() - 0.5 * T * T * Rit * G;
    q.H.block<3, 3>(3, 0) = -Rit;
    q.H.block<3, 3>(3, 3) = Rit;
    q.H.block<3, 2>(3, 7) = T * Rit * GB;
    q.H.block<3, 3>(3, 9) = -Jv_ba;
    q.z.tail<3>() = beta - Jv_ba * pr.linearized_ba() - T * Rit * G;
    Eigen::Matrix<double, 6, 6> C;
    const auto& P = pr.covariance();
    C << P.block<3, 3>(Preintegration::kP, Preintegration::kP), P.block<3, 3>(Preintegration::kP, Preintegration::kV),
        P.block<3, 3>(Preintegration::kV, Preintegration::kP), P.block<3, 3>(Preintegration::kV, Preintegration::kV);
    const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(0.5 * (C + C.transpose()));
    if (llt.info() != Eigen::Success) return false;
    q.W = llt.solve(Eigen::Matrix<double, 6, 6>::Identity());
    q.cols = {3 * (k - 1), 3 * (k - 1) + 1, 3 * (k - 1) + 2, 3 * k, 3 * k + 1, 3 * k + 2,
              is, it, it + 1, iba, iba + 1, iba + 2};
    const Eigen::MatrixXd HtW = q.H.transpose() * q.W;
    const Eigen::MatrixXd HtWH = HtW * q.H;
    const Eigen::VectorXd HtWz = HtW * q.z;
    for (int a = 0; a < 12; ++a) {
      b(q.cols[a]) += HtWz(a);
      for (int c = 0; c < 12; ++c) A(q.cols[a], q.cols[c]) += HtWH(a, c);
    }
    pairs.push_back(std::move(q));
  }
  const double w_ba = 1.0 / (in.ba_sigma * in.ba_sigma);
  A.block<3, 3>(iba, iba) += w_ba * Eigen::Matrix3d::Identity();
  b.segment<3>(iba) += w_ba * in.ba_prior;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
  if (ldlt.info() != Eigen::Success) return false;
  *x = ldlt.solve(b);
  if (!x->allFinite()) return false;
  double chi2 = w_ba * (x->segment<3>(iba) - in.ba_prior).squaredNorm();
  for (const Pair& q : pairs) {
    Eigen::VectorXd xl(12);
    for (int a = 0; a < 12; ++a) xl(a) = (*x)(q.cols[a]);
    const Eigen::Matrix<double, 6, 1> e = q.H * xl - q.z;
    chi2 += e.dot(q.W * e);
  }
  const int dof = 6 * (n - 1) + 3 - dim;
  const double var_x = ldlt.solve(Eigen::VectorXd::Unit(dim, is))(is);
  // Residual-scaled (never shrunk below the IMU model): the fixed visual trajectory has errors
  // the pre-integration covariance does not know about.
  *var_s = dof > 0 && var_x > 0 ? std::max(1.0, chi2 / dof) * var_x : INFINITY;
  return true;
}

}  // namespace

ScaleRefinementResult RefineScale(const ScaleRefinementInput& in) {
  ScaleRefinementResult res;
  const int n = static_cast<int>(in.p_w_b.size());
  if (n < 4 || static_cast<int>(in.R_w_b.size()) != n || static_cast<int>(in.pre.size()) != n ||
      static_cast<int>(in.bg.size()) != n) {
    res.reason = "scale refinement needs >= 4 keyframes with poses, pre-integrations and gyro biases";
    return res;
  }
  for (int k = 1; k < n; ++k) {
    if (!in.pre[k] || !(in.pre[k]->sum_dt() > 0.0)) {
      res.reason = "scale refinement: missing pre-integration";
      return res;
    }
    res.span_s += in.pre[k]->sum_dt();
  }
  std::vector<Eigen::Vector3d> p = in.p_w_b;
  std::vector<Eigen::Matrix3d> R = in.R_w_b;
  Eigen::VectorXd x;
  double var_s = INFINITY;
  for (int iter = 0; iter < kIterations; ++iter) {
    if (!Solve(in, p, R, &x, &var_s)) {
      res.reason = "scale refinement: singular or non-finite least squares";
      return res;
    }
    const double s = x(3 * n);
    if (!(s > 0.0)) {
      char buf[120];
      std::snprintf(buf, sizeof(buf), "scale refinement: non-positive scale %.3f", s);
      res.reason = buf;
      return res;
    }
    const Eigen::Vector3d th(x(3 * n + 1), x(3 * n + 2), 0.0);
    const Eigen::Matrix3d Rc = QuatExp(th).toRotationMatrix();
    for (int k = 0; k < n; ++k) {
      p[k] = Rc * (s * p[k]);
      R[k] = Rc * R[k];
    }
    res.scale *= s;
    res.R_c = Rc * res.R_c;
    res.scale_rel_sigma = std::sqrt(var_s) / s;
  }
  // The last iteration's velocities are in its (almost corrected) world; rotate by its own tilt.
  const Eigen::Matrix3d Rc_last = QuatExp(Eigen::Vector3d(x(3 * n + 1), x(3 * n + 2), 0.0)).toRotationMatrix();
  res.v_w.resize(n);
  for (int k = 0; k < n; ++k) res.v_w[k] = Rc_last * x.segment<3>(3 * k);
  res.ba = x.segment<3>(3 * n + 3);
  res.ok = true;
  return res;
}

}  // namespace skygvins::vio
