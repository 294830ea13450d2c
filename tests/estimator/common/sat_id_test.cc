#include "estimator/common/sat_id.h"

#include <gtest/gtest.h>

namespace skygvins {
namespace {

TEST(SatId, ParsesAndPrintsRinexNames) {
  auto id = SatId::Parse("C60");
  ASSERT_TRUE(id);
  EXPECT_EQ(id->system, GnssSystem::kBeidou);
  EXPECT_EQ(id->prn, 60);
  EXPECT_EQ(id->ToString(), "C60");
  EXPECT_EQ(SatId::Parse("R 7")->ToString(), "R07");
}

TEST(SatId, RejectsGarbage) {
  for (const char* s : {"", "X01", "G", "Gxx", "G-1", "G00", "G1a", "G12345"}) EXPECT_FALSE(SatId::Parse(s)) << s;
}

TEST(SatId, BeidouGeoIncludesC59ToC63) {
  EXPECT_TRUE(IsBeidouGeo({GnssSystem::kBeidou, 1}));
  EXPECT_TRUE(IsBeidouGeo({GnssSystem::kBeidou, 5}));
  EXPECT_FALSE(IsBeidouGeo({GnssSystem::kBeidou, 6}));
  EXPECT_TRUE(IsBeidouGeo({GnssSystem::kBeidou, 59}));
  EXPECT_TRUE(IsBeidouGeo({GnssSystem::kBeidou, 63}));
  EXPECT_FALSE(IsBeidouGeo({GnssSystem::kGps, 3}));
}

}  // namespace
}  // namespace skygvins
