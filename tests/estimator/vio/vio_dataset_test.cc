// VIO on the simulator's short fixture datasets (CTest fixture SIM_DATA, 60 s each):
// ATE after SE3 alignment within 0.5 % of the distance travelled, no reset, no divergence.
#include <gtest/gtest.h>

#include <filesystem>

#include "bench/vio/vio_dataset_run.h"

namespace skygvins::vio {
namespace {

void RunScenario(const std::string& name) {
  const std::string dir = std::string(SKYGVINS_BINARY_DIR) + "/testdata/" + name;
  if (!std::filesystem::exists(dir + "/dataset.yaml")) GTEST_SKIP() << "fixture dataset missing: " << dir;
  dataset::Dataset data;
  std::string err;
  ASSERT_TRUE(dataset::LoadDataset(dir, &data, &err)) << err;
  const vio_bench::RunReport rep = vio_bench::RunVio(data, {});
  ASSERT_TRUE(rep.ok) << rep.error;
  EXPECT_EQ(rep.health.num_resets, 0) << rep.health.last_reset_reason;
  EXPECT_EQ(rep.health.state, VioState::kTracking);
  EXPECT_GT(rep.init_time_s, 0.0);
  EXPECT_LT(rep.init_time_s, 10.0);
  EXPECT_GT(rep.path_length, 50.0);
  EXPECT_LE(rep.ate_se3, 0.005 * rep.path_length)
      << name << ": ATE " << rep.ate_se3 << " m over " << rep.path_length << " m";
  // No divergence: every estimate finite, and the estimated scale matches (Sim3 ~ 1).
  EXPECT_NEAR(rep.sim3_scale, 1.0, 0.02);
}

TEST(VioDataset, Street01WithinHalfPercent) { RunScenario("street01"); }
TEST(VioDataset, Street03WithinHalfPercent) { RunScenario("street03"); }
TEST(VioDataset, Bridge01WithinHalfPercent) { RunScenario("bridge01"); }

}  // namespace
}  // namespace skygvins::vio
