#include "server/reorder_buffer.h"

#include <vector>

#include <gtest/gtest.h>

#include "server/bounded_queue.h"

namespace skygvins::server {
namespace {

struct Sink {
  std::vector<int64_t> out;
  std::function<void(int64_t&&)> fn() {
    return [this](int64_t&& v) { out.push_back(v); };
  }
};

TEST(ReorderBuffer, HoldsItemsInsideTheWindow) {
  ReorderBuffer<int64_t> b(100, 64);
  Sink s;
  b.Push(1000, 1000, s.fn());
  b.Push(1050, 1050, s.fn());
  EXPECT_TRUE(s.out.empty());
  b.Push(1100, 1100, s.fn());  // 1000 <= 1100 - 100: released
  EXPECT_EQ(s.out, (std::vector<int64_t>{1000}));
}

TEST(ReorderBuffer, ReleasesInTimestampOrder) {
  ReorderBuffer<int64_t> b(100, 64);
  Sink s;
  for (int64_t t : {1030, 1010, 1020, 1000, 1200}) b.Push(t, t, s.fn());
  EXPECT_EQ(s.out, (std::vector<int64_t>{1000, 1010, 1020, 1030}));
  b.Flush(s.fn());
  EXPECT_EQ(s.out.back(), 1200);
  EXPECT_EQ(b.size(), 0u);
}

TEST(ReorderBuffer, RefusesLateItems) {
  ReorderBuffer<int64_t> b(100, 64);
  Sink s;
  b.Push(1000, 1000, s.fn());
  b.Push(1200, 1200, s.fn());  // releases 1000
  EXPECT_EQ(b.Push(999, 999, s.fn()), ReorderBuffer<int64_t>::PushResult::kLate);
  EXPECT_EQ(b.late(), 1);
  // Equal to the last released stamp is not late (ties keep arrival order).
  EXPECT_EQ(b.Push(1000, 1000, s.fn()), ReorderBuffer<int64_t>::PushResult::kOk);
}

TEST(ReorderBuffer, FullBufferReleasesOldestEarly) {
  ReorderBuffer<int64_t> b(1'000'000, 3);
  Sink s;
  for (int64_t t : {5, 3, 4}) b.Push(t, t, s.fn());
  EXPECT_TRUE(s.out.empty());
  b.Push(6, 6, s.fn());
  EXPECT_EQ(s.out, (std::vector<int64_t>{3}));
  EXPECT_EQ(b.forced(), 1);
  EXPECT_EQ(b.size(), 3u);
}

TEST(ReorderBuffer, TiesKeepArrivalOrder) {
  ReorderBuffer<int64_t> b(0, 16);
  std::vector<int64_t> out;
  b.Push(10, 1, [&](int64_t&& v) { out.push_back(v); });
  b.Push(10, 2, [&](int64_t&& v) { out.push_back(v); });
  b.Flush([&](int64_t&& v) { out.push_back(v); });
  EXPECT_EQ(out, (std::vector<int64_t>{1, 2}));
}

TEST(BoundedQueue, DropsNewestWhenFull) {
  BoundedQueue<int> q(3, 1);
  EXPECT_TRUE(q.TryPush(1, false));
  EXPECT_TRUE(q.TryPush(2, true));
  EXPECT_FALSE(q.TryPush(3, true));  // heavy budget used
  EXPECT_TRUE(q.TryPush(4, false));
  EXPECT_FALSE(q.TryPush(5, false));  // full
  std::deque<int> out;
  EXPECT_TRUE(q.PopAll(&out, std::chrono::milliseconds(1)));
  EXPECT_EQ(out, (std::deque<int>{1, 2, 4}));
  EXPECT_EQ(q.high_water(), 3u);
  EXPECT_TRUE(q.TryPush(6, true));  // budget back after draining
}

TEST(BoundedQueue, CloseWakesTheConsumer) {
  BoundedQueue<int> q(3, 1);
  q.Close();
  std::deque<int> out;
  EXPECT_FALSE(q.PopAll(&out, std::chrono::seconds(5)));
  EXPECT_FALSE(q.TryPush(1, false));
}

}  // namespace
}  // namespace skygvins::server
