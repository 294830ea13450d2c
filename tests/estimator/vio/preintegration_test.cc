#include "estimator/vio/preintegration.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/estimator/vio/synthetic_scene.h"

namespace skygvins::vio {
namespace {

using testing::SyntheticScene;
const Eigen::Vector3d Z = Eigen::Vector3d::Zero();

Preintegration Integrate(const SyntheticScene& scene, double t0, double t1, double rate,
                         const Eigen::Vector3d& ba, const Eigen::Vector3d& bg,
                         const Eigen::Vector3d& lin_ba, const Eigen::Vector3d& lin_bg) {
  const ImuSample s0 = scene.Imu(t0, ba, bg);
  Preintegration pre(s0.acc_b, s0.gyr_b, lin_ba, lin_bg, ImuNoise{});
  const int n = static_cast<int>(std::lround((t1 - t0) * rate));
  for (int k = 1; k <= n; ++k) {
    const ImuSample s = scene.Imu(t0 + k / rate, ba, bg);
    pre.Push(1.0 / rate, s.acc_b, s.gyr_b);
  }
  return pre;
}

TEST(Preintegration, MatchesNoiselessGroundTruth) {
  const SyntheticScene scene;
  const double t0 = 3.0, t1 = 4.0;
  const Preintegration pre = Integrate(scene, t0, t1, 200.0, Z, Z, Z, Z);
  const auto a = scene.Pose(t0), b = scene.Pose(t1);
  const double T = t1 - t0;
  const Eigen::Vector3d G(0, 0, SyntheticScene::kGravity);
  const Eigen::Vector3d alpha = a.R.transpose() * (b.p - a.p - a.v * T + 0.5 * G * T * T);
  const Eigen::Vector3d beta = a.R.transpose() * (b.v - a.v + G * T);
  const Eigen::Quaterniond gamma(a.R.transpose() * b.R);
  EXPECT_NEAR(pre.sum_dt(), T, 1e-12);
  EXPECT_LT((pre.delta_p() - alpha).norm(), 2e-4) << (pre.delta_p() - alpha).transpose();
  EXPECT_LT((pre.delta_v() - beta).norm(), 5e-4);
  EXPECT_LT(gamma.angularDistance(pre.delta_q()), 1e-5);
  // The residual at the true states is (nearly) zero.
  const auto r = pre.Evaluate(a.p, Eigen::Quaterniond(a.R), a.v, Z, Z, b.p, Eigen::Quaterniond(b.R), b.v, Z, Z);
  EXPECT_LT(r.norm(), 1e-3);
}

// First-order bias correction vs. re-integration with the right biases: the correction
// removes almost all of the change and its remaining error is second order (quadratic).
struct BiasErrors {
  double p, v, q;      // first-order correction error
  double p0, v0, q0;   // error without correction
};
BiasErrors BiasCorrectionErrors(double scale) {
  const SyntheticScene scene;
  const Eigen::Vector3d ba = scale * Eigen::Vector3d(0.05, -0.03, 0.08);
  const Eigen::Vector3d bg = scale * Eigen::Vector3d(0.004, -0.006, 0.003);
  const Preintegration lin = Integrate(scene, 1.0, 1.5, 200.0, ba, bg, Z, Z);
  Preintegration exact = lin;
  exact.Repropagate(ba, bg);
  const auto& J = lin.jacobian();
  const Eigen::Vector3d dp = lin.delta_p() + J.block<3, 3>(0, 9) * ba + J.block<3, 3>(0, 12) * bg;
  const Eigen::Vector3d dv = lin.delta_v() + J.block<3, 3>(6, 9) * ba + J.block<3, 3>(6, 12) * bg;
  const Eigen::Quaterniond dq = lin.delta_q() * QuatExp(J.block<3, 3>(3, 12) * bg);
  return {(dp - exact.delta_p()).norm(), (dv - exact.delta_v()).norm(),
          dq.angularDistance(exact.delta_q()), (lin.delta_p() - exact.delta_p()).norm(),
          (lin.delta_v() - exact.delta_v()).norm(), lin.delta_q().angularDistance(exact.delta_q())};
}

TEST(Preintegration, BiasJacobianPredictsReintegration) {
  const BiasErrors e = BiasCorrectionErrors(1.0);
  EXPECT_GT(e.v0, 1e-2);  // the biases matter
  EXPECT_LT(e.p, 0.01 * e.p0);
  EXPECT_LT(e.v, 0.01 * e.v0);
  EXPECT_LT(e.q, 0.01 * e.q0);
  const BiasErrors h = BiasCorrectionErrors(0.5);
  EXPECT_NEAR(e.v / h.v, 4.0, 1.0);  // second-order remainder
  // The rotation Jacobian uses the first-order step I - [w]x dt (as VINS-Mono), a relative
  // error of order |w| dt: the remainder is linear but below 1e-3 of the correction.
  EXPECT_LT(e.q, 1e-3 * e.q0);
}

TEST(Preintegration, CovarianceMatchesMonteCarlo) {
  const SyntheticScene scene;
  ImuNoise noise;
  const double rate = 200.0, t0 = 2.0, T = 0.5;
  const int n = static_cast<int>(T * rate);
  std::mt19937 rng(3);
  std::normal_distribution<double> N01(0.0, 1.0);
  const double sa = noise.acc_n * std::sqrt(rate), sg = noise.gyr_n * std::sqrt(rate);
  const Preintegration clean = Integrate(scene, t0, t0 + T, rate, Z, Z, Z, Z);
  const int runs = 400;
  Eigen::Matrix<double, 9, 9> C = Eigen::Matrix<double, 9, 9>::Zero();
  for (int r = 0; r < runs; ++r) {
    auto noisy = [&](double t) {
      ImuSample s = scene.Imu(t);
      for (int k = 0; k < 3; ++k) {
        s.acc_b[k] += sa * N01(rng);
        s.gyr_b[k] += sg * N01(rng);
      }
      return s;
    };
    const ImuSample s0 = noisy(t0);
    Preintegration pre(s0.acc_b, s0.gyr_b, Z, Z, noise);
    for (int k = 1; k <= n; ++k) {
      const ImuSample s = noisy(t0 + k / rate);
      pre.Push(1.0 / rate, s.acc_b, s.gyr_b);
    }
    Eigen::Matrix<double, 9, 1> e;
    e.segment<3>(0) = pre.delta_p() - clean.delta_p();
    e.segment<3>(3) = 2.0 * (clean.delta_q().conjugate() * pre.delta_q()).vec();
    e.segment<3>(6) = pre.delta_v() - clean.delta_v();
    C += e * e.transpose() / runs;
  }
  const Eigen::Matrix<double, 15, 15> P = clean.covariance();
  for (int blk = 0; blk < 3; ++blk) {
    const double mc = C.block<3, 3>(3 * blk, 3 * blk).trace();
    const double pred = P.block<3, 3>(3 * blk, 3 * blk).trace();
    EXPECT_NEAR(mc / pred, 1.0, 0.25) << "block " << blk << " mc " << mc << " predicted " << pred;
  }
}

}  // namespace
}  // namespace skygvins::vio
