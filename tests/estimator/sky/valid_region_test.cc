#include "estimator/sky/valid_region.h"

#include <cmath>

#include <gtest/gtest.h>

namespace skygvins::sky {
namespace {

TEST(ValidRegion, CircleMatchesBruteForce) {
  for (double rad : {0.3, 5.0, 17.5, 40.0}) {
    const ValidRegion r = ValidRegion::Circle(61, 47, 30.2, 22.7, rad);
    size_t n = 0;
    for (int y = 0; y < 47; ++y)
      for (int x = 0; x < 61; ++x) {
        const bool in = std::hypot(x - 30.2, y - 22.7) <= rad;
        EXPECT_EQ(r.Contains(x, y), in) << x << "," << y << " r " << rad;
        n += in;
      }
    EXPECT_EQ(r.Area(), n);
  }
  EXPECT_FALSE(ValidRegion::Full(3, 3).Contains(3, 0));
  EXPECT_FALSE(ValidRegion::Full(3, 3).Contains(0, -1));
  EXPECT_EQ(ValidRegion::Inscribed(926, 926).Contains(0, 0), false);
  EXPECT_EQ(ValidRegion::Inscribed(926, 926).Contains(463, 1), true);
}

TEST(ValidRegion, FromCameraMatchesPerPixelUnprojection) {
  camera::CameraParams p = camera::ReferenceSkyFisheye();
  // The reference lens at 1/8 scale keeps its shape (circle larger than the image height).
  p.width = 160;
  p.height = 128;
  p.fx /= 8;
  p.fy /= 8;
  p.cx = p.cx / 8;
  p.cy = p.cy / 8;
  p.alpha = 0.01;
  const auto cam = camera::MakeCameraModel(p);
  ASSERT_NE(cam, nullptr);
  const ValidRegion r = ValidRegion::FromCamera(*cam);
  size_t n = 0;
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      Eigen::Vector3d ray;
      const bool ok = cam->Unproject(Eigen::Vector2d(x, y), &ray);
      EXPECT_EQ(r.Contains(x, y), ok) << x << "," << y;
      n += ok;
    }
  EXPECT_EQ(r.Area(), n);
  EXPECT_LT(n, static_cast<size_t>(p.width * p.height));  // corners are outside this lens
  EXPECT_GT(n, static_cast<size_t>(p.width * p.height) / 2);
}

}  // namespace
}  // namespace skygvins::sky
