#include "estimator/fusion/estimator.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "tests/estimator/fusion/synthetic_gnss.h"

namespace skygvins::fusion {
namespace {

using testing::MakeConstellation;
using testing::MakeEpoch;
using testing::TestEpoch;
using testing::TestReceiverEcef;
using testing::TruthReceiver;

const TimeNs kT0 = TestEpoch().ToTimeNs() + 60 * kNsPerSec;

ImuSample StaticImu(TimeNs t) {
  ImuSample s;
  s.t_ns = t;
  s.accel_m_s2 = Eigen::Vector3d(0.0, 0.0, 9.81);
  return s;
}

std::unique_ptr<Estimator> Make(EstimatorMode mode) {
  EstimatorOptions o;
  o.mode = mode;
  std::string why;
  auto e = Estimator::Create(o, &why);
  EXPECT_TRUE(e) << why;
  return e;
}

TEST(Estimator, CreateRejectsInvalidOptionsWithReason) {
  EstimatorOptions o;
  o.gnss.elevation_mask_deg = -1.0;
  std::string why;
  EXPECT_EQ(Estimator::Create(o, &why), nullptr);
  EXPECT_NE(why.find("gnss.elevation_mask_deg"), std::string::npos);
}

TEST(Estimator, RejectsNonFiniteAndBadTimestamps) {
  auto e = Make(EstimatorMode::kGvins);
  ImuSample s = StaticImu(kT0);
  s.gyro_rad_s.x() = NAN;
  InputStatus st = e->AddImu(s);
  EXPECT_EQ(st.reason, InputReason::kNonFinite);
  EXPECT_STREQ(InputReasonName(st.reason), "NON_FINITE");
  EXPECT_NE(st.message.find("gyro"), std::string::npos);
  EXPECT_EQ(e->AddImu(StaticImu(0)).reason, InputReason::kBadTimestamp);
  EXPECT_EQ(e->AddImu(StaticImu(-5)).reason, InputReason::kBadTimestamp);
  FeatureFrame f;
  f.t_ns = kT0;
  f.features.push_back({1, 10.0, INFINITY});
  EXPECT_EQ(e->AddFeatureFrame(f).reason, InputReason::kNonFinite);
  ImageView v;
  v.t_ns = kT0;
  v.width = 10;
  v.height = 10;
  v.stride_bytes = 5;
  uint8_t buf[100] = {};
  v.data = buf;
  EXPECT_EQ(e->AddImage(v).reason, InputReason::kInvalidSize);
  EXPECT_EQ(e->counters().imu.rejected[static_cast<int>(InputReason::kNonFinite)], 1);
  EXPECT_EQ(e->counters().imu.rejected[static_cast<int>(InputReason::kBadTimestamp)], 2);
  EXPECT_EQ(e->counters().imu.accepted, 0);
}

TEST(Estimator, RejectsInfiniteGnssFieldsNamingTheSatellite) {
  auto e = Make(EstimatorMode::kGvins);
  gnss::EphemerisStore store;
  for (const auto& k : MakeConstellation(TestEpoch())) store.Add(k);
  TruthReceiver rx;
  rx.p_ecef = TestReceiverEcef();
  gnss::ObsEpoch ep = MakeEpoch(store, TestEpoch() + 60.0, rx, 5.0);
  ep.sats[0].signals[0].doppler_hz = INFINITY;
  const InputStatus st = e->AddGnssEpoch(ep);
  EXPECT_EQ(st.reason, InputReason::kNonFinite);
  EXPECT_NE(st.message.find(ep.sats[0].sat.ToString()), std::string::npos) << st.message;
  EXPECT_NE(st.message.find("doppler_hz"), std::string::npos) << st.message;
}

TEST(Estimator, DuplicateAndLate) {
  auto e = Make(EstimatorMode::kGvins);
  ASSERT_TRUE(e->AddImu(StaticImu(kT0)).ok());
  EXPECT_EQ(e->AddImu(StaticImu(kT0)).reason, InputReason::kDuplicate);  // equal IMU timestamps
  for (int i = 1; i <= 100; ++i) ASSERT_TRUE(e->AddImu(StaticImu(kT0 + static_cast<TimeNs>(i) * 5'000'000)).ok());
  // 500 ms of data with a 100 ms window: anything before ~400 ms is processed already.
  const InputStatus late = e->AddImu(StaticImu(kT0 + 2'500'000));
  EXPECT_EQ(late.reason, InputReason::kLate);
  EXPECT_NE(late.message.find("reorder window"), std::string::npos);
  // Within the window: accepted out of order.
  EXPECT_TRUE(e->AddImu(StaticImu(kT0 + 497'500'000)).ok());
  EXPECT_EQ(e->counters().imu.rejected[static_cast<int>(InputReason::kLate)], 1);
  EXPECT_EQ(e->counters().imu.rejected[static_cast<int>(InputReason::kDuplicate)], 1);
}

TEST(Estimator, ClockJumpResetsExplicitly) {
  auto e = Make(EstimatorMode::kGvins);
  for (int i = 0; i < 10; ++i) e->AddImu(StaticImu(kT0 + static_cast<TimeNs>(i) * 5'000'000));
  const InputStatus st = e->AddImu(StaticImu(kT0 + 3600 * kNsPerSec));
  EXPECT_EQ(st.reason, InputReason::kClockJump);
  EXPECT_TRUE(st.ok());
  const EstimatorSnapshot s = e->Snapshot();
  EXPECT_EQ(s.resets, 1);
  EXPECT_NE(s.last_reset_reason.find("clock jump"), std::string::npos);
}

TEST(Estimator, VioModeIgnoresGnssAndSky) {
  auto e = Make(EstimatorMode::kVio);
  gnss::ObsEpoch ep;
  ep.time = TestEpoch();
  ep.sats.resize(1);
  ep.sats[0].sat = SatId{GnssSystem::kGps, 1};
  EXPECT_EQ(e->AddGnssEpoch(ep).reason, InputReason::kIgnoredByMode);
  uint8_t px[4] = {};
  ImageView v{kT0, 2, 2, 2, PixelFormat::kGray8, px};
  EXPECT_EQ(e->AddSkyImage(v).reason, InputReason::kIgnoredByMode);
}

// The synthetic constellation into the estimator and into `store` (which simulates the epochs).
void LoadConstellation(Estimator* e, gnss::EphemerisStore* store) {
  for (const auto& k : MakeConstellation(TestEpoch())) {
    store->Add(k);
    ASSERT_TRUE(e->AddEphemeris(k).ok());
  }
}

// Feeds 200 Hz static IMU and 1 Hz GNSS from the synthetic constellation for `seconds`,
// optionally shuffling arrival within the reorder window.
void Feed(Estimator* e, int seconds, bool shuffle, int gnss_until_s = 1 << 30) {
  gnss::EphemerisStore store;
  LoadConstellation(e, &store);
  TruthReceiver rx;
  rx.p_ecef = TestReceiverEcef();
  struct In {
    TimeNs t;
    bool gnss;
  };
  std::vector<In> ins;
  for (int i = 0; i < seconds * 200; ++i) ins.push_back({kT0 + static_cast<TimeNs>(i) * 5'000'000, false});
  for (int s = 0; s < seconds && s < gnss_until_s; ++s) ins.push_back({kT0 + s * kNsPerSec, true});
  std::sort(ins.begin(), ins.end(), [](const In& a, const In& b) { return a.t < b.t; });
  if (shuffle) {
    std::mt19937 rng(3);
    // Swap neighbours within 40 ms (< 100 ms window).
    for (size_t i = 0; i + 8 < ins.size(); i += 8) std::shuffle(ins.begin() + i, ins.begin() + i + 8, rng);
  }
  std::mt19937 noise(11);
  for (const In& in : ins) {
    if (in.gnss) {
      const gnss::ObsEpoch ep = MakeEpoch(store, gnss::GnssTime::FromGpstNs(in.t), rx, 10.0, 0.3, &noise);
      ASSERT_TRUE(e->AddGnssEpoch(ep).ok());
    } else {
      ASSERT_TRUE(e->AddImu(StaticImu(in.t)).ok());
    }
  }
}

TEST(Estimator, GnssOnlyModeIsLostWhenGnssStops) {
  auto e = Make(EstimatorMode::kGvins);
  EstimatorSnapshot s = e->Snapshot();
  EXPECT_EQ(s.state, EstimatorState::kInitializing);
  EXPECT_NE(s.state_reason.find("GNSS"), std::string::npos) << s.state_reason;
  Feed(e.get(), 20, false, 10);
  // GNSS stopped at 10 s, IMU went on to 20 s, no camera: nothing holds the position, LOST,
  // with the reason (a VIO would have bridged it as DEGRADED).
  s = e->Snapshot();
  EXPECT_EQ(s.state, EstimatorState::kLost) << s.state_reason;
  EXPECT_NE(s.state_reason.find("GNSS absent"), std::string::npos) << s.state_reason;
  bool gnss_stale = false;
  for (const ComponentHealth& h : s.health)
    if (h.name == "gnss") gnss_stale = h.level == HealthLevel::kStale;
  EXPECT_TRUE(gnss_stale);
  EXPECT_FALSE(s.satellites.empty());
}

TEST(Estimator, GnssOnlyGivesGlobalPoseButNeverClaimsGnssVio) {
  auto e = Make(EstimatorMode::kGvins);
  Feed(e.get(), 10, false);
  const EstimatorSnapshot s = e->Snapshot();
  // No forward camera: nothing visual-inertial is fused, so the state must not say GNSS_VIO.
  EXPECT_EQ(s.state, EstimatorState::kDegraded) << s.state_reason;
  EXPECT_NE(s.state_reason.find("GNSS only"), std::string::npos) << s.state_reason;
  ASSERT_TRUE(s.pose.global_valid);
  EXPECT_LT((s.pose.p_ecef - TestReceiverEcef()).norm(), 5.0);
  EXPECT_GE(s.num_used_satellites, 5);
  EXPECT_GT(s.pose.cov_p_enu.trace(), 0.0);
  for (const SatelliteRecord& r : s.satellites) {
    if (r.used) {
      EXPECT_TRUE(r.has_residual);
      EXPECT_GT(r.cn0_dbhz, 0.0);
    }
  }
  const auto poses = e->TakeNewPoses();
  EXPECT_FALSE(poses.empty());
  EXPECT_TRUE(e->TakeNewPoses().empty());
}

TEST(Estimator, GnssOnlyOutputIsDopplerSmoothed) {
  // Static receiver, 10 Hz epochs with 0.5 m of white pseudorange noise (the receiver's reported
  // std). The published poses are the fixes smoothed by their Doppler velocities, so after 10 s
  // their error must be far below a single fix's. The reported covariance stays the single fix's
  // (fix errors correlate over seconds in canyons; the filter assumes them white).
  auto e = Make(EstimatorMode::kGvins);
  gnss::EphemerisStore store;
  LoadConstellation(e.get(), &store);
  TruthReceiver rx;
  rx.p_ecef = TestReceiverEcef();
  std::mt19937 noise(5);
  double se = 0.0;
  int n = 0;
  double fix_sigma_trace = 0.0;
  for (int i = 0; i < 30 * 200; ++i) {
    const TimeNs t = kT0 + static_cast<TimeNs>(i) * 5'000'000;
    ASSERT_TRUE(e->AddImu(StaticImu(t)).ok());
    if (i % 20 == 0) {
      const gnss::ObsEpoch ep = MakeEpoch(store, gnss::GnssTime::FromGpstNs(t), rx, 10.0, 0.5, &noise);
      ASSERT_TRUE(e->AddGnssEpoch(ep).ok());
    }
    for (const PoseEstimate& p : e->TakeNewPoses()) {
      if (!p.global_valid || p.t_ns < kT0 + 10 * kNsPerSec) continue;
      se += (p.p_ecef - rx.p_ecef).squaredNorm();
      fix_sigma_trace += p.cov_p_enu.trace();
      ++n;
    }
  }
  ASSERT_GT(n, 100);
  const double rms = std::sqrt(se / n);
  const double fix_sigma = std::sqrt(fix_sigma_trace / n);  // 3D sigma of one fix, as reported
  // Raw single-epoch fixes on this feed: 2.14 m 3D RMS (measured with the smoothing removed);
  // smoothed: 0.20 m.
  EXPECT_LT(rms, 0.6) << "3D RMS of the published poses over 10-30 s";
  // The reported covariance is the single fix's, not the filter's optimistic one.
  EXPECT_GT(fix_sigma, 2.0 * rms);
}

TEST(Estimator, FixBasedPoseIsTheBodyNotTheAntenna) {
  // Before the GNSS-VI alignment (and without VIO) the pose comes from the fix, which is the
  // antenna's position. Level and static: the vertical part of the lever arm is known from the
  // tilt, its horizontal part (unknown yaw) goes into the covariance. The old code published the
  // antenna: 0.70 m high.
  EstimatorOptions o;
  o.mode = EstimatorMode::kGvins;
  o.p_b_antenna = Eigen::Vector3d(-0.2, 0.0, 0.7);
  std::string why;
  auto e = Estimator::Create(o, &why);
  ASSERT_TRUE(e) << why;
  gnss::EphemerisStore store;
  LoadConstellation(e.get(), &store);
  TruthReceiver rx;
  rx.p_ecef = TestReceiverEcef();  // the antenna
  const Lla lla = EcefToLla(rx.p_ecef);
  const Eigen::Matrix3d R_enu_ecef = RotEnuFromEcef(lla.lat_rad, lla.lon_rad);
  int n = 0;
  for (int i = 0; i < 5 * 200; ++i) {
    const TimeNs t = kT0 + static_cast<TimeNs>(i) * 5'000'000;
    ASSERT_TRUE(e->AddImu(StaticImu(t)).ok());
    if (i % 20 == 0) {
      ASSERT_TRUE(e->AddGnssEpoch(MakeEpoch(store, gnss::GnssTime::FromGpstNs(t), rx, 10.0)).ok());
    }
    for (const PoseEstimate& p : e->TakeNewPoses()) {
      if (!p.global_valid || p.t_ns < kT0 + 2 * kNsPerSec) continue;
      const Eigen::Vector3d d = R_enu_ecef * (p.p_ecef - rx.p_ecef);  // body - antenna, ENU
      EXPECT_NEAR(d.z(), -0.7, 0.02) << "t = " << NsToSec(p.t_ns - kT0) << " s";
      EXPECT_LT(d.head<2>().norm(), 0.05);  // horizontal lever not applied without a heading...
      EXPECT_GE(p.cov_p_enu(0, 0), 0.5 * 0.04);  // ...but accounted for
      ++n;
    }
  }
  EXPECT_GT(n, 20);
}

TEST(Estimator, ReorderedInputGivesTheSameResult) {
  auto a = Make(EstimatorMode::kGvins);
  auto b = Make(EstimatorMode::kGvins);
  Feed(a.get(), 8, false);
  Feed(b.get(), 8, true);
  a->Flush();
  b->Flush();
  const EstimatorSnapshot sa = a->Snapshot(), sb = b->Snapshot();
  ASSERT_TRUE(sa.pose.global_valid);
  ASSERT_TRUE(sb.pose.global_valid);
  EXPECT_LT((sa.pose.p_ecef - sb.pose.p_ecef).norm(), 1e-3);
  EXPECT_LT(sa.pose.q_w_b.angularDistance(sb.pose.q_w_b), 1e-6);
}

}  // namespace
}  // namespace skygvins::fusion
