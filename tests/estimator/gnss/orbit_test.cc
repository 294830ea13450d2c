#include "estimator/gnss/satellite_state.h"

#include <fstream>

#include <gtest/gtest.h>

#include "estimator/gnss/rinex_nav.h"
#include "test_data.h"

namespace skygvins::gnss {
namespace {

class OrbitTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string path = testing::RinexDir() + "/" + testing::kEsbcNav;
    if (!testing::Exists(path)) GTEST_SKIP() << "missing " << path;
    std::ifstream f(path);
    ReadError err;
    ASSERT_TRUE(ReadRinexNav(f, path, &store_, &err)) << err.ToString();
  }
  // Largest position disagreement between consecutive ephemerides of the same satellite, evaluated
  // halfway between their reference times: checks the orbit model against independent uploads.
  double ConsecutiveKeplerGap(const SatId& sat, int* pairs) const {
    const auto& v = store_.Kepler(sat);
    double worst = 0.0;
    *pairs = 0;
    for (size_t i = 0; i + 1 < v.size(); ++i) {
      const double dt = v[i + 1].toe - v[i].toe;
      if (dt <= 0 || dt > 4 * 3600) continue;
      if (sat.system == GnssSystem::kGalileo && ((v[i].data_source & 0x5) == 0 || (v[i + 1].data_source & 0x5) == 0)) continue;
      const GnssTime mid = v[i].toe + dt / 2;
      const SatState a = KeplerSatState(v[i], mid), b = KeplerSatState(v[i + 1], mid);
      worst = std::max(worst, (a.p_ecef - b.p_ecef).norm());
      ++*pairs;
    }
    return worst;
  }
  EphemerisStore store_;
};

TEST_F(OrbitTest, GpsKeplerOrbitsAreConsistentAcrossUploads) {
  int pairs = 0;
  const double gap = ConsecutiveKeplerGap(SatId{GnssSystem::kGps, 5}, &pairs);
  ASSERT_GT(pairs, 3);
  EXPECT_LT(gap, 5.0);
  const SatState s = KeplerSatState(store_.Kepler(SatId{GnssSystem::kGps, 5})[0], store_.Kepler(SatId{GnssSystem::kGps, 5})[0].toe);
  EXPECT_NEAR(s.p_ecef.norm(), 26560e3, 300e3);  // GPS semi-major axis
  EXPECT_NEAR(s.v_ecef.norm(), 3.2e3, 1.0e3);    // ECEF speed of a MEO satellite
}

TEST_F(OrbitTest, GalileoAndBeidouMeoConsistent) {
  for (GnssSystem sys : {GnssSystem::kGalileo, GnssSystem::kBeidou}) {
    int total = 0;
    double worst = 0.0;
    for (int prn = 6; prn < 40; ++prn) {
      int pairs = 0;
      worst = std::max(worst, ConsecutiveKeplerGap(SatId{sys, prn}, &pairs));
      total += pairs;
    }
    EXPECT_GT(total, 10);
    EXPECT_LT(worst, sys == GnssSystem::kGalileo ? 5.0 : 10.0);
  }
}

TEST_F(OrbitTest, BeidouGeoUsesGeoRotation) {
  const SatId c05{GnssSystem::kBeidou, 5};
  int pairs = 0;
  EXPECT_LT(ConsecutiveKeplerGap(c05, &pairs), 10.0);
  ASSERT_GT(pairs, 3);
  const KeplerEphemeris& e = store_.Kepler(c05)[0];
  const SatState s = KeplerSatState(e, e.toe + 600.0);
  EXPECT_NEAR(s.p_ecef.norm(), 42164e3, 100e3);  // geostationary radius
  EXPECT_LT(s.v_ecef.norm(), 100.0);             // nearly fixed in ECEF (MEO: ~3 km/s)
  // The same elements under a PRN of the second GEO block (C59-C63) give the same orbit,
  // and under a MEO/IGSO PRN (no GEO rotation) a clearly different one.
  KeplerEphemeris geo2 = e, igso = e;
  geo2.sat.prn = 60;
  igso.sat.prn = 30;
  EXPECT_LT((KeplerSatState(geo2, e.toe + 600.0).p_ecef - s.p_ecef).norm(), 1e-6);
  EXPECT_GT((KeplerSatState(igso, e.toe + 600.0).p_ecef - s.p_ecef).norm(), 1e5);
}

TEST_F(OrbitTest, GlonassIntegrationMatchesNextBroadcastState) {
  for (int prn : {1, 8, 17}) {
    const auto& v = store_.Glonass(prn);
    ASSERT_GT(v.size(), 4u);
    int checked = 0;
    for (size_t i = 0; i + 1 < v.size(); ++i) {
      const double dt = v[i + 1].toe - v[i].toe;
      if (dt != 1800.0) continue;
      // Propagate 15 min forward from i and 15 min back from i+1 to the midpoint.
      const GnssTime mid = v[i].toe + 900.0;
      const SatState a = GlonassSatState(v[i], mid), b = GlonassSatState(v[i + 1], mid);
      EXPECT_LT((a.p_ecef - b.p_ecef).norm(), 15.0) << "R" << prn << " at " << mid.ToString();
      EXPECT_LT((a.v_ecef - b.v_ecef).norm(), 0.05);
      ++checked;
    }
    EXPECT_GT(checked, 5);
    // Integration forward then back returns to the broadcast state.
    const SatState at0 = GlonassSatState(v[0], v[0].toe);
    EXPECT_LT((at0.p_ecef - v[0].p_pz90).norm(), 1e-6);
    EXPECT_NEAR(at0.p_ecef.norm(), 25510e3, 100e3);  // GLONASS orbit radius
  }
}

TEST_F(OrbitTest, KeplerVelocityMatchesPositionDifference) {
  const KeplerEphemeris& e = store_.Kepler(SatId{GnssSystem::kGalileo, 3})[0];
  const GnssTime t = e.toe + 1234.0;
  const SatState s = KeplerSatState(e, t);
  const Eigen::Vector3d fd = (KeplerSatState(e, t + 0.5).p_ecef - KeplerSatState(e, t - 0.5).p_ecef);
  EXPECT_LT((fd - s.v_ecef).norm(), 1e-3);
  EXPECT_NEAR(s.clock_drift, e.af1 + 2 * e.af2 * (t - e.toc), 1e-18);
  // Relativistic term bounded by |F| e sqrt(A) (~ 4.4e-10 s/sqrt(m) * e * sqrt(A)).
  EXPECT_LE(std::abs(s.relativity_s), 4.443e-10 * e.e * e.sqrt_a + 1e-15);
}

TEST_F(OrbitTest, SelectionHonoursWindowsAndHealth) {
  const SatId g05{GnssSystem::kGps, 5};
  const GnssTime t = GnssTime::FromCalendar(TimeSystem::kGpst, {2020, 6, 25, 0, 30, 0.0});
  EphStatus st;
  const KeplerEphemeris* e = store_.SelectKepler(g05, t, &st);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(st, EphStatus::kOk);
  EXPECT_LE(std::abs(t - e->toe), 3600.0);
  EXPECT_EQ(store_.SelectKepler(g05, t + 5 * 86400.0, &st), nullptr);
  EXPECT_EQ(st, EphStatus::kStale);
  EXPECT_EQ(store_.SelectKepler(SatId{GnssSystem::kGps, 63}, t, &st), nullptr);
  EXPECT_EQ(st, EphStatus::kNoEphemeris);
  EphemerisStore sick;
  KeplerEphemeris bad = *e;
  bad.health = 1;
  sick.Add(bad);
  EXPECT_EQ(sick.SelectKepler(g05, t, &st), nullptr);
  EXPECT_EQ(st, EphStatus::kUnhealthy);
  // Galileo: an I/NAV record is chosen even when an F/NAV one is nearer.
  const SatId e01{GnssSystem::kGalileo, 1};
  const KeplerEphemeris* ge = store_.SelectKepler(e01, t, &st);
  ASSERT_NE(ge, nullptr);
  EXPECT_NE(ge->data_source & 0x5, 0);
}

TEST(SagnacTest, RotationIsEarthRateTimesTravelTime) {
  const Eigen::Vector3d p(26e6, 0, 0);
  const Eigen::Vector3d r = SagnacRotate(p, 0.075);
  EXPECT_NEAR(r.y(), -26e6 * 7.2921151467e-5 * 0.075, 1e-3);
  EXPECT_NEAR(r.norm(), p.norm(), 1e-6);
}

}  // namespace
}  // namespace skygvins::gnss
