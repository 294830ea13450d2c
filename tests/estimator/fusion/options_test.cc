#include "estimator/fusion/options.h"

#include <gtest/gtest.h>

namespace skygvins::fusion {
namespace {

TEST(EstimatorOptions, DefaultsValidate) {
  EstimatorOptions o;
  std::string why;
  EXPECT_TRUE(o.Validate(&why)) << why;
  for (EstimatorMode m : {EstimatorMode::kVio, EstimatorMode::kGvins, EstimatorMode::kSkyGvins}) {
    o.mode = m;
    EXPECT_TRUE(o.Validate(&why)) << EstimatorModeName(m) << ": " << why;
  }
}

TEST(EstimatorOptions, BadFieldsAreNamed) {
  struct Case {
    const char* key;
    void (*apply)(EstimatorOptions*);
  };
  const Case cases[] = {
      {"gnss.elevation_mask_deg", [](EstimatorOptions* o) { o->gnss.elevation_mask_deg = 90.0; }},
      {"gnss.max_code_std_m", [](EstimatorOptions* o) { o->gnss.max_code_std_m = 0.0; }},
      {"gnss.min_satellites", [](EstimatorOptions* o) { o->gnss.min_satellites = 3; }},
      {"gnss.chi2_alpha", [](EstimatorOptions* o) { o->gnss.chi2_alpha = 0.0; }},
      {"reorder_window_ns", [](EstimatorOptions* o) { o->reorder_window_ns = -1; }},
      {"imu.rate_hz", [](EstimatorOptions* o) { o->imu.rate_hz = std::nan(""); }},
      {"sky.method", [](EstimatorOptions* o) { o->sky.method = "kmeans"; }},
      {"sky.max_image_offset_s", [](EstimatorOptions* o) { o->sky.max_image_offset_s = -0.1; }},
      {"sky.camera", [](EstimatorOptions* o) { o->sky.camera.fx = 0.0; }},
      {"window_size", [](EstimatorOptions* o) { o->window_size = 2; }},
      {"p_b_antenna", [](EstimatorOptions* o) { o->p_b_antenna.x() = INFINITY; }},
  };
  for (const Case& c : cases) {
    EstimatorOptions o;
    c.apply(&o);
    std::string why;
    EXPECT_FALSE(o.Validate(&why)) << c.key;
    EXPECT_NE(why.find(c.key), std::string::npos) << "expected '" << c.key << "' in: " << why;
  }
}

TEST(EstimatorOptions, SkyCameraOnlyCheckedInSkyMode) {
  EstimatorOptions o;
  o.sky.camera.fx = 0.0;
  o.mode = EstimatorMode::kGvins;
  std::string why;
  EXPECT_TRUE(o.Validate(&why)) << why;
}

TEST(ParseMode, AcceptsCommandModes) {
  EstimatorOptions o;
  std::string why;
  ASSERT_TRUE(ParseMode("vio", &o, &why));
  EXPECT_EQ(o.mode, EstimatorMode::kVio);
  ASSERT_TRUE(ParseMode("gvins", &o, &why));
  EXPECT_EQ(o.mode, EstimatorMode::kGvins);
  ASSERT_TRUE(ParseMode("skygvins-local", &o, &why));
  EXPECT_EQ(o.mode, EstimatorMode::kSkyGvins);
  EXPECT_EQ(o.sky.method, "local");
  ASSERT_TRUE(ParseMode("skygvins-otsu", &o, &why));
  EXPECT_EQ(o.sky.method, "otsu");
  EXPECT_FALSE(ParseMode("skygvins-kmeans", &o, &why));
  EXPECT_NE(why.find("skygvins-kmeans"), std::string::npos);
  EXPECT_FALSE(ParseMode("", &o, &why));
}

}  // namespace
}  // namespace skygvins::fusion
