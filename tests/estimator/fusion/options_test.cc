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
      {"window_max_iterations", [](EstimatorOptions* o) { o->window_max_iterations = 0; }},
      {"window_function_tolerance", [](EstimatorOptions* o) { o->window_function_tolerance = 0.0; }},
      {"window_first_estimate_delay_s", [](EstimatorOptions* o) { o->window_first_estimate_delay_s = -1.0; }},
      {"window_reprojection_sigma_px", [](EstimatorOptions* o) { o->window_reprojection_sigma_px = -0.5; }},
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

TEST(ModeDefaults, GvinsHasNeitherOfOurAdditionsSkyGvinsHasBoth) {
  EstimatorOptions o;
  o.mode = EstimatorMode::kGvins;
  EstimatorOptions r = ResolveModeDefaults(o);
  EXPECT_EQ(r.gnss.fault_exclusion, std::optional<bool>(false));
  EXPECT_EQ(r.gnss.robust_loss, std::optional<bool>(false));
  o.mode = EstimatorMode::kSkyGvins;
  r = ResolveModeDefaults(o);
  EXPECT_EQ(r.gnss.fault_exclusion, std::optional<bool>(true));
  EXPECT_EQ(r.gnss.robust_loss, std::optional<bool>(true));
  // An explicit setting (ablation) wins over the mode's default.
  o.mode = EstimatorMode::kGvins;
  o.gnss.robust_loss = true;
  EXPECT_EQ(ResolveModeDefaults(o).gnss.robust_loss, std::optional<bool>(true));
  EXPECT_EQ(ResolveModeDefaults(o).gnss.fault_exclusion, std::optional<bool>(false));
}

TEST(ModeDefaults, WindowSolverIsTheVioOwnInVioModeAndTighterWithGnss) {
  EstimatorOptions o;
  o.mode = EstimatorMode::kVio;
  const vio::VioOptions v;
  EstimatorOptions r = ResolveModeDefaults(o);
  EXPECT_EQ(r.window_max_iterations, std::optional<int>(v.max_iterations));
  EXPECT_EQ(r.window_function_tolerance, std::optional<double>(v.function_tolerance));
  for (EstimatorMode m : {EstimatorMode::kGvins, EstimatorMode::kSkyGvins}) {
    o.mode = m;
    r = ResolveModeDefaults(o);
    EXPECT_EQ(r.window_max_iterations, std::optional<int>(30));
    EXPECT_EQ(r.window_function_tolerance, std::optional<double>(1e-6));
  }
  o.window_max_iterations = 12;  // an explicit setting wins
  EXPECT_EQ(ResolveModeDefaults(o).window_max_iterations, std::optional<int>(12));
}

TEST(SetOption, SetsKnownKeysAndNamesBadOnes) {
  EstimatorOptions o;
  std::string why;
  ASSERT_TRUE(SetOption("gnss.fault_exclusion=true", &o, &why)) << why;
  EXPECT_EQ(o.gnss.fault_exclusion, std::optional<bool>(true));
  ASSERT_TRUE(SetOption("gnss.robust_loss=0", &o, &why)) << why;
  EXPECT_EQ(o.gnss.robust_loss, std::optional<bool>(false));
  ASSERT_TRUE(SetOption("gnss.robust_loss=default", &o, &why)) << why;
  EXPECT_FALSE(o.gnss.robust_loss.has_value());
  ASSERT_TRUE(SetOption("gnss.elevation_mask_deg=30", &o, &why)) << why;
  EXPECT_EQ(o.gnss.elevation_mask_deg, 30.0);
  EXPECT_TRUE(o.gnss.chain_all_clocks);
  ASSERT_TRUE(SetOption("gnss.chain_all_clocks=false", &o, &why)) << why;
  EXPECT_FALSE(o.gnss.chain_all_clocks);
  EXPECT_FALSE(SetOption("gnss.chain_all_clocks=default", &o, &why));  // no mode default to fall back on
  EXPECT_NE(why.find("gnss.chain_all_clocks"), std::string::npos) << why;
  ASSERT_TRUE(SetOption("sky.neighbourhood_radius_px=6", &o, &why)) << why;
  EXPECT_EQ(o.sky.neighbourhood_radius_px, 6);
  ASSERT_TRUE(SetOption("window_max_iterations=12", &o, &why)) << why;
  EXPECT_EQ(o.window_max_iterations, 12);
  ASSERT_TRUE(SetOption("window_function_tolerance=1e-4", &o, &why)) << why;
  ASSERT_TRUE(o.window_function_tolerance.has_value());
  EXPECT_DOUBLE_EQ(*o.window_function_tolerance, 1e-4);
  ASSERT_TRUE(SetOption("window_max_iterations=default", &o, &why)) << why;
  EXPECT_FALSE(o.window_max_iterations.has_value());
  EXPECT_TRUE(o.window_first_estimates);
  ASSERT_TRUE(SetOption("window_first_estimates=false", &o, &why)) << why;
  EXPECT_FALSE(o.window_first_estimates);
  ASSERT_TRUE(SetOption("window_first_estimate_delay_s=5", &o, &why)) << why;
  EXPECT_EQ(o.window_first_estimate_delay_s, 5.0);
  ASSERT_TRUE(SetOption("window_reprojection_sigma_px=1.5", &o, &why)) << why;
  EXPECT_EQ(o.window_reprojection_sigma_px, 1.5);
  EXPECT_EQ(o.sky.neighbourhood_radius_px, 6);
  EXPECT_FALSE(SetOption("gnss.robust_loss=maybe", &o, &why));
  EXPECT_NE(why.find("gnss.robust_loss"), std::string::npos) << why;
  EXPECT_FALSE(SetOption("sky.neighbourhood_radius_px=2.5", &o, &why));
  EXPECT_NE(why.find("sky.neighbourhood_radius_px"), std::string::npos) << why;
  EXPECT_FALSE(SetOption("gnss.elevation_mask_deg=abc", &o, &why));
  EXPECT_NE(why.find("gnss.elevation_mask_deg"), std::string::npos) << why;
  EXPECT_FALSE(SetOption("gnss.no_such_key=1", &o, &why));
  EXPECT_NE(why.find("gnss.no_such_key"), std::string::npos) << why;
  EXPECT_FALSE(SetOption("novalue", &o, &why));
  EXPECT_NE(why.find("key=value"), std::string::npos) << why;
  // Ranges stay Validate()'s job.
  ASSERT_TRUE(SetOption("sky.los_min_sky_fraction=1.5", &o, &why));
  EXPECT_FALSE(o.Validate(&why));
  EXPECT_NE(why.find("sky.los_min_sky_fraction"), std::string::npos) << why;
}

}  // namespace
}  // namespace skygvins::fusion
