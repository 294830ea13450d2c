#include "estimator/fusion/health.h"

#include <gtest/gtest.h>

namespace skygvins::fusion {
namespace {

StreamHealthInput Base() {
  StreamHealthInput in;
  in.name = "imu";
  in.seen = true;
  in.age_s = 0.01;
  in.rate_hz = 200.0;
  in.nominal_rate_hz = 200.0;
  in.stale_after_s = 1.0;
  return in;
}

TEST(StreamHealth, StaleAtExactBoundary) {
  StreamHealthInput in = Base();
  in.age_s = 0.999;
  EXPECT_EQ(StreamHealth(in).level, HealthLevel::kOk);
  in.age_s = 1.0;
  EXPECT_EQ(StreamHealth(in).level, HealthLevel::kStale);
}

TEST(StreamHealth, RateBand) {
  StreamHealthInput in = Base();
  in.rate_hz = 100.0;  // exactly 0.5x: still in band
  EXPECT_EQ(StreamHealth(in).level, HealthLevel::kOk);
  in.rate_hz = 99.9;
  EXPECT_EQ(StreamHealth(in).level, HealthLevel::kWarn);
  in.rate_hz = 400.0;
  EXPECT_EQ(StreamHealth(in).level, HealthLevel::kOk);
  in.rate_hz = 400.1;
  EXPECT_EQ(StreamHealth(in).level, HealthLevel::kWarn);
}

TEST(StreamHealth, NeverSeen) {
  StreamHealthInput in = Base();
  in.seen = false;
  EXPECT_EQ(StreamHealth(in).level, HealthLevel::kStale);
  in.expected = false;
  EXPECT_EQ(StreamHealth(in).level, HealthLevel::kOk);
}

TEST(StreamHealth, RecentRejectionWarnsWithReason) {
  StreamHealthInput in = Base();
  in.rejected = 3;
  in.last_rejection = "NON_FINITE: imu t_ns=5: gyro/accel not finite";
  in.last_rejection_age_s = 9.99;
  const ComponentHealth h = StreamHealth(in);
  EXPECT_EQ(h.level, HealthLevel::kWarn);
  EXPECT_NE(h.message.find("NON_FINITE"), std::string::npos);
  in.last_rejection_age_s = 10.0;
  EXPECT_EQ(StreamHealth(in).level, HealthLevel::kOk);
}

TEST(RateMeter, MeasuresRate) {
  RateMeter m(10);
  EXPECT_EQ(m.RateHz(), 0.0);
  for (int i = 0; i < 20; ++i) m.Add(static_cast<TimeNs>(i) * 5'000'000);
  EXPECT_NEAR(m.RateHz(), 200.0, 1e-9);
}

TEST(WorstLevel, Order) {
  EXPECT_EQ(WorstLevel(HealthLevel::kOk, HealthLevel::kWarn), HealthLevel::kWarn);
  EXPECT_EQ(WorstLevel(HealthLevel::kError, HealthLevel::kWarn), HealthLevel::kError);
  EXPECT_EQ(WorstLevel(HealthLevel::kError, HealthLevel::kStale), HealthLevel::kStale);
}

}  // namespace
}  // namespace skygvins::fusion
