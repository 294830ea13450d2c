// MarginalCovariance (estimator/vio/window_covariance.h) against Ceres' own covariance
// (DENSE_SVD) on a small window-shaped problem: three poses on the real pose manifold, 1-D
// inverse depths seen from two poses, an anchor and a yaw offset tied to the poses, a robust
// loss on part of it. The eliminated depths and the tangent spaces must give the same marginal.
#include <cmath>
#include <random>
#include <vector>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "estimator/vio/factors.h"
#include "estimator/vio/window_covariance.h"

namespace skygvins::vio {
namespace {

template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;

struct PosePrior {  // pose ~ (p0, q0), 6 residuals
  Eigen::Vector3d p0;
  Eigen::Quaterniond q0;
  double sigma;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    Eigen::Map<const Vec3<T>> p(x);
    Eigen::Map<const Eigen::Quaternion<T>> q(x + 3);
    const Eigen::Quaternion<T> dq = q0.cast<T>().conjugate() * q;
    for (int k = 0; k < 3; ++k) r[k] = (p[k] - T(p0[k])) / T(sigma);
    r[3] = T(2) * dq.x() / T(sigma);
    r[4] = T(2) * dq.y() / T(sigma);
    r[5] = T(2) * dq.z() / T(sigma);
    return true;
  }
};

struct Between {  // relative pose measurement, 6 residuals
  Eigen::Vector3d dp;
  Eigen::Quaterniond dq;
  double sigma;
  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    Eigen::Map<const Vec3<T>> pa(a), pb(b);
    Eigen::Map<const Eigen::Quaternion<T>> qa(a + 3), qb(b + 3);
    const Vec3<T> rel = qa.conjugate() * (pb - pa);
    const Eigen::Quaternion<T> e = dq.cast<T>().conjugate() * (qa.conjugate() * qb);
    for (int k = 0; k < 3; ++k) r[k] = (rel[k] - T(dp[k])) / T(sigma);
    r[3] = T(2) * e.x() / T(sigma);
    r[4] = T(2) * e.y() / T(sigma);
    r[5] = T(2) * e.z() / T(sigma);
    return true;
  }
};

struct Reprojection {  // bearing f_i in pose i at inverse depth d, seen as uv in pose j
  Eigen::Vector3d f_i;
  Eigen::Vector2d uv_j;
  double sigma;
  template <typename T>
  bool operator()(const T* a, const T* b, const T* d, T* r) const {
    Eigen::Map<const Vec3<T>> pa(a), pb(b);
    Eigen::Map<const Eigen::Quaternion<T>> qa(a + 3), qb(b + 3);
    const Vec3<T> w = qa * (f_i.cast<T>() / d[0]) + pa;
    const Vec3<T> c = qb.conjugate() * (w - pb);
    r[0] = (c[0] / c[2] - T(uv_j[0])) / T(sigma);
    r[1] = (c[1] / c[2] - T(uv_j[1])) / T(sigma);
    return true;
  }
};

struct AnchorFix {  // anchor + Rz(psi) p = z (a global fix of one pose), 3 residuals
  Eigen::Vector3d z;
  double sigma;
  template <typename T>
  bool operator()(const T* pose, const T* anchor, const T* psi, T* r) const {
    const T c = cos(psi[0]), s = sin(psi[0]);
    const T x = c * pose[0] - s * pose[1], y = s * pose[0] + c * pose[1];
    r[0] = (anchor[0] + x - T(z[0])) / T(sigma);
    r[1] = (anchor[1] + y - T(z[1])) / T(sigma);
    r[2] = (anchor[2] + pose[2] - T(z[2])) / T(sigma);
    return true;
  }
};

struct Tie {  // a - b, 1 residual
  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    r[0] = a[0] - b[0];
    return true;
  }
};

TEST(WindowCovariance, MatchesCeresCovarianceWithDepthsEliminated) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  PoseManifold manifold;
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  // Truth: three poses along x, turning slightly; the estimate is perturbed from it.
  std::vector<std::array<double, 7>> pose(3);
  std::vector<Eigen::Vector3d> p_true(3);
  std::vector<Eigen::Quaterniond> q_true(3);
  for (int i = 0; i < 3; ++i) {
    p_true[i] = Eigen::Vector3d(2.0 * i, 0.3 * i * i, 0.1 * i);
    q_true[i] = Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitZ()));
    const Eigen::Quaterniond qe = (q_true[i] * Eigen::Quaterniond(Eigen::AngleAxisd(
                                                  0.01, Eigen::Vector3d(n01(rng), n01(rng), n01(rng)).normalized())))
                                      .normalized();
    const Eigen::Vector3d pe = p_true[i] + 0.05 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    pose[i] = {pe.x(), pe.y(), pe.z(), qe.x(), qe.y(), qe.z(), qe.w()};
    problem.AddParameterBlock(pose[i].data(), 7, &manifold);
  }
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PosePrior, 6, 7>(new PosePrior{p_true[0], q_true[0], 0.1}),
                           nullptr, pose[0].data());
  for (int i = 0; i + 1 < 3; ++i) {
    const Eigen::Vector3d dp = q_true[i].conjugate() * (p_true[i + 1] - p_true[i]);
    const Eigen::Quaterniond dq = q_true[i].conjugate() * q_true[i + 1];
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Between, 6, 7, 7>(new Between{dp, dq, 0.2}), nullptr,
                             pose[i].data(), pose[i + 1].data());
  }
  // 40 landmarks in front of the poses (camera z = body x is not needed: the frame is generic).
  std::vector<double> depth(40);
  ceres::HuberLoss huber(1.0);
  for (size_t k = 0; k < depth.size(); ++k) {
    const Eigen::Vector3d l(3.0 + 2.0 * n01(rng), 1.5 * n01(rng), 8.0 + 2.0 * std::abs(n01(rng)));
    const int i = static_cast<int>(k % 2);
    const Eigen::Vector3d c_i = q_true[i].conjugate() * (l - p_true[i]);
    const Eigen::Vector3d f_i = c_i / c_i.z();
    depth[k] = (1.0 / c_i.z()) * (1.0 + 0.05 * n01(rng));
    for (int j = i + 1; j < 3; ++j) {
      const Eigen::Vector3d c_j = q_true[j].conjugate() * (l - p_true[j]);
      const Eigen::Vector2d uv(c_j.x() / c_j.z() + 0.002 * n01(rng), c_j.y() / c_j.z() + 0.002 * n01(rng));
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<Reprojection, 2, 7, 7, 1>(new Reprojection{f_i, uv, 0.003}),
          k % 3 == 0 ? &huber : nullptr, pose[i].data(), pose[j].data(), &depth[k]);
    }
  }
  double anchor[3] = {100.2, -50.1, 3.05};
  double psi = 0.31;
  for (int i = 0; i < 3; ++i) {
    const double c = std::cos(0.3), s = std::sin(0.3);
    const Eigen::Vector3d z(100 + c * p_true[i].x() - s * p_true[i].y(), -50 + s * p_true[i].x() + c * p_true[i].y(),
                            3 + p_true[i].z());
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<AnchorFix, 3, 7, 3, 1>(new AnchorFix{z, 0.5}),
                             i == 2 ? &huber : nullptr, pose[i].data(), anchor, &psi);
  }
  std::vector<double*> blocks = {pose[0].data(), pose[1].data(), pose[2].data(), anchor, &psi};
  for (double& d : depth) blocks.insert(blocks.begin() + 1, &d);  // interleaved order on purpose
  const std::vector<double*> wanted = {pose[2].data(), anchor, &psi};

  Eigen::MatrixXd ours;
  ASSERT_TRUE(MarginalCovariance(&problem, blocks, depth.data(), depth.data() + depth.size(), wanted, &ours));
  ASSERT_EQ(ours.rows(), 10);

  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.apply_loss_function = true;
  ceres::Covariance cov(co);
  std::vector<const double*> cw(wanted.begin(), wanted.end());
  ASSERT_TRUE(cov.Compute(cw, &problem));
  Eigen::MatrixXd ref(10, 10);
  ASSERT_TRUE(cov.GetCovarianceMatrixInTangentSpace(cw, ref.data()));
  const double scale = ref.diagonal().maxCoeff();
  EXPECT_LT((ours - ref).cwiseAbs().maxCoeff(), 1e-7 * scale) << "ours\n" << ours << "\nceres\n" << ref;
  EXPECT_GT(ours(9, 9), 0.0);

  // What it refuses: an eliminated block asked for, or a residual tying two eliminated blocks.
  EXPECT_FALSE(MarginalCovariance(&problem, blocks, depth.data(), depth.data() + depth.size(), {&depth[0]}, &ours));
  double d_extra[2] = {0.1, 0.2};
  ceres::Problem p2;
  p2.AddResidualBlock(new ceres::AutoDiffCostFunction<Tie, 1, 1, 1>(new Tie), nullptr, &d_extra[0], &d_extra[1]);
  double x = 1.0;
  p2.AddResidualBlock(new ceres::AutoDiffCostFunction<Tie, 1, 1, 1>(new Tie), nullptr, &x, &d_extra[0]);
  EXPECT_FALSE(MarginalCovariance(&p2, {&d_extra[0], &d_extra[1], &x}, d_extra, d_extra + 2, {&x}, &ours));
}

}  // namespace
}  // namespace skygvins::vio
