// Same scenario + seed => byte-identical dataset folder; a different seed changes it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "tools/sim/simulator.h"

namespace skygvins::sim {
namespace {

// FNV-1a 64 of every file, keyed by relative path.
std::map<std::string, uint64_t> Checksums(const std::string& dir) {
  std::map<std::string, uint64_t> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::ifstream f(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    uint64_t h = 1469598103934665603ULL;
    for (unsigned char c : ss.str()) h = (h ^ c) * 1099511628211ULL;
    out[std::filesystem::relative(e.path(), dir).string()] = h;
  }
  return out;
}

TEST(Determinism, SameSeedIdenticalDifferentSeedDiffers) {
  const std::string base = std::string(SKYGVINS_BINARY_DIR) + "/tests/tools/determinism_";
  std::map<std::string, uint64_t> sums[3];
  const uint64_t seeds[3] = {11, 11, 12};
  for (int k = 0; k < 3; ++k) {
    SimOptions o;
    o.scenario = "street02";
    o.seed = seeds[k];
    o.duration_s = 8;  // includes GNSS (RINEX obs + nav) and 9 sky images + masks
    o.sky_rate_hz = 1;
    o.out_dir = base + std::to_string(k);
    std::filesystem::remove_all(o.out_dir);
    std::string err;
    ASSERT_TRUE(RunSimulation(o, &err)) << err;
    sums[k] = Checksums(o.out_dir);
  }
  ASSERT_EQ(sums[0].size(), 11u + 18u);  // 11 text files + 9 images + 9 masks
  EXPECT_EQ(sums[0], sums[1]);
  // Different seed: every random stream differs (IMU noise, tracks, ...).
  ASSERT_EQ(sums[0].count("imu.csv"), 1u);
  EXPECT_NE(sums[0].at("imu.csv"), sums[2].at("imu.csv"));
  EXPECT_NE(sums[0].at("cam0/tracks.csv"), sums[2].at("cam0/tracks.csv"));
  EXPECT_NE(sums[0].at("gnss/obs.rnx"), sums[2].at("gnss/obs.rnx"));
  EXPECT_NE(sums[0].at("gnss/nav.rnx"), sums[2].at("gnss/nav.rnx"));
  ASSERT_EQ(sums[0].count("sky/1401415200000000000.png"), 1u);
  EXPECT_NE(sums[0].at("sky/1401415200000000000.png"), sums[2].at("sky/1401415200000000000.png"));
  for (int k = 0; k < 3; ++k) std::filesystem::remove_all(base + std::to_string(k));
}

}  // namespace
}  // namespace skygvins::sim
