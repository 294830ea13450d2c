#include "estimator/vio/scale_refinement.h"

#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "tests/estimator/vio/synthetic_scene.h"

namespace skygvins::vio {
namespace {

using testing::SyntheticScene;

// Keyframes every 0.4 s over `seconds` of the synthetic scene, with exact IMU plus an
// accelerometer bias `ba`; the poses are handed over scaled by `s_err` about the first and tilted
// by `tilt` (rad about world x), as an initialization with a wrong scale and gravity would leave.
struct Fixture {
  std::vector<std::unique_ptr<Preintegration>> owned;
  ScaleRefinementInput in;
  std::vector<Eigen::Vector3d> v_true;
};

Fixture Make(double seconds, double s_err, double tilt, const Eigen::Vector3d& ba, double speed = 5.0) {
  const SyntheticScene scene(7, speed);
  Fixture f;
  ImuNoise noise;
  const double rate = 200.0, kf_dt = 0.4;
  const Eigen::Matrix3d Rt = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d c = scene.Position(0.5);
  const int n = static_cast<int>(seconds / kf_dt) + 1;
  for (int k = 0; k < n; ++k) {
    const double t = 0.5 + k * kf_dt;
    f.in.p_w_b.push_back(Rt * (s_err * (scene.Position(t) - c)) + c);
    f.in.R_w_b.push_back(Rt * scene.Rotation(t));
    f.in.bg.push_back(Eigen::Vector3d::Zero());
    f.v_true.push_back(scene.Velocity(t));
    if (k == 0) {
      f.in.pre.push_back(nullptr);
      continue;
    }
    const double t0 = t - kf_dt;
    const ImuSample s0 = scene.Imu(t0, ba);
    auto pre = std::make_unique<Preintegration>(s0.acc_b, s0.gyr_b, Eigen::Vector3d::Zero(),
                                                Eigen::Vector3d::Zero(), noise);
    const int steps = static_cast<int>(kf_dt * rate + 0.5);
    for (int q = 1; q <= steps; ++q) {
      const ImuSample s = scene.Imu(t0 + q / rate, ba);
      pre->Push(1.0 / rate, s.acc_b, s.gyr_b);
    }
    f.in.pre.push_back(pre.get());
    f.owned.push_back(std::move(pre));
  }
  return f;
}

TEST(ScaleRefinement, RecoversScaleTiltAndAccelerometerBias) {
  const Eigen::Vector3d ba(0.08, -0.05, 0.03);
  const Fixture f = Make(12.0, 0.85, 1.5 * M_PI / 180.0, ba);
  const ScaleRefinementResult r = RefineScale(f.in);
  ASSERT_TRUE(r.ok) << r.reason;
  // Positions were handed over at 0.85 of the truth: the refinement must multiply by 1/0.85.
  EXPECT_NEAR(r.scale * 0.85, 1.0, 2e-3);
  EXPECT_LT(r.scale_rel_sigma, 0.01);
  // R_c undoes the 1.5 deg tilt about x.
  const Eigen::AngleAxisd undo(r.R_c * Eigen::AngleAxisd(1.5 * M_PI / 180.0, Eigen::Vector3d::UnitX()));
  EXPECT_LT(undo.angle() * 180.0 / M_PI, 0.05);
  EXPECT_LT((r.ba - ba).norm(), 0.02) << r.ba.transpose();
  ASSERT_EQ(r.v_w.size(), f.v_true.size());
  for (size_t k = 0; k < f.v_true.size(); ++k) EXPECT_LT((r.v_w[k] - f.v_true[k]).norm(), 0.02) << k;
  EXPECT_NEAR(r.span_s, 12.0, 1e-6);
}

TEST(ScaleRefinement, RightTrajectoryIsLeftAlone) {
  const Fixture f = Make(12.0, 1.0, 0.0, Eigen::Vector3d::Zero());
  const ScaleRefinementResult r = RefineScale(f.in);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_NEAR(r.scale, 1.0, 1e-3);
  EXPECT_LT(Eigen::AngleAxisd(r.R_c).angle(), 1e-4);
}

TEST(ScaleRefinement, RefusesTooFewKeyframes) {
  Fixture f = Make(0.8, 1.0, 0.0, Eigen::Vector3d::Zero());
  ASSERT_EQ(f.in.p_w_b.size(), 3u);
  const ScaleRefinementResult r = RefineScale(f.in);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find(">= 4 keyframes"), std::string::npos) << r.reason;
}

}  // namespace
}  // namespace skygvins::vio
