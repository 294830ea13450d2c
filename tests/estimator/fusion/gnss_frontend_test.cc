#include "estimator/fusion/gnss_frontend.h"

#include <random>

#include <gtest/gtest.h>

#include "estimator/fusion/gnss_wls.h"
#include "tests/estimator/fusion/synthetic_gnss.h"

namespace skygvins::fusion {
namespace {

using testing::MakeConstellation;
using testing::MakeEpoch;
using testing::TestEpoch;
using testing::TestReceiverEcef;
using testing::TruthReceiver;

struct Fixture {
  EstimatorOptions opt;
  gnss::EphemerisStore store;
  std::unique_ptr<GnssFrontEnd> fe;
  TruthReceiver rx;
  Fixture() {
    opt.mode = EstimatorMode::kGvins;
    opt.gnss.min_lock_epochs = 1;
    fe = std::make_unique<GnssFrontEnd>(opt);
    for (const auto& e : MakeConstellation(TestEpoch())) {
      store.Add(e);
      EXPECT_TRUE(fe->AddEphemeris(e).ok());
    }
    rx.p_ecef = TestReceiverEcef();
    rx.v_ecef = Eigen::Vector3d(3.0, -2.0, 1.0);
  }
};

TEST(GnssFrontEnd, RecoversPositionVelocityAndClocksFromExactMeasurements) {
  Fixture f;
  const gnss::ObsEpoch ep = MakeEpoch(f.store, TestEpoch() + 60.0, f.rx, 5.0);
  ASSERT_GE(ep.sats.size(), 8u);
  const GnssEpochResult r = f.fe->Process(ep, ep.time.ToTimeNs(), std::nullopt, SkyQuery{});
  ASSERT_TRUE(r.has_fix) << r.why_no_fix;
  EXPECT_LT((r.p_ecef - f.rx.p_ecef).norm(), 0.2);
  EXPECT_NEAR(r.clock_bias_m[0], f.rx.clock_m[0], 0.2);
  EXPECT_NEAR(r.clock_bias_m[2], f.rx.clock_m[2], 0.2);
  ASSERT_TRUE(r.has_velocity);
  EXPECT_LT((r.v_ecef - f.rx.v_ecef).norm(), 0.02);
  EXPECT_NEAR(r.clock_drift_mps, f.rx.drift_mps, 0.02);
  EXPECT_EQ(r.fde_excluded, 0);
  for (const SatelliteRecord& s : r.sats) {
    EXPECT_TRUE(s.has_azel);
    if (s.used) {
      EXPECT_LT(std::abs(s.pr_residual_m), 0.2) << s.id.ToString();
    }
  }
}

// A receiver clock of 0.5 ms (a TCXO's range, as the simulator's): the epoch is tagged in
// receiver time, so P/c holds 150 km of clock. The Earth rotation must use the geometric travel
// time; rotating by P/c instead moved the fix ~0.2 m east (omega * dt_r * |r_xy|), the floor of
// every GNSS mode on the simulated scenarios.
TEST(GnssFrontEnd, EarthRotationUsesTheGeometricTravelTime) {
  Fixture f;
  f.rx.clock_m[0] = 1.5e5;
  f.rx.clock_m[2] = 1.5e5 + 10.0;
  const gnss::GnssTime t_true = TestEpoch() + 60.0;
  gnss::ObsEpoch ep = MakeEpoch(f.store, t_true, f.rx, 5.0);
  ASSERT_GE(ep.sats.size(), 8u);
  ep.time = t_true + f.rx.clock_m[0] / kSpeedOfLight;  // receiver time tag
  const GnssEpochResult r = f.fe->Process(ep, ep.time.ToTimeNs(), std::nullopt, SkyQuery{});
  ASSERT_TRUE(r.has_fix) << r.why_no_fix;
  const Lla lla = EcefToLla(f.rx.p_ecef);
  const Eigen::Vector3d err_enu = RotEnuFromEcef(lla.lat_rad, lla.lon_rad) * (r.p_ecef - f.rx.p_ecef);
  EXPECT_LT(err_enu.head<2>().norm(), 0.02) << "ENU error " << err_enu.transpose();
  EXPECT_LT(std::abs(err_enu.z()), 0.05) << "ENU error " << err_enu.transpose();
  EXPECT_NEAR(r.clock_bias_m[0], f.rx.clock_m[0], 0.05);
}

TEST(GnssFrontEnd, ElevationMaskKeepsReason) {
  Fixture f;
  f.opt.gnss.elevation_mask_deg = 30.0;
  GnssFrontEnd fe(f.opt);
  for (const auto& e : MakeConstellation(TestEpoch())) fe.AddEphemeris(e);
  const gnss::ObsEpoch ep = MakeEpoch(f.store, TestEpoch() + 60.0, f.rx, 5.0);
  const GnssEpochResult r = fe.Process(ep, ep.time.ToTimeNs(), f.rx.p_ecef, SkyQuery{});
  int low = 0;
  for (const SatelliteRecord& s : r.sats) {
    if (s.el_rad < 30.0 * kDegToRad) {
      EXPECT_EQ(s.reason, SatReason::kLowElevation) << s.id.ToString();
      EXPECT_FALSE(s.used);
      ++low;
    }
  }
  EXPECT_GT(low, 0);
}

TEST(GnssFrontEnd, MissingEphemerisAndBadStdKeepReasons) {
  Fixture f;
  gnss::ObsEpoch ep = MakeEpoch(f.store, TestEpoch() + 60.0, f.rx, 5.0);
  gnss::SatObs ghost = ep.sats.front();
  ghost.sat = SatId{GnssSystem::kGps, 30};  // no ephemeris for G30
  ep.sats.push_back(ghost);
  ep.sats[0].signals[0].pseudorange_std_m = 5.0;
  const GnssEpochResult r = f.fe->Process(ep, ep.time.ToTimeNs(), std::nullopt, SkyQuery{});
  ASSERT_TRUE(r.has_fix);
  EXPECT_EQ(r.sats.back().reason, SatReason::kNoEphemeris);
  EXPECT_EQ(r.sats.front().reason, SatReason::kCodeStd);
  EXPECT_STREQ(SatReasonName(r.sats.back().reason), "NO_EPHEMERIS");
}

TEST(GnssFrontEnd, LockTimeGatesNewSatellites) {
  Fixture f;
  f.opt.gnss.min_lock_epochs = 3;
  GnssFrontEnd fe(f.opt);
  for (const auto& e : MakeConstellation(TestEpoch())) fe.AddEphemeris(e);
  for (int k = 0; k < 3; ++k) {
    const gnss::ObsEpoch ep = MakeEpoch(f.store, TestEpoch() + 60.0 + k, f.rx, 5.0);
    const GnssEpochResult r = fe.Process(ep, ep.time.ToTimeNs(), std::nullopt, SkyQuery{});
    EXPECT_EQ(r.has_fix, k == 2) << k;
    if (k < 2) {
      for (const SatelliteRecord& s : r.sats) EXPECT_EQ(s.reason, SatReason::kLockTime);
    }
  }
}

TEST(GnssFrontEnd, FaultExclusionDropsA50mStep) {
  Fixture f;
  const gnss::ObsEpoch clean = MakeEpoch(f.store, TestEpoch() + 60.0, f.rx, 15.0);
  ASSERT_GE(clean.sats.size(), 7u);
  const SatId bad = clean.sats[2].sat;
  std::mt19937 rng(7);
  const gnss::ObsEpoch ep = MakeEpoch(f.store, TestEpoch() + 60.0, f.rx, 15.0, 0.3, &rng, {{bad, 50.0}});
  // gvins reproduces GVINS, which has no fault detection: the faulty satellite stays in.
  const GnssEpochResult plain = f.fe->Process(ep, ep.time.ToTimeNs(), std::nullopt, SkyQuery{});
  ASSERT_TRUE(plain.has_fix) << plain.why_no_fix;
  EXPECT_EQ(plain.fde_excluded, 0);
  // Our chi-square / leave-one-out pass (skygvins default; here set explicitly on gvins).
  f.opt.gnss.fault_exclusion = true;
  GnssFrontEnd fe(f.opt);
  for (const auto& e : MakeConstellation(TestEpoch())) ASSERT_TRUE(fe.AddEphemeris(e).ok());
  const GnssEpochResult r = fe.Process(ep, ep.time.ToTimeNs(), std::nullopt, SkyQuery{});
  ASSERT_TRUE(r.has_fix) << r.why_no_fix;
  EXPECT_EQ(r.fde_excluded, 1);
  for (const SatelliteRecord& s : r.sats) {
    if (s.id == bad) {
      EXPECT_EQ(s.reason, SatReason::kFdeExcluded);
      EXPECT_FALSE(s.used);
    }
  }
  EXPECT_LT((r.p_ecef - f.rx.p_ecef).norm(), 3.0);
}

TEST(GnssFrontEnd, NlosVerdictNeverContributes) {
  Fixture f;
  f.opt.mode = EstimatorMode::kSkyGvins;
  GnssFrontEnd fe(f.opt);
  for (const auto& e : MakeConstellation(TestEpoch())) fe.AddEphemeris(e);
  const gnss::ObsEpoch ep = MakeEpoch(f.store, TestEpoch() + 60.0, f.rx, 5.0);
  const SatId nlos = ep.sats[1].sat;
  // A sky query that calls everything with negative east component NLOS, the rest LOS.
  SkyQuery q;
  q.classify = [](const Eigen::Vector3d& sat, const Eigen::Vector3d& rcv, Eigen::Vector2d* px, bool* has_px,
                  std::string* why) {
    const AzEl ae = SatelliteAzEl(sat, rcv);
    const Eigen::Vector3d los_enu = AzElToEnuUnit(ae);
    *px = Eigen::Vector2d(los_enu.x(), los_enu.y());
    *has_px = true;
    *why = "test";
    return los_enu.x() < 0.0 ? SkyVerdict::kNlos : SkyVerdict::kLos;
  };
  const GnssEpochResult r = fe.Process(ep, ep.time.ToTimeNs(), f.rx.p_ecef, q);
  int n_nlos = 0;
  for (const SatelliteRecord& s : r.sats) {
    if (s.verdict == SkyVerdict::kNlos) {
      ++n_nlos;
      EXPECT_EQ(s.reason, SatReason::kNlos);
      EXPECT_FALSE(s.used);
      EXPECT_FALSE(s.has_residual);
    }
  }
  EXPECT_GT(n_nlos, 0);
  for (const GnssMeasurement& m : r.meas) {
    const SatelliteRecord& s = r.sats[m.record_index];
    EXPECT_NE(s.verdict, SkyVerdict::kNlos) << m.sat.ToString();
  }
  (void)nlos;
}

TEST(GnssFrontEnd, RejectsCorruptEphemeris) {
  Fixture f;
  gnss::KeplerEphemeris e = MakeConstellation(TestEpoch())[0];
  e.m0 = NAN;
  InputStatus s = f.fe->AddEphemeris(e);
  EXPECT_EQ(s.reason, InputReason::kNonFinite);
  EXPECT_NE(s.message.find("m0"), std::string::npos);
  e = MakeConstellation(TestEpoch())[0];
  e.sqrt_a = 10.0;
  EXPECT_EQ(f.fe->AddEphemeris(e).reason, InputReason::kInvalidValue);
}

TEST(ChiSquare, UpperQuantilesMatchTables) {
  // Tabulated chi-square upper quantiles (alpha = 0.001): dof 1: 10.83, 5: 20.52, 10: 29.59.
  EXPECT_NEAR(ChiSquareUpper(0.001, 5), 20.52, 0.5);
  EXPECT_NEAR(ChiSquareUpper(0.001, 10), 29.59, 0.5);
  EXPECT_NEAR(ChiSquareUpper(0.05, 10), 18.31, 0.3);
}

}  // namespace
}  // namespace skygvins::fusion
