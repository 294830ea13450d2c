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

}  // namespace
}  // namespace skygvins::gnss
