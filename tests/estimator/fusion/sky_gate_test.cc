// The sky gate with the real sky module: a synthetic fisheye image whose southern half is sky
// and northern half a building; satellites are back-projected with a known attitude.
#include "estimator/fusion/sky_gate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "estimator/common/constants.h"
#include "estimator/common/geodesy.h"
#include "tests/estimator/fusion/synthetic_gnss.h"

namespace skygvins::fusion {
namespace {

OwnedImage HalfSky(TimeNs t, int w, int h, double cy) {
  OwnedImage im;
  im.t_ns = t;
  im.width = w;
  im.height = h;
  im.channels = 3;
  im.data.assign(static_cast<size_t>(w) * h * 3, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        im.data[(static_cast<size_t>(y) * w + x) * 3 + c] = y < cy ? 225 - 10 * c : 40 + 3 * ((x + y) % 5);
  return im;
}

Eigen::Vector3d SatAt(const Eigen::Vector3d& rcv, double az_deg, double el_deg) {
  const Lla l = EcefToLla(rcv);
  const Eigen::Vector3d e = AzElToEnuUnit(AzEl{az_deg * kDegToRad, el_deg * kDegToRad});
  return rcv + RotEnuFromEcef(l.lat_rad, l.lon_rad).transpose() * e * 2.0e7;
}

TEST(SkyGate, SouthSkyIsLosNorthBuildingIsNlos) {
  EstimatorOptions o;
  o.mode = EstimatorMode::kSkyGvins;
  o.sky.method = "otsu";
  SkyGate gate(o);
  const TimeNs t = 1'000'000'000'000;
  gate.AddImage(HalfSky(t, o.sky.camera.width, o.sky.camera.height, o.sky.camera.cy));
  const Eigen::Vector3d rcv = testing::TestReceiverEcef();
  // No attitude yet: no verdicts, and the reason says why.
  SkyQuery q0 = gate.Query(t, std::nullopt);
  EXPECT_FALSE(q0.classify);
  EXPECT_NE(q0.status.find("yaw"), std::string::npos) << q0.status;
  SkyGate::Attitude att{rcv, 0.0, Eigen::Quaterniond::Identity()};
  SkyQuery q = gate.Query(t + 100'000'000, att);
  ASSERT_TRUE(q.classify) << q.status;
  Eigen::Vector2d px;
  bool has_px = false;
  std::string why;
  EXPECT_EQ(q.classify(SatAt(rcv, 180.0, 40.0), rcv, &px, &has_px, &why), SkyVerdict::kLos) << why;
  EXPECT_TRUE(has_px);
  EXPECT_LT(px.y(), o.sky.camera.cy);
  EXPECT_EQ(q.classify(SatAt(rcv, 0.0, 40.0), rcv, &px, &has_px, &why), SkyVerdict::kNlos) << why;
  EXPECT_GT(px.y(), o.sky.camera.cy);
  EXPECT_TRUE(gate.last_mask().valid) << gate.last_mask().reason;
  // A yaw offset of 180 deg turns the verdicts around.
  SkyQuery q180 = gate.Query(t, SkyGate::Attitude{rcv, kPi, Eigen::Quaterniond::Identity()});
  ASSERT_TRUE(q180.classify);
  EXPECT_EQ(q180.classify(SatAt(rcv, 0.0, 40.0), rcv, &px, &has_px, &why), SkyVerdict::kLos) << why;
}

TEST(SkyGate, NoImageNearTheEpochFallsBack) {
  EstimatorOptions o;
  SkyGate gate(o);
  const TimeNs t = 1'000'000'000'000;
  gate.AddImage(HalfSky(t, o.sky.camera.width, o.sky.camera.height, o.sky.camera.cy));
  // An image later than the epoch is only used within max_image_offset_s.
  SkyQuery q = gate.Query(t - SecToNs(o.sky.max_image_offset_s) - 1, SkyGate::Attitude{});
  EXPECT_FALSE(q.classify);
  EXPECT_NE(q.status.find("no sky image within"), std::string::npos) << q.status;
  // An earlier one is reused up to max_mask_reuse_s, not beyond.
  q = gate.Query(t + SecToNs(o.sky.max_mask_reuse_s) + 1, SkyGate::Attitude{});
  EXPECT_FALSE(q.classify);
  EXPECT_NE(q.status.find("no sky image within"), std::string::npos) << q.status;
}

TEST(SkyGate, SlowSkyCameraMaskIsReusedWithinTheBound) {
  EstimatorOptions o;
  ASSERT_GT(o.sky.max_mask_reuse_s, o.sky.max_image_offset_s);
  SkyGate gate(o);
  const TimeNs t = 1'000'000'000'000;
  gate.AddImage(HalfSky(t, o.sky.camera.width, o.sky.camera.height, o.sky.camera.cy));
  const Eigen::Vector3d rcv = testing::TestReceiverEcef();
  const SkyQuery q = gate.Query(t + SecToNs(o.sky.max_mask_reuse_s), SkyGate::Attitude{rcv, 0.0, Eigen::Quaterniond::Identity()});
  EXPECT_TRUE(q.classify) << q.status;
  EXPECT_NE(q.status.find("reused"), std::string::npos) << q.status;
}

TEST(SkyGate, BlackImageIsFlaggedAndGivesUnknown) {
  EstimatorOptions o;
  SkyGate gate(o);
  const TimeNs t = 1'000'000'000'000;
  OwnedImage im = HalfSky(t, o.sky.camera.width, o.sky.camera.height, o.sky.camera.cy);
  std::fill(im.data.begin(), im.data.end(), 0);
  gate.AddImage(im);
  const Eigen::Vector3d rcv = testing::TestReceiverEcef();
  SkyQuery q = gate.Query(t, SkyGate::Attitude{rcv, 0.0, Eigen::Quaterniond::Identity()});
  ASSERT_TRUE(q.classify);
  Eigen::Vector2d px;
  bool has_px = false;
  std::string why;
  EXPECT_EQ(q.classify(SatAt(rcv, 180.0, 40.0), rcv, &px, &has_px, &why), SkyVerdict::kUnknown) << why;
  EXPECT_FALSE(gate.last_mask().valid);
  EXPECT_NE(gate.last_mask().reason.find("BLACK"), std::string::npos) << gate.last_mask().reason;
}

// The vehicle turned 180 deg between the image and the epoch: the mask is in the camera frame of
// the image's instant, so the verdict must follow the attitude recorded with the image.
TEST(SkyGate, ReusedMaskUsesTheAttitudeAtTheImageTime) {
  EstimatorOptions o;
  SkyGate gate(o);
  const TimeNs t = 1'000'000'000'000;
  const Eigen::Quaterniond at_image = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond now(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ()));
  gate.AddImage(HalfSky(t, o.sky.camera.width, o.sky.camera.height, o.sky.camera.cy),
                SkyGate::BodyAttitude{at_image, 1});
  const Eigen::Vector3d rcv = testing::TestReceiverEcef();
  Eigen::Vector2d px;
  bool has_px = false;
  std::string why;
  const TimeNs t_epoch = t + SecToNs(0.5 * (o.sky.max_image_offset_s + o.sky.max_mask_reuse_s));
  // Same world frame: the image's attitude (sky to the south) decides, not the epoch's.
  SkyQuery q = gate.Query(t_epoch, SkyGate::Attitude{rcv, 0.0, now, 1});
  ASSERT_TRUE(q.classify) << q.status;
  EXPECT_NE(q.status.find("attitude at the image time"), std::string::npos) << q.status;
  EXPECT_EQ(q.classify(SatAt(rcv, 180.0, 40.0), rcv, &px, &has_px, &why), SkyVerdict::kLos) << why;
  EXPECT_EQ(q.classify(SatAt(rcv, 0.0, 40.0), rcv, &px, &has_px, &why), SkyVerdict::kNlos) << why;
  // Another world frame (e.g. after a VIO reset): the recorded attitude is not comparable, the
  // epoch's is used and the verdicts turn around with it.
  q = gate.Query(t_epoch, SkyGate::Attitude{rcv, 0.0, now, 2});
  ASSERT_TRUE(q.classify) << q.status;
  EXPECT_NE(q.status.find("attitude at the epoch"), std::string::npos) << q.status;
  EXPECT_EQ(q.classify(SatAt(rcv, 180.0, 40.0), rcv, &px, &has_px, &why), SkyVerdict::kNlos) << why;
}

// A satellite 3 px inside the sky next to a roof edge is within an attitude margin of
// 3 x 0.15 deg (5 px): NLOS. The sky module's plain test (margin off, the default) calls it LOS;
// one 20 px inside the sky is LOS either way.
TEST(SkyGate, AttitudeMarginRejectsSatellitesGrazingAnEdge) {
  const Eigen::Vector3d rcv = testing::TestReceiverEcef();
  const TimeNs t = 1'000'000'000'000;
  auto verdict = [&](const EstimatorOptions& o, double px_inside_sky, double* v_px) {
    SkyGate gate(o);
    gate.AddImage(HalfSky(t, o.sky.camera.width, o.sky.camera.height, o.sky.camera.cy));
    SkyQuery q = gate.Query(t, SkyGate::Attitude{rcv, 0.0, Eigen::Quaterniond::Identity()});
    EXPECT_TRUE(q.classify) << q.status;
    // East at 40 deg elevation projects onto the edge row (v = cy); turning towards the south
    // moves it into the sky by ~ radius * angle, radius ~ 470 px at 50 deg off the axis.
    const double az_deg = 90.0 + px_inside_sky / 470.0 * kRadToDeg;
    Eigen::Vector2d px;
    bool has_px = false;
    std::string why;
    const SkyVerdict v = q.classify(SatAt(rcv, az_deg, 40.0), rcv, &px, &has_px, &why);
    *v_px = px.y();
    return v;
  };
  EstimatorOptions margin;
  margin.sky.attitude_sigma_deg = 0.15;
  margin.sky.margin_sigmas = 3.0;
  EstimatorOptions plain;
  ASSERT_EQ(plain.sky.attitude_sigma_deg, 0.0);
  double v = 0.0;
  EXPECT_EQ(verdict(margin, 3.0, &v), SkyVerdict::kNlos);
  EXPECT_GT(margin.sky.camera.cy - v, 1.5);  // really inside the sky
  EXPECT_LT(margin.sky.camera.cy - v, 4.5);
  EXPECT_EQ(verdict(plain, 3.0, &v), SkyVerdict::kLos);
  EXPECT_EQ(verdict(margin, 20.0, &v), SkyVerdict::kLos);
}

// PixelSigma is the first-order pixel motion: a small camera rotation about each axis moves the
// projection by what the finite difference of the fisheye model says.
TEST(SkyGate, PixelSigmaMatchesTheProjectionUnderASmallRotation) {
  const EstimatorOptions o;
  std::string err;
  const std::unique_ptr<camera::CameraModel> cam = camera::MakeCameraModel(o.sky.camera, &err);
  ASSERT_TRUE(cam) << err;
  const double delta = 0.2 * kDegToRad;
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(0.1, 0.05, 1.0), Eigen::Vector3d(0.8, -0.3, 0.5),
                                   Eigen::Vector3d(-0.6, 0.7, 0.2)}) {
    const Eigen::Vector3d d_c = d.normalized();
    Eigen::Vector2d uv0;
    ASSERT_TRUE(cam->Project(d_c, &uv0));
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d axis = Eigen::Vector3d::Unit(k);
      // R_w_c -> R_w_c Exp(delta axis): the direction in the camera frame turns by -delta.
      Eigen::Vector2d uv1;
      ASSERT_TRUE(cam->Project(Eigen::AngleAxisd(-delta, axis) * d_c, &uv1));
      const double moved = (uv1 - uv0).norm();
      const double sigma = SkyGate::PixelSigma(*cam, d_c, delta * delta * axis * axis.transpose());
      EXPECT_NEAR(sigma, moved, 0.03 * moved + 0.01) << "d " << d_c.transpose() << " axis " << k;
    }
  }
  // The optical axis does not move under a rotation about itself.
  EXPECT_LT(SkyGate::PixelSigma(*cam, Eigen::Vector3d::UnitZ(), Eigen::Vector3d(0, 0, 1e-4).asDiagonal()), 1e-6);
  EXPECT_LT(SkyGate::PixelSigma(*cam, -Eigen::Vector3d::UnitZ(), Eigen::Matrix3d::Identity() * 1e-4), 0.0);
}

// A poorly known attitude (the VIO's tilt before its first turn, a fresh yaw offset) gives no
// verdict: UNKNOWN, so the elevation mask decides. A well known one keeps the mask's verdicts.
TEST(SkyGate, UncertainAttitudeGivesUnknown) {
  const Eigen::Vector3d rcv = testing::TestReceiverEcef();
  const TimeNs t = 1'000'000'000'000;
  EstimatorOptions o;
  o.sky.max_attitude_sigma_px = 3.0;  // the gate is an option (off by default)
  auto classify = [&](const EstimatorOptions& opt, const SkyGate::Attitude& att, double az_deg, double el_deg,
                      std::string* why) {
    SkyGate gate(opt);
    gate.AddImage(HalfSky(t, opt.sky.camera.width, opt.sky.camera.height, opt.sky.camera.cy));
    SkyQuery q = gate.Query(t, att);
    EXPECT_TRUE(q.classify) << q.status;
    Eigen::Vector2d px;
    bool has_px = false;
    return q.classify(SatAt(rcv, az_deg, el_deg), rcv, &px, &has_px, why);
  };
  const auto tilt = [](double sigma_deg) {
    const double s = sigma_deg * kDegToRad;
    return Eigen::Vector3d(s * s, s * s, 0.0).asDiagonal().toDenseMatrix();
  };
  const Eigen::Quaterniond I = Eigen::Quaterniond::Identity();
  std::string why;
  // 1 deg of tilt sigma: ~9 px at the sky camera, beyond the 3 px tolerance.
  EXPECT_EQ(classify(o, SkyGate::Attitude{rcv, 0.0, I, 0, tilt(1.0), 0.0}, 180.0, 40.0, &why), SkyVerdict::kUnknown);
  EXPECT_NE(why.find("attitude sigma"), std::string::npos) << why;
  EXPECT_NE(why.find("mask said LOS"), std::string::npos) << why;
  EXPECT_EQ(classify(o, SkyGate::Attitude{rcv, 0.0, I, 0, tilt(1.0), 0.0}, 0.0, 40.0, &why), SkyVerdict::kUnknown);
  // 0.05 deg (a converged VIO): the verdicts stand, with the sigma in the reason.
  EXPECT_EQ(classify(o, SkyGate::Attitude{rcv, 0.0, I, 0, tilt(0.05), 0.0}, 180.0, 40.0, &why), SkyVerdict::kLos);
  EXPECT_NE(why.find("attitude sigma 0."), std::string::npos) << why;
  EXPECT_EQ(classify(o, SkyGate::Attitude{rcv, 0.0, I, 0, tilt(0.05), 0.0}, 0.0, 40.0, &why), SkyVerdict::kNlos);
  // The gate off: the mask decides whatever the attitude's uncertainty.
  EstimatorOptions off = o;
  off.sky.max_attitude_sigma_px = 0.0;
  EXPECT_EQ(classify(off, SkyGate::Attitude{rcv, 0.0, I, 0, tilt(1.0), 0.0}, 180.0, 40.0, &why), SkyVerdict::kLos);
  // A yaw-offset sigma of 1 deg moves a 40 deg satellite by ~8 px but one near the zenith hardly.
  const double psi_var = std::pow(1.0 * kDegToRad, 2);
  EXPECT_EQ(classify(o, SkyGate::Attitude{rcv, 0.0, I, 0, Eigen::Matrix3d::Zero(), psi_var}, 180.0, 40.0, &why),
            SkyVerdict::kUnknown) << why;
  EXPECT_EQ(classify(o, SkyGate::Attitude{rcv, 0.0, I, 0, Eigen::Matrix3d::Zero(), psi_var}, 180.0, 85.0, &why),
            SkyVerdict::kLos) << why;
  // The attitude recorded with a reused image carries its own covariance: it decides.
  SkyGate gate(o);
  gate.AddImage(HalfSky(t, o.sky.camera.width, o.sky.camera.height, o.sky.camera.cy), SkyGate::BodyAttitude{I, 1, tilt(1.0)});
  SkyQuery q = gate.Query(t + SecToNs(0.5), SkyGate::Attitude{rcv, 0.0, I, 1, tilt(0.05), 0.0});
  ASSERT_TRUE(q.classify) << q.status;
  Eigen::Vector2d px;
  bool has_px = false;
  EXPECT_EQ(q.classify(SatAt(rcv, 180.0, 40.0), rcv, &px, &has_px, &why), SkyVerdict::kUnknown) << why;
}

}  // namespace
}  // namespace skygvins::fusion
