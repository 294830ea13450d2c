#include "estimator/sky/backprojection.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "estimator/common/geodesy.h"

namespace skygvins::sky {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Scene {
  Eigen::Vector3d anchor = LlaToEcef({31.0256 * kDeg, 121.4337 * kDeg, 12.0});  // SJTU campus
  Eigen::Vector3d rcv = anchor;
  std::unique_ptr<camera::CameraModel> cam = camera::MakeCameraModel(camera::ReferenceSkyFisheye());
  ValidRegion region = ValidRegion::FromCamera(*cam);

  // A satellite 22000 km away from the receiver in direction (az, el) of the receiver's ENU.
  SatelliteInput Sat(int prn, double az_deg, double el_deg) const {
    const Lla l = EcefToLla(rcv);
    const Eigen::Vector3d e = AzElToEnuUnit({az_deg * kDeg, el_deg * kDeg});
    return {SatId{GnssSystem::kGps, prn}, rcv + 2.2e7 * (RotEnuFromEcef(l.lat_rad, l.lon_rad).transpose() * e)};
  }
  SegmentationResult AllSky() const {
    SegmentationResult s;
    s.status = MaskStatus::kOk;
    s.sky = region.ToMask();
    return s;
  }
};

TEST(BackProjection, ZenithLandsOnPrincipalPointOfUprightCamera) {
  Scene sc;
  const SatelliteInput sats[] = {sc.Sat(1, 0.0, 90.0)};
  for (double psi : {0.0, 1.3, -2.9}) {
    SkyCameraPose pose;
    pose.anchor_ecef = sc.anchor;
    pose.yaw_offset_rad = psi;  // yaw does not move the zenith
    pose.q_w_b = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
    const auto v = ClassifySatellites(sats, sc.rcv, pose, *sc.cam, sc.AllSky(), sc.region, {});
    ASSERT_EQ(v.size(), 1u);
    EXPECT_NEAR(v[0].uv.x(), 629.003, 1e-6);
    EXPECT_NEAR(v[0].uv.y(), 503.718, 1e-6);
    EXPECT_NEAR(v[0].el_rad, 90.0 * kDeg, 1e-9);
    EXPECT_EQ(v[0].verdict, Verdict::kLos);
    EXPECT_EQ(v[0].reason, VerdictReason::kSkyPixels);
    EXPECT_DOUBLE_EQ(v[0].sky_fraction, 1.0);
  }
}

TEST(BackProjection, YawOffsetConventionIsEnuFromWorldRotZ) {
  // psi = +90 deg: world +x is ENU north. A northern satellite is on the camera's +x (u > cx) side.
  Scene sc;
  SkyCameraPose pose;
  pose.anchor_ecef = sc.anchor;
  pose.yaw_offset_rad = 90.0 * kDeg;
  const SatelliteInput sats[] = {sc.Sat(3, 0.0, 30.0)};
  const auto v = ClassifySatellites(sats, sc.rcv, pose, *sc.cam, sc.AllSky(), sc.region, {});
  EXPECT_GT(v[0].uv.x(), 629.003 + 300.0) << DescribeVisibility(v[0]);
  EXPECT_NEAR(v[0].uv.y(), 503.718, 0.5);  // receiver ENU vs anchor ENU coincide here
  EXPECT_NEAR(v[0].az_rad, 0.0, 1e-9);
  EXPECT_NEAR(v[0].el_rad, 30.0 * kDeg, 1e-9);
}

TEST(BackProjection, TiltedCameraLooksAtSatellite) {
  // Body pitched 30 deg about world x: its z axis (the camera's optical axis) points south at 60 deg
  // elevation, where the satellite is.
  Scene sc;
  SkyCameraPose pose;
  pose.anchor_ecef = sc.anchor;
  pose.q_w_b = Eigen::Quaterniond(Eigen::AngleAxisd(30.0 * kDeg, Eigen::Vector3d::UnitX()));
  const SatelliteInput sats[] = {sc.Sat(4, 180.0, 60.0), sc.Sat(5, 0.0, 90.0)};
  const auto v = ClassifySatellites(sats, sc.rcv, pose, *sc.cam, sc.AllSky(), sc.region, {});
  EXPECT_NEAR(v[0].uv.x(), 629.003, 1e-5);
  EXPECT_NEAR(v[0].uv.y(), 503.718, 1e-5);
  EXPECT_GT((v[1].uv - Eigen::Vector2d(629.003, 503.718)).norm(), 200.0);
}

TEST(BackProjection, DownLookingCameraSeesNoSatellite) {
  Scene sc;
  SkyCameraPose pose;
  pose.anchor_ecef = sc.anchor;
  pose.q_b_c = Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitY()));
  const SatelliteInput sats[] = {sc.Sat(6, 10.0, 85.0)};
  const auto v = ClassifySatellites(sats, sc.rcv, pose, *sc.cam, sc.AllSky(), sc.region, {});
  EXPECT_EQ(v[0].verdict, Verdict::kOutOfView);
  EXPECT_EQ(v[0].reason, VerdictReason::kBeyondLens);
  EXPECT_FALSE(v[0].projected);
}

// Renders the sky mask of a scene with one wall: the plane 10 m east of the receiver (in ENU),
// 30 m high, 100 m long. A pixel is non-sky when its ray hits the wall.
SegmentationResult WallMask(const Scene& sc, const SkyCameraPose& pose) {
  const Eigen::Matrix3d R_enu_c = Eigen::AngleAxisd(pose.yaw_offset_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                  pose.q_w_b.toRotationMatrix() * pose.q_b_c.toRotationMatrix();
  SegmentationResult s;
  s.status = MaskStatus::kOk;
  s.sky.Reset(sc.cam->width(), sc.cam->height());
  for (int y = 0; y < sc.cam->height(); ++y)
    for (int x = 0; x < sc.cam->width(); ++x) {
      Eigen::Vector3d ray;
      if (!sc.region.Contains(x, y) || !sc.cam->Unproject(Eigen::Vector2d(x, y), &ray)) continue;
      const Eigen::Vector3d d = R_enu_c * ray;
      bool wall = false;
      if (d.x() > 1e-9) {
        const double t = 10.0 / d.x();
        wall = std::abs(t * d.y()) < 50.0 && t * d.z() < 30.0 && t * d.z() > -2.0;
      }
      s.sky.row(y)[x] = wall ? 0 : 255;
    }
  return s;
}

TEST(BackProjection, SatelliteBehindWallIsNlosOpenSkyIsLos) {
  Scene sc;
  sc.rcv = EnuToEcef({0.0, 0.0, 1.5}, sc.anchor);  // receiver 1.5 m above the anchor
  SkyCameraPose pose;
  pose.anchor_ecef = sc.anchor;
  // A non-trivial chain: yaw offset, a slight tilt and heading of the body, a camera mounted
  // rotated about its axis.
  pose.yaw_offset_rad = 0.4;
  pose.q_w_b = Eigen::Quaterniond(Eigen::AngleAxisd(-0.9, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()));
  pose.q_b_c = Eigen::Quaterniond(Eigen::AngleAxisd(2.0, Eigen::Vector3d::UnitZ()));
  const SegmentationResult mask = WallMask(sc, pose);
  // Wall top seen from the receiver: atan(28.5 / 10) = 70.7 deg elevation due east.
  // Elevations >= 40 deg keep every satellite inside the 1280x1024 frame whatever the heading.
  const SatelliteInput sats[] = {sc.Sat(10, 90.0, 40.0), sc.Sat(11, 100.0, 55.0), sc.Sat(12, 90.0, 80.0),
                                 sc.Sat(13, 270.0, 40.0), sc.Sat(14, 0.0, 45.0)};
  const auto v = ClassifySatellites(sats, sc.rcv, pose, *sc.cam, mask, sc.region, {});
  ASSERT_EQ(v.size(), 5u);
  EXPECT_EQ(v[0].verdict, Verdict::kNlos) << DescribeVisibility(v[0]);
  EXPECT_EQ(v[0].reason, VerdictReason::kNonSkyPixels);
  EXPECT_EQ(v[0].sky_fraction, 0.0);
  EXPECT_EQ(v[1].verdict, Verdict::kNlos) << DescribeVisibility(v[1]);
  EXPECT_EQ(v[2].verdict, Verdict::kLos) << DescribeVisibility(v[2]);
  EXPECT_EQ(v[3].verdict, Verdict::kLos) << DescribeVisibility(v[3]);
  EXPECT_EQ(v[4].verdict, Verdict::kLos) << DescribeVisibility(v[4]);
  for (const auto& s : v) EXPECT_TRUE(s.in_image);
  EXPECT_EQ(v[0].id.ToString(), "G10");
  EXPECT_NE(DescribeVisibility(v[0]).find("-> NLOS (NON_SKY_PIXELS)"), std::string::npos) << DescribeVisibility(v[0]);
}

TEST(BackProjection, DegenerateMaskGivesUnknownButKeepsGeometry) {
  Scene sc;
  SkyCameraPose pose;
  pose.anchor_ecef = sc.anchor;
  SegmentationResult frozen;
  frozen.status = MaskStatus::kFrozen;
  const SatelliteInput sats[] = {sc.Sat(7, 45.0, 60.0)};
  const auto v = ClassifySatellites(sats, sc.rcv, pose, *sc.cam, frozen, sc.region, {});
  EXPECT_EQ(v[0].verdict, Verdict::kUnknown);
  EXPECT_EQ(v[0].reason, VerdictReason::kMaskInvalid);
  EXPECT_EQ(v[0].mask_status, MaskStatus::kFrozen);
  EXPECT_TRUE(v[0].in_image);
  EXPECT_NEAR(v[0].el_rad, 60.0 * kDeg, 1e-9);
  EXPECT_NE(DescribeVisibility(v[0]).find("MASK_INVALID: FROZEN"), std::string::npos);
}

TEST(BackProjection, OutOfViewAndBadInputReasons) {
  Scene sc;
  SkyCameraPose pose;
  pose.anchor_ecef = sc.anchor;
  SatelliteInput nan_sat = sc.Sat(20, 0.0, 45.0);
  nan_sat.p_ecef.x() = std::nan("");
  // North at 10 deg elevation: 80 deg from the axis, beyond the image's top/bottom edge (v > 1024).
  const SatelliteInput sats[] = {sc.Sat(21, 0.0, 10.0), sc.Sat(22, 0.0, -15.0), nan_sat};
  const auto v = ClassifySatellites(sats, sc.rcv, pose, *sc.cam, sc.AllSky(), sc.region, {});
  EXPECT_EQ(v[0].verdict, Verdict::kOutOfView);
  EXPECT_EQ(v[0].reason, VerdictReason::kOutsideImage);
  EXPECT_TRUE(v[0].projected);
  EXPECT_GT(v[0].uv.y(), 1024.0);
  EXPECT_EQ(v[1].verdict, Verdict::kOutOfView);
  EXPECT_EQ(v[1].reason, VerdictReason::kBeyondLens);
  EXPECT_EQ(v[2].verdict, Verdict::kUnknown);
  EXPECT_EQ(v[2].reason, VerdictReason::kNonFinite);
  SkyCameraPose bad = pose;
  bad.q_w_b.coeffs().setConstant(std::nan(""));
  const auto w = ClassifySatellites(std::span(sats, 1), sc.rcv, bad, *sc.cam, sc.AllSky(), sc.region, {});
  EXPECT_EQ(w[0].reason, VerdictReason::kNonFinite);
  const auto m = ClassifySatellites(std::span(sats, 1), sc.rcv, pose, *sc.cam, sc.AllSky(),
                                    ValidRegion::Full(100, 100), {});
  EXPECT_EQ(m[0].reason, VerdictReason::kMaskMismatch);
}

TEST(BackProjection, LocalToEcefFollowsTheYawConvention) {
  Scene sc;
  SkyCameraPose pose;
  pose.anchor_ecef = sc.anchor;
  pose.yaw_offset_rad = 90.0 * kDeg;
  const Eigen::Vector3d enu = EcefToEnu(LocalToEcef(pose, {10.0, 0.0, 2.0}), sc.anchor);
  EXPECT_NEAR(enu.x(), 0.0, 1e-6);
  EXPECT_NEAR(enu.y(), 10.0, 1e-6);
  EXPECT_NEAR(enu.z(), 2.0, 1e-6);
}

}  // namespace
}  // namespace skygvins::sky
