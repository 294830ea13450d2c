// The early-release watermark of a robot's reorder buffer (server/stream_watermark.h), and the
// buffer releasing up to it: a 200 Hz IMU with a 5 Hz sky camera whose images arrive late.
#include "server/stream_watermark.h"

#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

#include "server/reorder_buffer.h"

namespace skygvins::server {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int64_t kMs = 1'000'000;
constexpr size_t kImu = 0, kSky = 1;

TEST(StreamWatermark, NoStreamNoLimit) {
  StreamWatermark<2> w(std::chrono::seconds(2));
  EXPECT_EQ(w.Watermark(Clock::now()), StreamWatermark<2>::kNone);
}

TEST(StreamWatermark, PredictsEachStreamsNextStampAndTheSlowestHolds) {
  StreamWatermark<2> w(std::chrono::seconds(2));
  const auto now = Clock::now();
  for (int64_t t = 1000 * kMs; t <= 1050 * kMs; t += 5 * kMs) w.Observe(kImu, t, now);
  EXPECT_EQ(w.period(kImu), 5 * kMs);
  EXPECT_EQ(w.Watermark(now), 1050 * kMs + 4 * kMs);  // last + 0.8 period
  w.Observe(kSky, 1000 * kMs, now);                   // seen once: period unknown, holds at its stamp
  EXPECT_EQ(w.Watermark(now), 1000 * kMs);
  w.Observe(kSky, 1200 * kMs, now);
  EXPECT_EQ(w.period(kSky), 200 * kMs);
  EXPECT_EQ(w.Watermark(now), 1054 * kMs);            // the sky camera is ahead: the IMU limits
  for (int64_t t = 1055 * kMs; t <= 1400 * kMs; t += 5 * kMs) w.Observe(kImu, t, now);
  EXPECT_EQ(w.Watermark(now), 1200 * kMs + 160 * kMs);  // the 1.4 s image is due and not here yet
}

TEST(StreamWatermark, LostSamplesDoNotLengthenThePeriod) {
  StreamWatermark<2> w(std::chrono::seconds(2));
  const auto now = Clock::now();
  for (int64_t t : {0, 5, 10, 25, 30, 50, 55}) w.Observe(kImu, (1000 + t) * kMs, now);
  EXPECT_EQ(w.period(kImu), 5 * kMs);
}

TEST(StreamWatermark, ASilentStreamStopsHoldingOthersBack) {
  StreamWatermark<2> w(std::chrono::seconds(2));
  const auto t0 = Clock::now();
  w.Observe(kSky, 1000 * kMs, t0);
  w.Observe(kSky, 1200 * kMs, t0);
  w.Observe(kImu, 1500 * kMs, t0 + std::chrono::seconds(3));
  w.Observe(kImu, 1505 * kMs, t0 + std::chrono::seconds(3));
  EXPECT_EQ(w.Watermark(t0 + std::chrono::seconds(1)), 1360 * kMs);  // sky still active
  EXPECT_EQ(w.Watermark(t0 + std::chrono::seconds(3)), 1509 * kMs);  // sky silent > 2 s: IMU only
}

// The whole point: a late 5 Hz sky image is neither LATE nor waits for a fixed window, and the
// IMU samples between images are released as soon as the next image is not yet due.
TEST(StreamWatermark, LateSkyImageIsOrderedInAndImuFlowsWithoutTheWindow) {
  StreamWatermark<2> w(std::chrono::seconds(2));
  ReorderBuffer<int64_t> b(/*window_ns=*/1000 * kMs, 4096);
  std::vector<int64_t> out;
  const auto sink = [&](int64_t&& v) { out.push_back(v); };
  const auto now = Clock::now();
  auto arrive = [&](size_t s, int64_t t) {
    w.Observe(s, t, now);
    ASSERT_EQ(b.Push(t, t, sink), ReorderBuffer<int64_t>::PushResult::kOk) << t;
    b.ReleaseUpTo(w.Watermark(now), sink);
  };
  // The 0 and 200 ms images come right after the IMU sample of their stamp.
  for (int64_t t = 0; t <= 390 * kMs; t += 5 * kMs) {
    arrive(kImu, t);
    if (t == 0 || t == 200 * kMs) arrive(kSky, t);
  }
  // The 400 ms image is due: IMU samples after 360 ms wait (the sky stream allows <= 360 ms).
  EXPECT_EQ(out.back(), 360 * kMs);
  for (int64_t t = 395 * kMs; t <= 550 * kMs; t += 5 * kMs) arrive(kImu, t);
  EXPECT_EQ(out.back(), 360 * kMs);
  arrive(kSky, 400 * kMs);  // 150 ms late, within the window: ordered in, not LATE
  EXPECT_EQ(b.late(), 0);
  EXPECT_EQ(out.back(), 554 * kMs - 4 * kMs);  // IMU-limited again: up to the 550 ms sample
  std::vector<int64_t> sorted = out;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(out, sorted);
  EXPECT_NE(std::find(out.begin(), out.end(), 400 * kMs), out.end());
}

}  // namespace
}  // namespace skygvins::server
