#include "estimator/vio/vio_estimator.h"

#include <gtest/gtest.h>

#include <ceres/ceres.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "estimator/vio/marginalization.h"
#include "estimator/vio/trajectory_metrics.h"
#include "estimator/vio/window_factor_provider.h"
#include "tests/estimator/vio/synthetic_scene.h"

namespace skygvins::vio {
namespace {

using testing::SyntheticScene;

VioOptions SceneOptions() {
  VioOptions o;
  o.q_b_c = SyntheticScene::QBodyCam();
  o.p_b_c = SyntheticScene::PBodyCam();
  return o;
}

std::shared_ptr<CameraProjection> SceneCamera() {
  return std::make_shared<PinholeProjection>(SyntheticScene::Camera());
}

struct RunResult {
  std::vector<Eigen::Vector3d> est, ref;
  VioHealth health;
  bool initialized = false;
  double init_time = -1;
  Eigen::Vector3d bg_at_init = Eigen::Vector3d::Zero();
  double roll_pitch_err_deg = 0;
  int drift_frames = 0;
  int outliers_removed = 0;
};

// Feeds `seconds` of the synthetic scene (200 Hz IMU, 10 Hz tracks) into a fresh estimator.
// `corrupt_after` > 0: from that time on every feature gets a random pixel position (tracks that
// no longer fit any motion), as a front end that has lost its tracking would produce.
// `drifting_every` > 0: every such feature id drifts by 0.5 px per frame along u once the
// estimator tracks (a corner on a depth edge: not a fixed 3D point).
RunResult RunScene(double seconds, const Eigen::Vector3d& bg, double pixel_sigma, unsigned seed,
                   const VioOptions& options = SceneOptions(), double corrupt_after = -1.0,
                   int drifting_every = 0, WindowFactorProvider* provider = nullptr) {
  const SyntheticScene scene(seed);
  VioEstimator vio(options, SceneCamera());
  if (provider) vio.AddFactorProvider(provider);
  std::mt19937 rng(seed);
  RunResult out;
  const double imu_rate = 200.0, cam_rate = 10.0;
  const int n_imu = static_cast<int>(seconds * imu_rate);
  for (int k = 0; k <= n_imu; ++k) {
    const double t = 0.5 + k / imu_rate;
    EXPECT_TRUE(vio.AddImu(scene.Imu(t, Eigen::Vector3d::Zero(), bg)).ok());
    if (k % static_cast<int>(imu_rate / cam_rate) == 0) {
      FeatureFrame frame = scene.Frame(t, pixel_sigma, &rng);
      if (corrupt_after > 0 && t > corrupt_after) {
        std::uniform_real_distribution<double> uu(0.0, SyntheticScene::Camera().width() - 1.0);
        std::uniform_real_distribution<double> uv(0.0, SyntheticScene::Camera().height() - 1.0);
        for (auto& o : frame.features) {
          o.u = uu(rng);
          o.v = uv(rng);
        }
      }
      if (drifting_every > 0 && out.initialized) {
        ++out.drift_frames;
        for (auto& o : frame.features)
          if (o.id % drifting_every == 0) o.u += 0.5 * out.drift_frames;
      }
      EXPECT_TRUE(vio.AddFeatureFrame(frame).ok());
      if (vio.State() == VioState::kTracking) {
        const auto s = vio.NewestState();
        if (!out.initialized) {
          out.initialized = true;
          out.init_time = t;
          out.bg_at_init = s->bg;
        }
        out.est.push_back(s->p_w_b);
        out.ref.push_back(scene.Position(NsToSec(s->t_ns)));
        // Roll/pitch are observable: gravity direction in body must match the truth.
        const Eigen::Vector3d g_est = s->q_w_b.conjugate() * Eigen::Vector3d::UnitZ();
        const Eigen::Vector3d g_true = scene.Rotation(NsToSec(s->t_ns)).transpose() * Eigen::Vector3d::UnitZ();
        out.roll_pitch_err_deg = std::max(out.roll_pitch_err_deg, std::acos(std::min(1.0, g_est.dot(g_true))) * 180 / M_PI);
      }
    }
  }
  out.health = vio.Health();
  for (const SolveTiming& st : vio.SolveTimings()) out.outliers_removed += st.outliers_removed;
  return out;
}

TEST(VioOptions, DefaultsValidate) {
  std::string why;
  EXPECT_TRUE(VioOptions{}.IsValid(&why)) << why;
}

TEST(VioOptions, InvalidValueNamesTheField) {
  VioOptions o;
  o.window_size = 2;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("window_size"), std::string::npos) << why;
  o = VioOptions{};
  o.imu.acc_n = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("imu.acc_n"), std::string::npos) << why;
  VioEstimator vio(o, SceneCamera());
  EXPECT_FALSE(vio.ValidOptions());
  EXPECT_FALSE(vio.AddImu(ImuSample{1, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}).ok());
}

TEST(VioEstimator, RejectsNonFiniteImuWithReason) {
  VioEstimator vio(SceneOptions(), SceneCamera());
  ImuSample s{1000, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81)};
  s.acc_b.x() = std::numeric_limits<double>::quiet_NaN();
  const InputStatus st = vio.AddImu(s);
  EXPECT_EQ(st.error, InputError::kNonFinite);
  EXPECT_NE(st.message.find("non-finite"), std::string::npos);
  s.acc_b.x() = 0;
  s.gyr_b.z() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(vio.AddImu(s).error, InputError::kNonFinite);
  EXPECT_EQ(vio.Health().rejected_imu, 2);
  EXPECT_NE(vio.Health().last_rejection.find("NON_FINITE"), std::string::npos);
}

TEST(VioEstimator, RejectsOutOfOrderDuplicateAndBadTimes) {
  VioEstimator vio(SceneOptions(), SceneCamera());
  const ImuSample a{2000, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81)};
  ASSERT_TRUE(vio.AddImu(a).ok());
  ImuSample b = a;
  EXPECT_EQ(vio.AddImu(b).error, InputError::kDuplicate);
  b.t_ns = 1000;
  EXPECT_EQ(vio.AddImu(b).error, InputError::kOutOfOrder);
  b.t_ns = -5;
  EXPECT_EQ(vio.AddImu(b).error, InputError::kBadTime);
  FeatureFrame f{5000, {{1, 100, 100}}};
  ASSERT_TRUE(vio.AddFeatureFrame(f).ok());
  EXPECT_EQ(vio.AddFeatureFrame(f).error, InputError::kDuplicate);
  f.t_ns = 4000;
  const InputStatus st = vio.AddFeatureFrame(f);
  EXPECT_EQ(st.error, InputError::kOutOfOrder);
  EXPECT_NE(st.message.find("4000"), std::string::npos) << st.message;
}

TEST(VioEstimator, RejectsBadFeatureFramesAndImages) {
  VioEstimator vio(SceneOptions(), SceneCamera());
  FeatureFrame f{5000, {{1, 100, 100}, {2, std::numeric_limits<double>::quiet_NaN(), 3}}};
  EXPECT_EQ(vio.AddFeatureFrame(f).error, InputError::kNonFinite);
  f.features[1] = {1, 120, 130};
  const InputStatus st = vio.AddFeatureFrame(f);
  EXPECT_EQ(st.error, InputError::kInvalidField);
  EXPECT_NE(st.message.find("duplicate feature id 1"), std::string::npos) << st.message;
  EXPECT_EQ(vio.AddImage(6000, GrayImageView{640, 480, 640, nullptr}).error, InputError::kBadImage);
  std::vector<uint8_t> px(100);
  EXPECT_EQ(vio.AddImage(6000, GrayImageView{10, 10, 5, px.data()}).error, InputError::kBadImage);
  VioEstimator no_cam(SceneOptions(), nullptr);
  EXPECT_EQ(no_cam.AddFeatureFrame(FeatureFrame{5000, {}}).error, InputError::kNoCamera);
  EXPECT_EQ(vio.Health().rejected_frames, 4);
}

TEST(VioEstimator, ReportsWhyInitializationHasNotFinished) {
  VioEstimator vio(SceneOptions(), SceneCamera());
  EXPECT_EQ(vio.State(), VioState::kWaitingForData);
  // Standing still: no parallax, initialization must say so.
  const SyntheticScene scene;
  for (int k = 0; k <= 400; ++k) {
    ImuSample s{SecToNs(1.0 + k / 200.0), Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81)};
    vio.AddImu(s);
    if (k % 20 == 0) {
      FeatureFrame f = scene.Frame(1.0);
      f.t_ns = s.t_ns;
      vio.AddFeatureFrame(f);
    }
  }
  EXPECT_EQ(vio.State(), VioState::kInitializing);
  const VioHealth h = vio.Health();
  ASSERT_FALSE(h.reasons.empty());
  EXPECT_NE(h.reasons[0].find("parallax"), std::string::npos) << h.reasons[0];
  EXPECT_FALSE(vio.LatestPose().valid);
}

TEST(VioEstimator, InitializationRecoversGravityScaleAndGyroBias) {
  const Eigen::Vector3d bg(0.01, -0.015, 0.02);
  const RunResult r = RunScene(8.0, bg, 0.0, 11);
  ASSERT_TRUE(r.initialized) << (r.health.reasons.empty() ? "" : r.health.reasons[0]);
  EXPECT_LT(r.init_time, 3.0);
  EXPECT_LT((r.bg_at_init - bg).norm(), 2e-3) << r.bg_at_init.transpose();
  EXPECT_LT(r.roll_pitch_err_deg, 0.5);
  // Metric scale: Sim3 alignment of the tracked positions finds scale ~1.
  const AteResult sim3 = AlignedAte(r.est, r.ref, true);
  EXPECT_NEAR(sim3.scale, 1.0, 0.01);
}

TEST(VioEstimator, TracksSyntheticSceneWithinHalfPercentOfDistance) {
  const RunResult r = RunScene(40.0, Eigen::Vector3d(0.005, -0.003, 0.004), 0.5, 5);
  ASSERT_TRUE(r.initialized);
  EXPECT_EQ(r.health.num_resets, 0) << r.health.last_reset_reason;
  const AteResult se3 = AlignedAte(r.est, r.ref, false);
  EXPECT_GT(se3.path_length, 150.0);
  EXPECT_LT(se3.rmse, 0.005 * se3.path_length) << "ATE " << se3.rmse << " m over " << se3.path_length << " m";
}

TEST(VioEstimator, OutlierRejectionDropsDriftingTracksOnlyWhenEnabled) {
  // Off (default): nothing is ever dropped. On (3 px, VINS-Mono): the drifting tracks are, and the run
  // stays within the half-percent bound.
  const Eigen::Vector3d bg(0.005, -0.003, 0.004);
  const RunResult off = RunScene(30.0, bg, 0.5, 5, SceneOptions(), -1.0, 10);
  EXPECT_EQ(off.outliers_removed, 0);
  VioOptions on = SceneOptions();
  on.outlier_reprojection_px = 3.0;
  const RunResult r = RunScene(30.0, bg, 0.5, 5, on, -1.0, 10);
  ASSERT_TRUE(r.initialized);
  EXPECT_EQ(r.health.num_resets, 0) << r.health.last_reset_reason;
  EXPECT_GT(r.outliers_removed, 20);
  const AteResult se3 = AlignedAte(r.est, r.ref, false);
  EXPECT_LT(se3.rmse, 0.005 * se3.path_length) << "ATE " << se3.rmse << " m over " << se3.path_length << " m";
  const RunResult clean = RunScene(30.0, bg, 0.5, 5, on);
  EXPECT_LT(clean.outliers_removed, r.outliers_removed / 4) << "clean tracks dropped";
}

TEST(VioEstimator, InitializationRejectsImplausibleAlignmentWithReason) {
  // The scene moves at 5 m/s: a 1 m/s plausibility bound must refuse every alignment, and say why.
  VioOptions o = SceneOptions();
  o.init_max_speed = 1.0;
  RunResult r = RunScene(4.0, Eigen::Vector3d::Zero(), 0.0, 11, o);
  EXPECT_FALSE(r.initialized);
  ASSERT_FALSE(r.health.reasons.empty());
  EXPECT_NE(r.health.reasons[0].find("implausible speed"), std::string::npos) << r.health.reasons[0];
  // A scale-uncertainty bound no alignment can meet: refused with the scale and its sigma.
  o = SceneOptions();
  o.init_max_scale_rel_sigma = 1e-9;
  r = RunScene(4.0, Eigen::Vector3d::Zero(), 0.5, 11, o);
  EXPECT_FALSE(r.initialized);
  ASSERT_FALSE(r.health.reasons.empty());
  EXPECT_NE(r.health.reasons[0].find("poorly observed"), std::string::npos) << r.health.reasons[0];
  // With the default bounds the same data initializes.
  EXPECT_TRUE(RunScene(4.0, Eigen::Vector3d::Zero(), 0.5, 11).initialized);
}

TEST(VioEstimator, DetectsAWindowThatHasSwitchedItsVisionOffAndResets) {
  // Tracks turn to noise at 6 s: the solver would go on IMU-only (every reprojection residual is
  // down-weighted by the robust loss). The failure check must notice within about a second and
  // report a reset naming the visual factors; a clean run of the same scene has none.
  const RunResult clean = RunScene(8.0, Eigen::Vector3d::Zero(), 0.5, 5);
  ASSERT_TRUE(clean.initialized);
  EXPECT_EQ(clean.health.num_resets, 0) << clean.health.last_reset_reason;
  EXPECT_GT(clean.health.visual_inlier_ratio, 0.9);
  const RunResult bad = RunScene(8.0, Eigen::Vector3d::Zero(), 0.5, 5, SceneOptions(), 6.0);
  ASSERT_TRUE(bad.initialized);
  EXPECT_GE(bad.health.num_resets, 1);
  EXPECT_NE(bad.health.last_reset_reason.find("visual factors"), std::string::npos) << bad.health.last_reset_reason;
}

// A provider with one scalar block, tied weakly to the oldest pose, so that every marginalization
// keeps it in the prior. From `free_after_slides` on it moves the block to fresh memory at every
// slide without telling VIO (no AppendAddressShift, no AppendMarginalizedBlocks): the fault of a
// provider that frees a block the prior still references.
class MovingBlockProvider : public WindowFactorProvider {
 public:
  explicit MovingBlockProvider(int free_after_slides) : free_after_(free_after_slides) {}
  void AddToProblem(const WindowParameters& w, ceres::Problem* problem) override {
    problem->AddParameterBlock(x_.get(), 1);
    problem->AddResidualBlock(new ceres::AutoDiffCostFunction<Tie, 1, 1, 7>(new Tie), nullptr, x_.get(), w.pose[0]);
  }
  void AddMarginalizationTerms(const WindowParameters& w, MarginalizationKind kind, int leaving_index,
                               MarginalizationInfo* info) override {
    if (kind != MarginalizationKind::kOldest || leaving_index != 0) return;
    info->AddResidualBlock(new ceres::AutoDiffCostFunction<Tie, 1, 1, 7>(new Tie), nullptr, {x_.get(), w.pose[0]},
                           {1});
  }
  void AppendLiveBlocks(std::vector<const double*>* blocks) const override {
    if (report_live_) blocks->push_back(x_.get());
  }
  void OnWindowSlid(MarginalizationKind kind, int /*leaving_index*/) override {
    if (kind != MarginalizationKind::kOldest || ++slides_ < free_after_) return;
    auto moved = std::make_unique<double[]>(1);  // allocated before the old one is freed: a new address
    moved[0] = x_[0];
    x_ = std::move(moved);
  }
  bool report_live_ = true;

 private:
  struct Tie {  // x - 0.01 p_x of the oldest pose, unit weight
    template <typename T>
    bool operator()(const T* x, const T* pose, T* r) const {
      r[0] = x[0] - T(0.01) * pose[0];
      return true;
    }
  };
  std::unique_ptr<double[]> x_ = std::make_unique<double[]>(1);
  int free_after_;
  int slides_ = 0;
};

TEST(VioEstimator, DropsAPriorThatReferencesAFreedProviderBlockWithAReason) {
  // Control: the block stays put; its prior is kept and nothing is dropped.
  MovingBlockProvider fixed(1 << 30);
  const RunResult ok = RunScene(8.0, Eigen::Vector3d::Zero(), 0.5, 5, SceneOptions(), -1.0, 0, &fixed);
  ASSERT_TRUE(ok.initialized);
  EXPECT_EQ(ok.health.stale_priors_dropped, 0) << ok.health.last_stale_prior;
  // The block moves after 3 slides: the prior references freed memory. VIO must notice before it
  // reads the block, drop the prior, say why, and go on tracking without a reset.
  MovingBlockProvider moving(3);
  const RunResult r = RunScene(8.0, Eigen::Vector3d::Zero(), 0.5, 5, SceneOptions(), -1.0, 0, &moving);
  ASSERT_TRUE(r.initialized);
  EXPECT_GE(r.health.stale_priors_dropped, 1);
  EXPECT_NE(r.health.last_stale_prior.find("neither a window state nor a live provider block"), std::string::npos)
      << r.health.last_stale_prior;
  EXPECT_EQ(r.health.num_resets, 0) << r.health.last_reset_reason;
  EXPECT_EQ(r.health.state, VioState::kTracking);
  const AteResult se3 = AlignedAte(r.est, r.ref, false);
  EXPECT_LT(se3.rmse, 0.01 * se3.path_length) << "ATE " << se3.rmse << " m over " << se3.path_length << " m";
  // A provider that does not report its live blocks loses its prior too (it is not trusted).
  MovingBlockProvider silent(1 << 30);
  silent.report_live_ = false;
  const RunResult s2 = RunScene(8.0, Eigen::Vector3d::Zero(), 0.5, 5, SceneOptions(), -1.0, 0, &silent);
  EXPECT_GE(s2.health.stale_priors_dropped, 1);
}

}  // namespace
}  // namespace skygvins::vio
