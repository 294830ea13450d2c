// skygvins::eval against hand-computed ATE/RPE on small known trajectories.
#include <gtest/gtest.h>

#include <cmath>

#include "tools/eval/eval.h"

namespace skygvins::eval {
namespace {

using dataset::StampedPose;

std::vector<StampedPose> Line(int n) {  // p_i = (i, 0, 0) at 10 Hz, identity orientation
  std::vector<StampedPose> v;
  for (int i = 0; i < n; ++i) v.push_back({1'000'000'000LL + i * 100'000'000LL, Eigen::Vector3d(i, 0, 0), Eigen::Quaterniond::Identity()});
  return v;
}

TEST(Eval, ConstantOffset) {
  const auto gt = Line(10);
  auto est = gt;
  for (auto& p : est) p.p += Eigen::Vector3d(1, 2, 2);
  EvalResult r;
  std::string err;
  ASSERT_TRUE(Evaluate(gt, est, {Align::kNone}, &r, &err)) << err;
  EXPECT_EQ(r.matched, 10);
  EXPECT_NEAR(r.ate.rmse, 3.0, 1e-12);
  EXPECT_NEAR(r.ate_horizontal.rmse, std::sqrt(5.0), 1e-12);
  EXPECT_NEAR(r.ate_vertical.rmse, 2.0, 1e-12);
  EXPECT_NEAR(r.rpe_trans.rmse, 0.0, 1e-12);  // relative motion unchanged
  ASSERT_TRUE(Evaluate(gt, est, {Align::kSe3}, &r, &err)) << err;
  EXPECT_NEAR(r.ate.rmse, 0.0, 1e-9);
  EXPECT_NEAR(r.t.x(), -1.0, 1e-9);
}

TEST(Eval, RotationAndTranslation) {
  // est = Rz(90 deg) * gt + (5, 0, 0): est_i = (5, i, 0); hand: sum (5-i)^2 + i^2 over 0..9 = 85 + 285.
  const auto gt = Line(10);
  auto est = gt;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  for (auto& p : est) {
    p.p = q * p.p + Eigen::Vector3d(5, 0, 0);
    p.q = q * p.q;
  }
  EvalResult r;
  std::string err;
  ASSERT_TRUE(Evaluate(gt, est, {Align::kNone}, &r, &err));
  EXPECT_NEAR(r.ate.rmse, std::sqrt(370.0 / 10.0), 1e-12);
  ASSERT_TRUE(Evaluate(gt, est, {Align::kSe3}, &r, &err));
  EXPECT_NEAR(r.ate.rmse, 0.0, 1e-9);
  EXPECT_NEAR(r.rpe_rot_deg.rmse, 0.0, 1e-6);
}

TEST(Eval, Scale) {
  // est = 0.5 * gt. none: errors 0.5 i -> 0.5 sqrt(28.5); se3: best shift 2.25 leaves 0.5 (i - 4.5)
  // -> 0.5 sqrt(8.25); sim3: exact with scale 2.
  const auto gt = Line(10);
  auto est = gt;
  for (auto& p : est) p.p *= 0.5;
  EvalResult r;
  std::string err;
  ASSERT_TRUE(Evaluate(gt, est, {Align::kNone}, &r, &err));
  EXPECT_NEAR(r.ate.rmse, 0.5 * std::sqrt(28.5), 1e-12);
  ASSERT_TRUE(Evaluate(gt, est, {Align::kSe3}, &r, &err));
  EXPECT_NEAR(r.ate.rmse, 0.5 * std::sqrt(8.25), 1e-9);
  ASSERT_TRUE(Evaluate(gt, est, {Align::kSim3}, &r, &err));
  EXPECT_NEAR(r.ate.rmse, 0.0, 1e-9);
  EXPECT_NEAR(r.scale, 2.0, 1e-9);
}

TEST(Eval, StatsAndRpeOnAStep) {
  // est positions 0, 1, 2, 3.5, 4.5: ATE errors 0,0,0,.5,.5; RPE steps errors 0,0,.5,0.
  const auto gt = Line(5);
  auto est = gt;
  est[3].p.x() = 3.5;
  est[4].p.x() = 4.5;
  EvalResult r;
  std::string err;
  ASSERT_TRUE(Evaluate(gt, est, {Align::kNone}, &r, &err));
  EXPECT_NEAR(r.ate.rmse, std::sqrt(0.1), 1e-12);
  EXPECT_NEAR(r.ate.mean, 0.2, 1e-12);
  EXPECT_NEAR(r.ate.median, 0.0, 1e-12);
  EXPECT_NEAR(r.ate.max, 0.5, 1e-12);
  EXPECT_NEAR(r.ate.std, std::sqrt(0.1 - 0.04), 1e-12);
  EXPECT_EQ(r.rpe_trans.n, 4);
  EXPECT_NEAR(r.rpe_trans.rmse, 0.25, 1e-12);
  EXPECT_NEAR(r.rpe_trans.mean, 0.125, 1e-12);
}

TEST(Eval, RpeRotation) {
  // One pose yawed by 10 deg: pairs (1,2) and (2,3) see 10 deg; pair (2,3) also sees its 1 m step
  // rotated by 10 deg: |R^T d - d| = 2 sin(5 deg).
  const auto gt = Line(5);
  auto est = gt;
  est[2].q = Eigen::Quaterniond(Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitZ()));
  EvalResult r;
  std::string err;
  ASSERT_TRUE(Evaluate(gt, est, {Align::kNone}, &r, &err));
  EXPECT_NEAR(r.rpe_rot_deg.rmse, std::sqrt(200.0 / 4), 1e-9);
  EXPECT_NEAR(r.rpe_trans.max, 2 * std::sin(5 * M_PI / 180), 1e-12);
  EXPECT_NEAR(r.ate.rmse, 0.0, 1e-12);
}

TEST(Eval, AssociatesByNearestTimeWithinMaxDt) {
  const auto gt = Line(10);
  auto est = gt;
  for (auto& p : est) p.t_ns += 3'000'000;  // 3 ms late: still matched to the same pose
  EvalResult r;
  std::string err;
  ASSERT_TRUE(Evaluate(gt, est, {Align::kNone}, &r, &err));
  EXPECT_EQ(r.matched, 10);
  EXPECT_NEAR(r.ate.rmse, 0.0, 1e-12);
  for (auto& p : est) p.t_ns += 40'000'000;  // 43 ms: nothing within 10 ms
  EXPECT_FALSE(Evaluate(gt, est, {Align::kNone}, &r, &err));
  EXPECT_NE(err.find("no estimate pose"), std::string::npos);
}

TEST(Eval, UmeyamaRecoversAKnownSimilarity) {
  std::vector<Eigen::Vector3d> src, dst;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(4, -2, 1);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d p(std::sin(i), std::cos(2 * i), 0.1 * i);
    src.push_back(p);
    dst.push_back(1.7 * R * p + t);
  }
  Eigen::Matrix3d Re;
  Eigen::Vector3d te;
  double s = 0;
  ASSERT_TRUE(Umeyama(src, dst, true, &Re, &te, &s));
  EXPECT_NEAR(s, 1.7, 1e-9);
  EXPECT_TRUE(Re.isApprox(R, 1e-9));
  EXPECT_TRUE(te.isApprox(t, 1e-9));
  EXPECT_FALSE(Umeyama(std::vector<Eigen::Vector3d>(5, Eigen::Vector3d::Ones()),
                       std::vector<Eigen::Vector3d>(5, Eigen::Vector3d::Ones()), false, &Re, &te, &s));
}

}  // namespace
}  // namespace skygvins::eval
