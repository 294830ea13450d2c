#include "estimator/vio/initial_alignment.h"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

namespace skygvins::vio {
namespace {

// Two unit vectors orthogonal to g (tangent basis of the gravity sphere).
Eigen::Matrix<double, 3, 2> TangentBasis(const Eigen::Vector3d& g) {
  const Eigen::Vector3d a = g.normalized();
  Eigen::Vector3d tmp(0, 0, 1);
  if ((a - tmp).norm() < 1e-3 || (a + tmp).norm() < 1e-3) tmp = Eigen::Vector3d(1, 0, 0);
  const Eigen::Vector3d b = (tmp - a * a.dot(tmp)).normalized();
  const Eigen::Vector3d c = a.cross(b);
  Eigen::Matrix<double, 3, 2> bc;
  bc.col(0) = b;
  bc.col(1) = c;
  return bc;
}

// Rows for the pair (i, j = i + 1): unknown layout [v_i (3), v_j (3), g-part (ng), s (1)].
// α = R_bi_l (s (p_cj - p_ci) - R_l_bj p_bc + R_l_bi p_bc + ½ g T²) - v_i T
// β = R_bi_l (R_l_bj v_j - R_l_bi v_i + g T)
void PairRows(const Eigen::Matrix3d& Ri, const Eigen::Matrix3d& Rj, const Eigen::Vector3d& pi,
              const Eigen::Vector3d& pj, const Eigen::Vector3d& p_b_c, const Preintegration& pre,
              const Eigen::MatrixXd& Gmap, const Eigen::Vector3d& g0, Eigen::MatrixXd* H,
              Eigen::VectorXd* z) {
  const int ng = static_cast<int>(Gmap.cols());
  const double T = pre.sum_dt();
  const Eigen::Matrix3d Rit = Ri.transpose();
  H->setZero(6, 7 + ng);
  z->setZero(6);
  H->block<3, 3>(0, 0) = -T * Eigen::Matrix3d::Identity();
  H->block(0, 6, 3, ng) = 0.5 * Rit * T * T * Gmap;
  H->block<3, 1>(0, 6 + ng) = Rit * (pj - pi) / 100.0;  // scale column /100 for conditioning
  z->head<3>() = pre.delta_p() - p_b_c + Rit * Rj * p_b_c - 0.5 * Rit * T * T * g0;
  H->block<3, 3>(3, 0) = -Eigen::Matrix3d::Identity();
  H->block<3, 3>(3, 3) = Rit * Rj;
  H->block(3, 6, 3, ng) = Rit * T * Gmap;
  z->tail<3>() = pre.delta_v() - Rit * T * g0;
}

// Solves for [v_0..v_n, g-part, s]; g = g0 + Gmap * x_g. If `scale_sigma` is given, also the
// standard deviation of the last unknown (the scale column, /100) from the residual variance.
bool SolveLinear(const std::vector<Eigen::Matrix3d>& R, const std::vector<Eigen::Vector3d>& p,
                 const Eigen::Vector3d& p_b_c, const std::vector<Preintegration*>& pre,
                 const Eigen::MatrixXd& Gmap, const Eigen::Vector3d& g0, Eigen::VectorXd* x,
                 double* scale_sigma = nullptr) {
  const int n = static_cast<int>(R.size());
  const int ng = static_cast<int>(Gmap.cols());
  const int dim = 3 * n + ng + 1;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(dim, dim);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(dim);
  for (int i = 0; i + 1 < n; ++i) {
    Eigen::MatrixXd H;
    Eigen::VectorXd z;
    PairRows(R[i], R[i + 1], p[i], p[i + 1], p_b_c, *pre[i + 1], Gmap, g0, &H, &z);
    const Eigen::MatrixXd HtH = H.transpose() * H;
    const Eigen::VectorXd Htz = H.transpose() * z;
    A.block(3 * i, 3 * i, 6, 6) += HtH.topLeftCorner(6, 6);
    b.segment(3 * i, 6) += Htz.head(6);
    A.bottomRightCorner(ng + 1, ng + 1) += HtH.bottomRightCorner(ng + 1, ng + 1);
    b.tail(ng + 1) += Htz.tail(ng + 1);
    A.block(3 * i, 3 * n, 6, ng + 1) += HtH.topRightCorner(6, ng + 1);
    A.block(3 * n, 3 * i, ng + 1, 6) += HtH.bottomLeftCorner(ng + 1, 6);
  }
  A *= 1000.0;  // VINS-Mono scales the normal equations the same way
  b *= 1000.0;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
  *x = ldlt.solve(b);
  if (!x->allFinite()) return false;
  if (scale_sigma) {
    double sq = 0.0;
    for (int i = 0; i + 1 < n; ++i) {
      Eigen::MatrixXd H;
      Eigen::VectorXd z;
      PairRows(R[i], R[i + 1], p[i], p[i + 1], p_b_c, *pre[i + 1], Gmap, g0, &H, &z);
      Eigen::VectorXd xi(7 + ng);
      xi << x->segment(3 * i, 6), x->tail(ng + 1);
      sq += (H * xi - z).squaredNorm();
    }
    const int dof = 6 * (n - 1) - dim;
    const Eigen::VectorXd e = Eigen::VectorXd::Unit(dim, dim - 1);
    const double var_x = ldlt.solve(e)(dim - 1) * 1000.0;  // (H^T H)^-1 of the unscaled rows
    *scale_sigma = dof > 0 && var_x > 0 ? std::sqrt(sq / dof * var_x) : INFINITY;
  }
  return true;
}

}  // namespace

AlignmentResult AlignVisualInertial(const std::vector<Eigen::Matrix3d>& R_l_b,
                                    const std::vector<Eigen::Vector3d>& p_l_c,
                                    const Eigen::Vector3d& p_b_c,
                                    const std::vector<Preintegration*>& pre,
                                    const Eigen::Vector3d& bg_prior, double gravity) {
  AlignmentResult res;
  const int n = static_cast<int>(R_l_b.size());
  if (n < 3) {
    res.reason = "alignment needs at least 3 frames";
    return res;
  }
  // Gyroscope bias: minimize Σ |2 vec(γ_ij(bg)^-1 ⊗ q_ij)|² linearized around bg_prior.
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (int i = 0; i + 1 < n; ++i) {
    const Preintegration& pr = *pre[i + 1];
    const Eigen::Quaterniond q_ij(R_l_b[i].transpose() * R_l_b[i + 1]);
    const Eigen::Matrix3d J = pr.jacobian().block<3, 3>(Preintegration::kR, Preintegration::kBg);
    const Eigen::Quaterniond gam =
        pr.delta_q() * QuatExp(J * (bg_prior - pr.linearized_bg()));
    const Eigen::Vector3d r = 2.0 * (gam.conjugate() * q_ij).vec();
    A += J.transpose() * J;
    b += J.transpose() * r;
  }
  const Eigen::Vector3d dbg = A.ldlt().solve(b);
  res.bg = bg_prior + dbg;
  if (!res.bg.allFinite()) {
    res.reason = "alignment: gyroscope bias solve non-finite";
    return res;
  }
  for (int i = 1; i < n; ++i) pre[i]->Repropagate(Eigen::Vector3d::Zero(), res.bg);

  // Excitation: spread of the mean accelerations Δv / Δt (VINS-Mono initialStructure).
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = 1; i < n; ++i) sum += pre[i]->delta_v() / pre[i]->sum_dt();
  const Eigen::Vector3d mean = sum / (n - 1);
  double var = 0;
  for (int i = 1; i < n; ++i) var += (pre[i]->delta_v() / pre[i]->sum_dt() - mean).squaredNorm();
  res.acc_excitation = std::sqrt(var / (n - 1));

  Eigen::VectorXd x;
  if (!SolveLinear(R_l_b, p_l_c, p_b_c, pre, Eigen::MatrixXd::Identity(3, 3), Eigen::Vector3d::Zero(), &x)) {
    res.reason = "alignment: linear solve non-finite";
    return res;
  }
  Eigen::Vector3d g = x.segment<3>(3 * n);
  double s = x(3 * n + 3) / 100.0;
  char buf[200];
  if (std::abs(g.norm() - gravity) > 1.0 || s <= 0) {  // VINS-Mono LinearAlignment checks
    std::snprintf(buf, sizeof(buf),
                  "alignment: |g| = %.2f m/s^2 (expected %.2f), scale %.3f; too little excitation "
                  "(acc std %.3f m/s^2)?", g.norm(), gravity, s, res.acc_excitation);
    res.reason = buf;
    return res;
  }
  // Refine gravity with its magnitude fixed: g = |G| ĝ + B w, 4 iterations (VINS-Mono).
  double x_sigma = 0.0;
  for (int it = 0; it < 4; ++it) {
    const Eigen::Vector3d g0 = g.normalized() * gravity;
    const Eigen::Matrix<double, 3, 2> B = TangentBasis(g0);
    if (!SolveLinear(R_l_b, p_l_c, p_b_c, pre, B, g0, &x, &x_sigma)) {
      res.reason = "alignment: gravity refinement non-finite";
      return res;
    }
    g = (g0 + B * x.segment<2>(3 * n)).normalized() * gravity;
    s = x(3 * n + 2) / 100.0;
  }
  if (s <= 0) {
    std::snprintf(buf, sizeof(buf), "alignment: negative scale %.3f after gravity refinement", s);
    res.reason = buf;
    return res;
  }
  res.g_l = g;
  res.scale = s;
  res.scale_rel_sigma = x_sigma / 100.0 / s;
  res.v_b.resize(n);
  for (int i = 0; i < n; ++i) res.v_b[i] = x.segment<3>(3 * i);
  res.ok = true;
  return res;
}

}  // namespace skygvins::vio
