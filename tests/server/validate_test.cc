#include "server/validate.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace skygvins::server {
namespace {

constexpr int64_t kT = 1'400'000'000LL * 1'000'000'000LL;  // a 2024 GPST instant in ns

void Header(skygvins_dds::StampHeader& h, const char* robot = "robot1") {
  h.robot_id(robot);
  h.sensor_id("s0");
  h.stamp_ns(kT);
}

skygvins_dds::ImuSample GoodImu() {
  skygvins_dds::ImuSample s;
  Header(s.header());
  s.accel_mps2().z(9.81);
  return s;
}

TEST(SampleValidation, AcceptsAGoodImuSample) { EXPECT_TRUE(Validate(GoodImu()).ok()); }

TEST(SampleValidation, RejectsNonFiniteImuNamingTheField) {
  auto s = GoodImu();
  s.gyro_radps().y(std::numeric_limits<double>::quiet_NaN());
  const Verdict v = Validate(s);
  EXPECT_EQ(v.reason, Reject::kNonFinite);
  EXPECT_NE(v.message.find("imu.gyro_radps.y"), std::string::npos) << v.message;
  s = GoodImu();
  s.accel_mps2().x(std::numeric_limits<double>::infinity());
  EXPECT_EQ(Validate(s).reason, Reject::kNonFinite);
}

TEST(SampleValidation, RejectsImuBeyondSensorRange) {
  auto s = GoodImu();
  s.accel_mps2().z(200.0);  // > 16 g
  EXPECT_EQ(Validate(s).reason, Reject::kInvalidValue);
}

TEST(SampleValidation, RejectsBadTimestamps) {
  auto s = GoodImu();
  s.header().stamp_ns(0);
  EXPECT_EQ(Validate(s).reason, Reject::kBadTimestamp);
  s.header().stamp_ns(-5);
  EXPECT_EQ(Validate(s).reason, Reject::kBadTimestamp);
  s.header().stamp_ns(kMaxStampNs + 1);
  EXPECT_EQ(Validate(s).reason, Reject::kBadTimestamp);
  s.header().stamp_ns(kMaxStampNs);
  EXPECT_TRUE(Validate(s).ok());
}

TEST(SampleValidation, RejectsBadIds) {
  EXPECT_TRUE(ValidRobotId("robot-1.a_B"));
  EXPECT_FALSE(ValidRobotId(""));
  EXPECT_FALSE(ValidRobotId("a b"));
  EXPECT_FALSE(ValidRobotId("a/b"));
  EXPECT_FALSE(ValidRobotId(std::string(65, 'a')));
  EXPECT_TRUE(ValidRobotId(std::string(64, 'a')));
  auto s = GoodImu();
  s.header().robot_id("bad robot");
  EXPECT_EQ(Validate(s).reason, Reject::kInvalidId);
  s = GoodImu();
  s.header().sensor_id("");
  EXPECT_EQ(Validate(s).reason, Reject::kInvalidId);
}

TEST(SampleValidation, ImageSizeMustMatch) {
  skygvins_dds::SkyImage s;
  Header(s.header());
  s.width(4);
  s.height(2);
  s.step(12);
  s.encoding("bgr8");
  s.pixels().resize(24);
  EXPECT_TRUE(Validate(s).ok());
  s.pixels().resize(23);
  EXPECT_EQ(Validate(s).reason, Reject::kInvalidSize);
  s.pixels().resize(24);
  s.step(11);  // < width * 3
  EXPECT_EQ(Validate(s).reason, Reject::kInvalidSize);
  s.step(12);
  s.encoding("yuv422");
  EXPECT_EQ(Validate(s).reason, Reject::kInvalidValue);
  s.encoding("bgr8");
  s.exposure_us(std::nanf(""));
  EXPECT_EQ(Validate(s).reason, Reject::kNonFinite);
}

TEST(SampleValidation, FeatureTracks) {
  skygvins_dds::FeatureFrame f;
  Header(f.header());
  f.width(640);
  f.height(480);
  skygvins_dds::FeatureTrack t;
  t.u_px(10);
  t.v_px(20);
  t.track_length(1);
  f.tracks().push_back(t);
  EXPECT_TRUE(Validate(f).ok());
  f.tracks()[0].x_norm(std::nanf(""));
  const Verdict v = Validate(f);
  EXPECT_EQ(v.reason, Reject::kNonFinite);
  EXPECT_NE(v.message.find("features.tracks[0].x_norm"), std::string::npos);
  f.tracks()[0].x_norm(0);
  f.tracks()[0].u_px(5000);
  EXPECT_EQ(Validate(f).reason, Reject::kInvalidValue);
}

skygvins_dds::GnssObsEpoch GoodEpoch() {
  skygvins_dds::GnssObsEpoch e;
  Header(e.header());
  e.week(2300);
  e.rcv_tow_s(345600.0);
  e.leap_s(18);
  skygvins_dds::GnssSignalObs o;
  o.gnss_id(skygvins_dds::GNSS_ID_GPS);
  o.sv_id(5);
  o.pseudorange_m(2.2e7);
  o.cn0_dbhz(42);
  o.trk_stat(skygvins_dds::TRK_PR_VALID);
  e.signals().push_back(o);
  return e;
}

TEST(SampleValidation, GnssEpoch) {
  EXPECT_TRUE(Validate(GoodEpoch()).ok());
  auto e = GoodEpoch();
  e.signals()[0].pseudorange_m(std::nan(""));
  Verdict v = Validate(e);
  EXPECT_EQ(v.reason, Reject::kNonFinite);
  EXPECT_NE(v.message.find("gnss_obs.signals[0].pseudorange_m"), std::string::npos);
  e = GoodEpoch();
  e.signals()[0].pseudorange_m(1000.0);  // not a satellite range
  EXPECT_EQ(Validate(e).reason, Reject::kInvalidValue);
  e.signals()[0].trk_stat(0);            // ...unless flagged invalid
  EXPECT_TRUE(Validate(e).ok());
  e = GoodEpoch();
  e.signals()[0].gnss_id(4);             // IMES: not supported
  EXPECT_EQ(Validate(e).reason, Reject::kInvalidValue);
  e = GoodEpoch();
  e.signals()[0].cn0_dbhz(-1);
  EXPECT_EQ(Validate(e).reason, Reject::kInvalidValue);
  e = GoodEpoch();
  e.rcv_tow_s(604800.0);
  EXPECT_EQ(Validate(e).reason, Reject::kInvalidValue);
}

TEST(SampleValidation, Ephemerides) {
  skygvins_dds::KeplerEphemeris k;
  Header(k.header());
  k.gnss_id(skygvins_dds::GNSS_ID_GPS);
  k.sv_id(3);
  k.sqrt_a(5153.6);
  k.ecc(0.01);
  k.toe_s(7200);
  k.toc_s(7200);
  EXPECT_TRUE(Validate(k).ok());
  k.ecc(1.0);
  EXPECT_EQ(Validate(k).reason, Reject::kInvalidValue);
  k.ecc(0.01);
  k.af1_sps(std::nan(""));
  const Verdict v = Validate(k);
  EXPECT_EQ(v.reason, Reject::kNonFinite);
  EXPECT_NE(v.message.find("eph_kepler.af1_sps"), std::string::npos);
  k.af1_sps(0);
  k.gnss_id(skygvins_dds::GNSS_ID_GLONASS);  // GLONASS has its own type
  EXPECT_EQ(Validate(k).reason, Reject::kInvalidValue);

  skygvins_dds::GlonassEphemeris g;
  Header(g.header());
  g.sv_id(7);
  g.freq_num(-7);
  g.pos_m()[0] = 2.55e7;
  EXPECT_TRUE(Validate(g).ok());
  g.freq_num(7);
  EXPECT_EQ(Validate(g).reason, Reject::kInvalidValue);
  g.freq_num(0);
  g.pos_m()[0] = 7e6;  // LEO radius: not GLONASS
  EXPECT_EQ(Validate(g).reason, Reject::kInvalidValue);
}

}  // namespace
}  // namespace skygvins::server
