// SPP on the real data in ../shared/data/gnss_rinex: the accuracy floors of issue 2, fault exclusion
// with an injected 50 m error, and a reason for every unused satellite.
#include "estimator/gnss/spp.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "estimator/common/constants.h"
#include "spp_fixture.h"

namespace skygvins::gnss {
namespace {

using testing::Dataset;
using testing::RunSpp;
using testing::Systems;

class SppEsbc : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { data_ = testing::LoadDataset(testing::kEsbcObs, testing::kEsbcNav); }
  void SetUp() override {
    if (!data_) GTEST_SKIP() << "ESBC data missing in " << testing::RinexDir();
  }
  static std::shared_ptr<const Dataset> data_;
};
std::shared_ptr<const Dataset> SppEsbc::data_;

TEST(SppOptionsTest, DefaultsValidateAndBadValuesNameTheKey) {
  SppOptions o;
  std::string err;
  EXPECT_TRUE(o.Validate(&err)) << err;
  o.elevation_mask_deg = 95;
  EXPECT_FALSE(o.Validate(&err));
  EXPECT_NE(err.find("elevation_mask_deg"), std::string::npos);
  o = SppOptions{};
  o.fde_min_satellites = 4;
  EXPECT_FALSE(o.Validate(&err));
  EXPECT_NE(err.find("fde_min_satellites"), std::string::npos);
  o = SppOptions{};
  o.use_gps = o.use_glonass = o.use_galileo = o.use_beidou = false;
  EXPECT_FALSE(o.Validate(&err));
  EXPECT_NE(err.find("systems"), std::string::npos);
}

TEST(SppMath, ChiSquareQuantiles) {
  // Reference values of the chi-square distribution at 0.999.
  EXPECT_NEAR(ChiSquareQuantile(1, 0.001), 10.828, 0.001);
  EXPECT_NEAR(ChiSquareQuantile(2, 0.001), 13.816, 0.001);
  EXPECT_NEAR(ChiSquareQuantile(5, 0.001), 20.515, 0.001);
  EXPECT_NEAR(ChiSquareQuantile(10, 0.001), 29.588, 0.001);
  EXPECT_NEAR(ChiSquareQuantile(30, 0.001), 59.703, 0.001);
  EXPECT_NEAR(ChiSquareQuantile(4, 0.05), 9.488, 0.001);
  EXPECT_TRUE(std::isnan(ChiSquareQuantile(0, 0.001)));
  EXPECT_EQ(UraIndex(2.0), 0);
  EXPECT_EQ(UraIndex(2.4), 0);
  EXPECT_EQ(UraIndex(2.5), 1);
  EXPECT_DOUBLE_EQ(UraValueM(UraIndex(3.0)), 3.4);
}

TEST_F(SppEsbc, AllSystemsTenDegreeMaskMeetsIssueFloor) {
  const auto s = RunSpp(*data_, Systems("GREC"));
  EXPECT_EQ(s.valid, s.epochs);
  EXPECT_LE(s.rms3d, 1.5) << "3D RMS";
  EXPECT_LE(s.max3d, 2.5) << "worst epoch";
  for (const SppSolution& sol : s.solutions) {
    EXPECT_GE(sol.num_used, 25);
    EXPECT_LT(sol.gdop, 3.0);
    EXPECT_TRUE(std::isfinite(sol.clock_bias_m[0]) && std::isfinite(sol.clock_bias_m[1]) &&
                std::isfinite(sol.clock_bias_m[2]) && std::isfinite(sol.clock_bias_m[3]));
  }
  EXPECT_EQ(s.solutions[0].iono_source, IonoSource::kGpsBroadcast);
  RecordProperty("rms3d_m", std::to_string(s.rms3d));
  std::printf("ESBC GREC: 3D RMS %.3f m, max %.3f m\n", s.rms3d, s.max3d);
}

TEST_F(SppEsbc, EachConstellationAloneWithinFiveMetres) {
  for (const char* sys : {"G", "R", "E", "C"}) {
    const auto s = RunSpp(*data_, Systems(sys));
    EXPECT_EQ(s.valid, s.epochs) << sys;
    EXPECT_LE(s.max3d, 5.0) << sys;
    std::printf("ESBC %s: 3D RMS %.3f m, max %.3f m\n", sys, s.rms3d, s.max3d);
  }
}

TEST_F(SppEsbc, AtmosphericCorrectionsAct) {
  const auto with = RunSpp(*data_, Systems("GREC"));
  SppOptions off = Systems("GREC");
  off.iono = false;
  off.tropo = false;
  const auto without = RunSpp(*data_, off);
  ASSERT_EQ(without.valid, without.epochs);
  EXPECT_GT(std::abs(without.mean_enu.z()) - std::abs(with.mean_enu.z()), 8.0)
      << "height error with corrections " << with.mean_enu.z() << " m, without " << without.mean_enu.z() << " m";
}

TEST_F(SppEsbc, VelocityOfStaticStationIsNearZero) {
  const auto s = RunSpp(*data_, Systems("GREC"));
  double worst = 0.0;
  for (const SppSolution& sol : s.solutions) {
    ASSERT_TRUE(sol.velocity_valid);
    worst = std::max(worst, sol.v_ecef.norm());
    EXPECT_TRUE(std::isfinite(sol.clock_drift_mps));
  }
  EXPECT_LT(worst, 0.2) << "m/s";
}

TEST_F(SppEsbc, OtherWeightModelsAlsoSolve) {
  for (WeightModel w : {WeightModel::kElevationCn0, WeightModel::kPaperEq5}) {
    SppOptions o = Systems("GREC");
    o.weight = w;
    const auto s = RunSpp(*data_, o);
    EXPECT_EQ(s.valid, s.epochs);
    EXPECT_LE(s.max3d, 2.5);
  }
}

TEST_F(SppEsbc, EveryUnusedSatelliteHasAReason) {
  const auto s = RunSpp(*data_, Systems("GREC"));
  int low = 0, disabled = 0;
  for (size_t i = 0; i < s.solutions.size(); ++i) {
    const SppSolution& sol = s.solutions[i];
    ASSERT_EQ(sol.sats.size(), data_->epochs[i].sats.size());
    int used = 0;
    for (const SatSolution& ss : sol.sats) {
      used += ss.reason == SatReason::kUsed;
      if (ss.reason == SatReason::kLowElevation) {
        ++low;
        EXPECT_LT(ss.el_rad, 10.0 * kDegToRad) << ss.sat.ToString();
      }
      if (ss.reason == SatReason::kUsed) {
        EXPECT_GE(ss.el_rad, 10.0 * kDegToRad);
      }
      disabled += ss.reason == SatReason::kSystemDisabled;
      if (ss.reason == SatReason::kSystemDisabled) {
        EXPECT_EQ(ss.sat.system, GnssSystem::kSbas);
      }
    }
    EXPECT_EQ(used, sol.num_used);
  }
  EXPECT_GT(low, 100);
  EXPECT_EQ(disabled, 518);  // the SBAS records of PROVENANCE.md
}

// Inject a 50 m error on one used satellite per epoch, rotating through the satellites.
TEST_F(SppEsbc, InjectedFiftyMetreFaultIsExcluded) {
  const SppOptions o = Systems("GREC");
  int tested = 0;
  for (size_t i = 0; i < data_->epochs.size(); i += 6) {
    const SppSolution clean = SolveSpp(data_->epochs[i], data_->nav, o);
    ASSERT_TRUE(clean.valid());
    // Choose the k-th used satellite.
    std::vector<size_t> used;
    for (size_t j = 0; j < clean.sats.size(); ++j)
      if (clean.sats[j].reason == SatReason::kUsed) used.push_back(j);
    const size_t victim = used[(i / 6) % used.size()];
    ObsEpoch faulty = data_->epochs[i];
    for (SignalObs& sig : faulty.sats[victim].signals)
      if (sig.band == clean.sats[victim].band && sig.attr == clean.sats[victim].attr) sig.pseudorange_m += 50.0;
    const SppSolution sol = SolveSpp(faulty, data_->nav, o);
    ASSERT_TRUE(sol.valid()) << SppStatusName(sol.status);
    EXPECT_EQ(sol.sats[victim].reason, SatReason::kFdeExcluded) << faulty.sats[victim].sat.ToString();
    EXPECT_EQ(sol.CountReason(SatReason::kFdeExcluded), 1);
    EXPECT_NEAR(sol.sats[victim].residual_m, 50.0, 5.0);
    EXPECT_LT((sol.p_ecef - clean.p_ecef).norm(), 0.5);
    // Without FDE the chi-square test flags the epoch.
    SppOptions no_fde = o;
    no_fde.fde = false;
    EXPECT_EQ(SolveSpp(faulty, data_->nav, no_fde).status, SppStatus::kChiSquareFailed);
    ++tested;
  }
  EXPECT_GE(tested, 20);
}

TEST_F(SppEsbc, FaultWithFewerThanSixSatellitesIsNotExcluded) {
  // GPS only, keep the five highest satellites, fault one: the test fails, nothing is excluded.
  const SppOptions o = Systems("G");
  const SppSolution clean = SolveSpp(data_->epochs[0], data_->nav, o);
  ASSERT_TRUE(clean.valid());
  std::vector<std::pair<double, size_t>> by_el;
  for (size_t j = 0; j < clean.sats.size(); ++j)
    if (clean.sats[j].reason == SatReason::kUsed) by_el.push_back({-clean.sats[j].el_rad, j});
  std::sort(by_el.begin(), by_el.end());
  ASSERT_GE(by_el.size(), 5u);
  ObsEpoch five;
  five.time = data_->epochs[0].time;
  for (int k = 0; k < 5; ++k) five.sats.push_back(data_->epochs[0].sats[by_el[k].second]);
  for (SignalObs& sig : five.sats[1].signals) sig.pseudorange_m += 50.0;
  const SppSolution sol = SolveSpp(five, data_->nav, o);
  EXPECT_EQ(sol.status, SppStatus::kChiSquareFailed);
  EXPECT_EQ(sol.CountReason(SatReason::kFdeExcluded), 0);
}

TEST_F(SppEsbc, ReasonsForBadInput) {
  const SppOptions o = Systems("GREC");
  ObsEpoch e = data_->epochs[3];
  const SppSolution clean = SolveSpp(e, data_->nav, o);
  std::vector<size_t> used;
  for (size_t j = 0; j < clean.sats.size(); ++j)
    if (clean.sats[j].reason == SatReason::kUsed) used.push_back(j);
  ASSERT_GE(used.size(), 10u);
  auto set_pr = [&](size_t j, double v) {
    for (SignalObs& s : e.sats[j].signals)
      if (s.band == clean.sats[j].band && s.attr == clean.sats[j].attr) s.pseudorange_m = v;
  };
  set_pr(used[0], std::numeric_limits<double>::quiet_NaN());       // flagged valid but NaN
  set_pr(used[1], std::numeric_limits<double>::infinity());
  set_pr(used[2], 1234.0);                                          // not a GNSS range
  e.sats[used[3]].sat.prn = 57;                                     // no ephemeris for this PRN
  for (SignalObs& s : e.sats[used[4]].signals) s.cn0_dbhz = -std::numeric_limits<double>::infinity();
  for (SignalObs& s : e.sats[used[5]].signals) s.pseudorange_m = std::numeric_limits<double>::quiet_NaN(), s.flags = 0;
  // Unhealthy: a store whose records for used[6] are flagged.
  EphemerisStore nav = data_->nav;
  const SatId sick = e.sats[used[6]].sat;
  EphemerisStore rebuilt;
  rebuilt.iono_gps = nav.iono_gps;
  for (KeplerEphemeris k : nav.AllKepler()) {
    if (k.sat == sick) k.health = 1;
    rebuilt.Add(k);
  }
  for (GlonassEphemeris g : nav.AllGlonass()) {
    if (g.sat == sick) g.health = 1;
    rebuilt.Add(g);
  }
  const SppSolution sol = SolveSpp(e, rebuilt, o);
  ASSERT_TRUE(sol.valid()) << SppStatusName(sol.status);
  EXPECT_EQ(sol.sats[used[0]].reason, SatReason::kNonFinite);
  EXPECT_EQ(sol.sats[used[1]].reason, SatReason::kNonFinite);
  EXPECT_EQ(sol.sats[used[2]].reason, SatReason::kOutOfRange);
  EXPECT_EQ(sol.sats[used[3]].reason, SatReason::kNoEphemeris);
  EXPECT_EQ(sol.sats[used[4]].reason, SatReason::kNonFinite);
  EXPECT_EQ(sol.sats[used[5]].reason, SatReason::kNoPseudorange);
  EXPECT_EQ(sol.sats[used[6]].reason, SatReason::kUnhealthy);
  EXPECT_TRUE(sol.p_ecef.allFinite());
  // A stale store (epoch far from any toe) gives STALE_EPHEMERIS for everything.
  ObsEpoch late = data_->epochs[0];
  late.time = late.time + 3 * 86400.0;
  const SppSolution st = SolveSpp(late, data_->nav, o);
  EphemerisStore no_iono = rebuilt;
  no_iono.iono_gps.valid = false;
  EXPECT_EQ(SolveSpp(data_->epochs[0], no_iono, o).iono_source, IonoSource::kDefault);
  EXPECT_EQ(st.status, SppStatus::kTooFewSatellites);
  EXPECT_GT(st.CountReason(SatReason::kStaleEphemeris), 30);
}

class SppGeonet : public ::testing::TestWithParam<std::pair<const char*, double>> {};

TEST_P(SppGeonet, GpsRinex2MatchesOrBeatsRtklib) {
  const std::string st = GetParam().first;
  const auto d = testing::LoadDataset(st + "0920.05o", st + "0920.05n");
  if (!d) GTEST_SKIP() << "GEONET data missing";
  const auto s = RunSpp(*d, Systems("G"));
  EXPECT_EQ(s.valid, s.epochs);
  EXPECT_LE(s.rms3d, GetParam().second) << "RTKLIB 3D RMS from PROVENANCE.md";
  std::printf("GEONET %s: 3D RMS %.3f m (RTKLIB %.2f), max %.3f m\n", st.c_str(), s.rms3d, GetParam().second, s.max3d);
}
INSTANTIATE_TEST_SUITE_P(Stations, SppGeonet,
                         ::testing::Values(std::make_pair("0759", 1.21), std::make_pair("3040", 1.49)),
                         [](const auto& p) { return std::string("station_") + p.param.first; });

}  // namespace
}  // namespace skygvins::gnss
