#include "estimator/fusion/reorder_buffer.h"

#include <gtest/gtest.h>

namespace skygvins::fusion {
namespace {

TEST(ReorderBuffer, ReleasesInTimeOrderAfterTheWindow) {
  ReorderBuffer<int> b(100, 64);
  b.Push(0, 300, 3);
  b.Push(0, 100, 1);
  b.Push(1, 200, 2);
  // newest 300, limit 200: 100 and 200 leave, 300 waits.
  auto out = b.Release(false);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].payload, 1);
  EXPECT_EQ(out[1].payload, 2);
  EXPECT_EQ(b.size(), 1u);
  out = b.Release(true);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].payload, 3);
}

TEST(ReorderBuffer, WindowBoundaryIsInclusive) {
  ReorderBuffer<int> b(100, 64);
  b.Push(0, 100, 1);
  b.Push(0, 199, 2);
  EXPECT_TRUE(b.Release(false).empty());  // 100 > 199 - 100
  b.Push(0, 200, 3);
  auto out = b.Release(false);  // 100 <= 200 - 100
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].t_ns, 100);
}

TEST(ReorderBuffer, LateAndDuplicate) {
  ReorderBuffer<int> b(100, 64);
  EXPECT_EQ(b.Check(0, 500), InputReason::kAccepted);
  b.Push(0, 500, 1);
  EXPECT_EQ(b.Check(0, 500), InputReason::kDuplicate);
  EXPECT_EQ(b.Check(1, 500), InputReason::kAccepted);  // another sensor at the same time is fine
  b.Push(0, 700, 2);
  b.Release(false);  // releases 500 (<= 600): watermark 500
  EXPECT_EQ(b.watermark(), 500);
  EXPECT_EQ(b.Check(0, 499), InputReason::kLate);
  EXPECT_EQ(b.Check(1, 500), InputReason::kAccepted);  // equal to the watermark is still in order
  EXPECT_EQ(b.Check(0, 500), InputReason::kDuplicate);
}

TEST(ReorderBuffer, CapacityDropsOldest) {
  ReorderBuffer<int> b(1000000, 16);
  bool dropped = false;
  for (int i = 1; i <= 17; ++i) dropped = b.Push(0, i, i);
  EXPECT_TRUE(dropped);
  EXPECT_EQ(b.size(), 16u);
  auto out = b.Release(true);
  EXPECT_EQ(out.front().payload, 2);
  EXPECT_EQ(b.Check(0, 1), InputReason::kDuplicate);
}

}  // namespace
}  // namespace skygvins::fusion
