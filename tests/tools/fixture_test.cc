// The SIM_DATA fixture datasets (tests/tools/CMakeLists.txt) load through tools/dataset.
#include <gtest/gtest.h>

#include "tools/dataset/dataset.h"

namespace skygvins::dataset {
namespace {

class FixtureTest : public ::testing::TestWithParam<std::string> {};

TEST_P(FixtureTest, LoadsCompletely) {
  const std::string dir = std::string(SKYGVINS_BINARY_DIR) + "/testdata/" + GetParam();
  Dataset d;
  std::string err;
  ASSERT_TRUE(LoadDataset(dir, &d, &err)) << err;
  EXPECT_EQ(d.info.scenario, GetParam());
  EXPECT_EQ(d.info.seed, 1u);
  EXPECT_EQ(d.info.duration_s, 60);
  EXPECT_EQ(d.imu.size(), 60u * 200u + 1u);
  EXPECT_EQ(d.groundtruth.size(), d.imu.size());
  EXPECT_EQ(d.imu.front().t_ns, d.info.t_start_ns);
  EXPECT_EQ(d.imu.back().t_ns, d.info.t_end_ns);
  EXPECT_GT(d.tracks.size(), 600u * 30u);
  if (d.info.sky.enabled) {
    EXPECT_EQ(d.sky_images.size(), 61u);
    EXPECT_EQ(d.sky_masks.size(), 61u);
  }
  if (d.info.gnss.enabled) {
    EXPECT_FALSE(d.gnss_truth.empty());
  }
}

INSTANTIATE_TEST_SUITE_P(Scenarios, FixtureTest, ::testing::Values("street01", "street02", "street03", "bridge01"));

}  // namespace
}  // namespace skygvins::dataset
