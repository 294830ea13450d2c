#include "estimator/gnss/atmosphere.h"

#include <gtest/gtest.h>

#include "estimator/common/constants.h"

namespace skygvins::gnss {
namespace {

TEST(Saastamoinen, ZenithDelayNearTwoPointFourMetresAtSeaLevel) {
  const Lla sea{55.0 * kDegToRad, 8.0 * kDegToRad, 0.0};
  double zhd = 0, zwd = 0;
  SaastamoinenZenith(sea, 0.7, &zhd, &zwd);
  EXPECT_NEAR(zhd, 2.31, 0.02);  // 2.2768 mm/hPa * 1013.25 hPa / f(lat)
  EXPECT_GT(zwd, 0.05);
  EXPECT_LT(zwd, 0.3);
  EXPECT_NEAR(SaastamoinenDelay(sea, kPi / 2), zhd + zwd, 1e-9);
  // Mapping: 1/cos(zenith); at 10 deg elevation about 5.76 times zenith.
  EXPECT_NEAR(SaastamoinenDelay(sea, 10 * kDegToRad) / (zhd + zwd), 1.0 / std::sin(10 * kDegToRad), 1e-9);
  // Higher station, less atmosphere; below the horizon, no delay.
  EXPECT_LT(SaastamoinenDelay({sea.lat_rad, sea.lon_rad, 2000.0}, kPi / 2), 0.85 * (zhd + zwd));
  EXPECT_EQ(SaastamoinenDelay(sea, -0.1), 0.0);
}

TEST(Niell, MappingFunctionsAgreeWithCosecantHighAndStayBelowItLow) {
  const Lla rcv{55.49 * kDegToRad, 8.46 * kDegToRad, 60.0};
  double mh = 0, mw = 0;
  NiellMapping(rcv, kPi / 2, 177.0, &mh, &mw);
  EXPECT_NEAR(mh, 1.0, 1e-4);  // normalised at zenith (height term ~ 0 for 60 m)
  EXPECT_NEAR(mw, 1.0, 1e-9);
  // At 30 deg the atmosphere is nearly flat: close to 1/sin(el) = 2.
  NiellMapping(rcv, 30 * kDegToRad, 177.0, &mh, &mw);
  EXPECT_NEAR(mh, 2.0, 0.01);
  EXPECT_NEAR(mw, 2.0, 0.01);
  // At 5 deg the curved atmosphere gives clearly less than 1/sin(5 deg) = 11.47 (published NMF ~ 10.2).
  NiellMapping(rcv, 5 * kDegToRad, 177.0, &mh, &mw);
  EXPECT_GT(mh, 9.5);
  EXPECT_LT(mh, 10.8);
  EXPECT_GT(mw, 9.5);
  EXPECT_LT(mw, 11.2);
  const GnssTime t = GnssTime::FromCalendar(TimeSystem::kGpst, {2020, 6, 25, 0, 30, 0.0});
  EXPECT_NEAR(TroposphereDelay(rcv, kPi / 2, t), SaastamoinenDelay(rcv, kPi / 2), 1e-3);
  EXPECT_NEAR(TroposphereDelay(rcv, 10 * kDegToRad, t, TropoMapping::kCosZenith), SaastamoinenDelay(rcv, 10 * kDegToRad), 1e-12);
  EXPECT_LT(TroposphereDelay(rcv, 10 * kDegToRad, t), SaastamoinenDelay(rcv, 10 * kDegToRad));
}

TEST(Klobuchar, DayNightAndObliquity) {
  // ESBC header coefficients.
  KlobucharParams p;
  p.alpha = {4.6566e-09, 1.4901e-08, -5.9605e-08, -1.1921e-07};
  p.beta = {8.1920e+04, 9.8304e+04, -6.5536e+04, -5.2429e+05};
  p.valid = true;
  // At 55 N in June these coefficients give a zero amplitude (night floor all day): test at 20 N.
  const Lla rcv{20.0 * kDegToRad, 8.46 * kDegToRad, 60.0};
  // Local 14:00 (peak) vs local 02:00 (night floor 5 ns * obliquity).
  const double lon_h = 8.46 / 15.0;
  const GnssTime day = GnssTime::FromWeekTow(TimeSystem::kGpst, 2111, 4 * 86400 + (14.0 - lon_h) * 3600);
  const GnssTime night = GnssTime::FromWeekTow(TimeSystem::kGpst, 2111, 4 * 86400 + (2.0 - lon_h) * 3600);
  const AzEl zenith{0.0, kPi / 2};
  const double d_day = KlobucharDelayL1(p, day, rcv, zenith);
  const double d_night = KlobucharDelayL1(p, night, rcv, zenith);
  EXPECT_NEAR(d_night, 5e-9 * kSpeedOfLight * (1 + 16 * std::pow(0.53 - 0.5, 3)), 1e-6);
  EXPECT_GT(d_day, d_night);
  EXPECT_LT(d_day, 15.0);
  const double low = KlobucharDelayL1(p, day, rcv, AzEl{kPi, 10 * kDegToRad});
  EXPECT_GT(low, 2.0 * d_day);  // obliquity factor ~ 2.6 at 10 deg (plus the moved pierce point)
  EXPECT_LT(low, 4.0 * d_day);
  EXPECT_TRUE(DefaultKlobuchar().valid);
  EXPECT_GT(KlobucharDelayL1(DefaultKlobuchar(), day, rcv, zenith), 0.0);
}

// BeiDou's variant (BDS-SIS-ICD-B1I 3.0 5.2.4.7), checked against values worked by hand from the ICD.
TEST(Klobuchar, BeidouVariantByHand) {
  KlobucharParams p;
  p.alpha = {2.0e-8, 3.0e-8, 0.0, 0.0};  // A2 = 2e-8 + 3e-8 |phi_M| (semicircles)
  p.beta = {90000.0, 0.0, 0.0, 0.0};
  p.valid = true;
  // Zenith: the pierce point is the receiver (psi = 0), obliquity 1. 30 N, 120 E: local time at the
  // pierce point = BDT + 8 h, so local 14:00 is BDT 06:00 = GPST 06:00:14.
  const Lla rcv{30.0 * kDegToRad, 120.0 * kDegToRad, 20.0};
  const AzEl zenith{0.0, kPi / 2};
  const double bdt_peak = 6.0 * 3600.0;
  auto at_bdt = [](double tod_s) { return GnssTime::FromWeekTow(TimeSystem::kGpst, 2300, 2 * 86400 + tod_s + 14.0); };
  const double a2 = 2.0e-8 + 3.0e-8 * (30.0 / 180.0);
  EXPECT_NEAR(BeidouKlobucharDelayB1I(p, at_bdt(bdt_peak), rcv, zenith), kSpeedOfLight * (5e-9 + a2), 1e-6);
  // An eighth of the period after the peak: cos(pi/4).
  EXPECT_NEAR(BeidouKlobucharDelayB1I(p, at_bdt(bdt_peak + 90000.0 / 8), rcv, zenith),
              kSpeedOfLight * (5e-9 + a2 * std::cos(kPi / 4)), 1e-6);
  // Night: outside a quarter period from the peak only the 5 ns floor is left.
  EXPECT_NEAR(BeidouKlobucharDelayB1I(p, at_bdt(bdt_peak + 90000.0 / 4 + 60), rcv, zenith), kSpeedOfLight * 5e-9, 1e-6);
  // The formula uses |phi_M| (geographic, not geomagnetic): the mirrored southern receiver sees the same.
  const Lla south{-30.0 * kDegToRad, 120.0 * kDegToRad, 20.0};
  EXPECT_NEAR(BeidouKlobucharDelayB1I(p, at_bdt(bdt_peak), south, zenith),
              BeidouKlobucharDelayB1I(p, at_bdt(bdt_peak), rcv, zenith), 1e-9);
  // Period clamped to [72000, 172800] s: a broadcast 200000 s behaves as 172800 s.
  KlobucharParams longp = p;
  longp.beta = {200000.0, 0.0, 0.0, 0.0};
  EXPECT_NEAR(BeidouKlobucharDelayB1I(longp, at_bdt(bdt_peak + 172800.0 / 8), rcv, zenith),
              kSpeedOfLight * (5e-9 + a2 * std::cos(kPi / 4)), 1e-6);
  // Negative amplitude floors at zero.
  KlobucharParams neg = p;
  neg.alpha = {-1e-7, 0.0, 0.0, 0.0};
  EXPECT_NEAR(BeidouKlobucharDelayB1I(neg, at_bdt(bdt_peak), rcv, zenith), kSpeedOfLight * 5e-9, 1e-6);
  // Obliquity on the 375 km shell: at 10 deg elevation 1 / sqrt(1 - (R cos E / (R + h))^2), at night.
  const double ratio = 6378.0 / (6378.0 + 375.0) * std::cos(10.0 * kDegToRad);
  EXPECT_NEAR(BeidouKlobucharDelayB1I(p, at_bdt(bdt_peak + 43200.0), rcv, AzEl{kPi / 3, 10.0 * kDegToRad}),
              kSpeedOfLight * 5e-9 / std::sqrt(1.0 - ratio * ratio), 1e-6);
  EXPECT_EQ(BeidouKlobucharDelayB1I(p, at_bdt(bdt_peak), rcv, AzEl{0.0, -0.1}), 0.0);
}

}  // namespace
}  // namespace skygvins::gnss
