// GNSS-VI alignment on synthetic data: a local (VIO-frame) trajectory with a known yaw offset and
// anchor, GNSS epochs generated at the true antenna positions, through the real front end.
#include "estimator/fusion/global_aligner.h"

#include <random>

#include <gtest/gtest.h>

#include "estimator/common/constants.h"
#include "estimator/common/geodesy.h"
#include "tests/estimator/fusion/synthetic_gnss.h"

namespace skygvins::fusion {
namespace {

struct Scene {
  EstimatorOptions opt;
  gnss::EphemerisStore store;
  std::unique_ptr<GnssFrontEnd> fe;
  Eigen::Vector3d anchor = testing::TestReceiverEcef();
  double psi = 0.9;  // rad: local world -> ENU
  Eigen::Matrix3d R_ecef_enu;
  std::mt19937 rng{5};
  Scene() {
    opt.mode = EstimatorMode::kGvins;
    opt.gnss.min_lock_epochs = 1;
    opt.p_b_antenna = Eigen::Vector3d(-0.2, 0.0, 0.7);
    fe = std::make_unique<GnssFrontEnd>(opt);
    for (const auto& e : testing::MakeConstellation(testing::TestEpoch())) {
      store.Add(e);
      fe->AddEphemeris(e);
    }
    const Lla a = EcefToLla(anchor);
    R_ecef_enu = RotEnuFromEcef(a.lat_rad, a.lon_rad).transpose();
  }
  // Local state at time s (seconds from start): a loop at 2 m/s.
  LocalState Local(double s) const {
    LocalState l;
    const double w = 0.02;  // rad/s
    l.t_ns = testing::TestEpoch().ToTimeNs() + SecToNs(60.0 + s);
    l.p_w = Eigen::Vector3d(100.0 * std::sin(w * s), 100.0 * (1.0 - std::cos(w * s)), 0.0);
    l.v_w = Eigen::Vector3d(2.0 * std::cos(w * s), 2.0 * std::sin(w * s), 0.0);
    l.q_w_b = Eigen::Quaterniond(Eigen::AngleAxisd(w * s, Eigen::Vector3d::UnitZ()));
    return l;
  }
  GnssEpochResult Epoch(const LocalState& truth) {
    testing::TruthReceiver rx;
    const Eigen::Matrix3d A = R_ecef_enu * Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    rx.p_ecef = anchor + A * (truth.p_w + truth.q_w_b * opt.p_b_antenna);
    rx.v_ecef = A * truth.v_w;
    const gnss::ObsEpoch ep =
        testing::MakeEpoch(store, gnss::GnssTime::FromGpstNs(truth.t_ns), rx, 10.0, 0.5, &rng);
    return fe->Process(ep, truth.t_ns, std::nullopt, SkyQuery{});
  }
};

TEST(GlobalAligner, RecoversYawAndAnchor) {
  Scene sc;
  GlobalAligner al(sc.opt);
  EXPECT_FALSE(al.aligned());
  for (int k = 0; k < 30 && !al.aligned(); ++k) {
    const LocalState l = sc.Local(k * 1.0);
    al.AddEpoch(sc.Epoch(l), l);
    if (!al.aligned()) {
      EXPECT_NE(al.wait_reason().find("waits"), std::string::npos) << al.wait_reason();
    }
  }
  ASSERT_TRUE(al.aligned()) << al.wait_reason();
  EXPECT_NEAR(std::remainder(al.psi() - sc.psi, 2 * kPi), 0.0, 1.0 * kDegToRad);
  EXPECT_LT((al.anchor_ecef() - sc.anchor).norm(), 1.5);
  // A local point maps to its true ECEF position.
  const LocalState l = sc.Local(20.0);
  const Eigen::Vector3d truth = sc.anchor + sc.R_ecef_enu * Eigen::AngleAxisd(sc.psi, Eigen::Vector3d::UnitZ()) * l.p_w;
  EXPECT_LT((al.ToEcef(l.p_w) - truth).norm(), 2.0);
  EXPECT_GT(al.covariance()(0, 0), 0.0);
  EXPECT_LT(al.covariance()(3, 3), 0.01);
}

TEST(GlobalAligner, WaitsForMotionAndSaysSo) {
  Scene sc;
  GlobalAligner al(sc.opt);
  for (int k = 0; k < 20; ++k) {
    LocalState l = sc.Local(0.0);
    l.t_ns += SecToNs(k);
    l.v_w.setZero();
    al.AddEpoch(sc.Epoch(l), l);
  }
  EXPECT_FALSE(al.aligned());
  EXPECT_NE(al.wait_reason().find("motion"), std::string::npos) << al.wait_reason();
}

TEST(GlobalAligner, ReanchorsAfterAnOutageWithLocalDrift) {
  Scene sc;
  GlobalAligner al(sc.opt);
  double s = 0.0;
  for (; s < 30.0; s += 1.0) {
    const LocalState l = sc.Local(s);
    al.AddEpoch(sc.Epoch(l), l);
  }
  ASSERT_TRUE(al.aligned());
  // 60 s outage during which the local frame drifts by 3 m (VIO drift): afterwards the local
  // positions the aligner sees are offset from the truth.
  const Eigen::Vector3d drift(3.0, -1.5, 0.0);
  s += 60.0;
  int epochs_to_converge = -1;
  for (int k = 0; k < 15; ++k, s += 1.0) {
    const LocalState truth = sc.Local(s);
    LocalState seen = truth;
    seen.p_w += drift;
    al.AddEpoch(sc.Epoch(truth), seen);
    const Eigen::Vector3d true_ecef =
        sc.anchor + sc.R_ecef_enu * Eigen::AngleAxisd(sc.psi, Eigen::Vector3d::UnitZ()) * truth.p_w;
    if (epochs_to_converge < 0 && (al.ToEcef(seen.p_w) - true_ecef).norm() < 1.5) epochs_to_converge = k + 1;
  }
  EXPECT_GE(epochs_to_converge, 1);
  EXPECT_LE(epochs_to_converge, 10);
}

}  // namespace
}  // namespace skygvins::fusion
