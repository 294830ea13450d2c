// The sky gate with the real sky module: a synthetic fisheye image whose southern half is sky
// and northern half a building; satellites are back-projected with a known attitude.
#include "estimator/fusion/sky_gate.h"

#include <gtest/gtest.h>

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
  // An earlier one is reused (current attitude) up to max_mask_reuse_s, not beyond.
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

}  // namespace
}  // namespace skygvins::fusion
