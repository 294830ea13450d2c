#include "estimator/common/geodesy.h"

#include <cmath>

#include <gtest/gtest.h>

#include "estimator/common/constants.h"

namespace skygvins {
namespace {

TEST(Geodesy, LlaEcefRoundTripOverTheGlobe) {
  for (double lat = -89.5; lat <= 89.5; lat += 7.3) {
    for (double lon = -179.0; lon <= 180.0; lon += 13.1) {
      for (double h : {-100.0, 0.0, 35.0, 20200e3}) {
        const Lla in{lat * kDegToRad, lon * kDegToRad, h};
        const Lla out = EcefToLla(LlaToEcef(in));
        EXPECT_NEAR(out.lat_rad, in.lat_rad, 1e-11);
        EXPECT_NEAR(out.lon_rad, in.lon_rad, 1e-11);
        EXPECT_NEAR(out.height_m, in.height_m, 1e-4);
      }
    }
  }
}

TEST(Geodesy, KnownStationEsbc) {
  // ESBC header APPROX POSITION; reference from Bowring's closed-form solution (an independent method).
  const Lla lla = EcefToLla({3582105.2910, 532589.7313, 5232754.8054});
  EXPECT_NEAR(lla.lat_rad * kRadToDeg, 55.49356276505276, 1e-9);
  EXPECT_NEAR(lla.lon_rad * kRadToDeg, 8.456821388720854, 1e-9);
  EXPECT_NEAR(lla.height_m, 59.4764858931303, 1e-4);
}

TEST(Geodesy, EnuRotationIsOrthonormalAndUpIsUp) {
  const double lat = 31.03 * kDegToRad, lon = 121.44 * kDegToRad;
  const Eigen::Matrix3d r = RotEnuFromEcef(lat, lon);
  EXPECT_LT((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-14);
  const Eigen::Vector3d anchor = LlaToEcef({lat, lon, 10.0});
  const Eigen::Vector3d above = LlaToEcef({lat, lon, 110.0});
  const Eigen::Vector3d enu = EcefToEnu(above, anchor);
  EXPECT_NEAR(enu.x(), 0.0, 1e-6);
  EXPECT_NEAR(enu.y(), 0.0, 1e-6);
  EXPECT_NEAR(enu.z(), 100.0, 1e-6);
  EXPECT_LT((EnuToEcef(enu, anchor) - above).norm(), 1e-6);
}

TEST(Geodesy, AzimuthElevationOfNorthAndEast) {
  const Eigen::Vector3d rcv = LlaToEcef({0.5, 0.3, 0.0});
  const Eigen::Matrix3d r = RotEnuFromEcef(0.5, 0.3);
  const Eigen::Vector3d north_up = r.transpose() * Eigen::Vector3d(0, 1, 1).normalized() * 2e7;
  AzEl ae = SatelliteAzEl(rcv + north_up, rcv);
  EXPECT_NEAR(std::remainder(ae.az_rad, 2 * kPi), 0.0, 1e-9);
  EXPECT_GE(ae.az_rad, 0.0);
  EXPECT_LT(ae.az_rad, 2 * kPi);
  EXPECT_NEAR(ae.el_rad, kPi / 4, 1e-9);
  const Eigen::Vector3d east = r.transpose() * Eigen::Vector3d(1, 0, 0) * 2e7;
  ae = SatelliteAzEl(rcv + east, rcv);
  EXPECT_NEAR(ae.az_rad, kPi / 2, 1e-9);
  EXPECT_NEAR(ae.el_rad, 0.0, 1e-9);
  EXPECT_LT((AzElToEnuUnit(ae) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-9);
}

}  // namespace
}  // namespace skygvins
