#include "estimator/sky/segmentation.h"

#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "test_util.h"

namespace skygvins::sky {
namespace {

// A plausible synthetic sky frame: blue-white sky in the middle, dark facades around, sensor noise.
cv::Mat SyntheticSky(int w, int h, uint32_t seed) {
  cv::Mat m(h, w, CV_8UC3);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 3.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double r = std::hypot(x - 0.5 * w, y - 0.5 * h) / (0.5 * std::min(w, h));
      const bool sky = r < 0.6;
      const double n = noise(rng);
      m.at<cv::Vec3b>(y, x) = sky ? cv::Vec3b(cv::saturate_cast<uint8_t>(230 + n), cv::saturate_cast<uint8_t>(200 + n),
                                              cv::saturate_cast<uint8_t>(170 + n))
                                  : cv::Vec3b(cv::saturate_cast<uint8_t>(60 + n), cv::saturate_cast<uint8_t>(70 + n),
                                              cv::saturate_cast<uint8_t>(80 + n));
    }
  return m;
}

SegmentationResult SegmentImage(const cv::Mat& img, SegmentationMethod m = SegmentationMethod::kOtsu,
                       FrameHistory* hist = nullptr) {
  SegmentationOptions opt;
  opt.method = m;
  SegmentationResult r;
  Segment(testing::View(img), ValidRegion::Inscribed(img.cols, img.rows), opt, hist, nullptr, &r);
  return r;
}

TEST(Segmentation, DefaultOptionsValidateAndMethodNamesRoundTrip) {
  std::string why;
  EXPECT_TRUE(SegmentationOptions{}.IsValid(&why)) << why;
  for (SegmentationMethod m : AllSegmentationMethods()) {
    const auto back = ParseSegmentationMethod(SegmentationMethodName(m));
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(*back, m);
  }
  EXPECT_EQ(ParseSegmentationMethod("best"), SegmentationMethod::kSkyClassifier);
  EXPECT_FALSE(ParseSegmentationMethod("Otsu").has_value());
  EXPECT_FALSE(ParseSegmentationMethod("").has_value());
}

TEST(Segmentation, SyntheticSkyIsOkAndAccurate) {
  const cv::Mat img = SyntheticSky(200, 160, 1);
  cv::Mat truth(img.rows, img.cols, CV_8UC1);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      truth.at<uint8_t>(y, x) = std::hypot(x - 100.0, y - 80.0) / 80.0 < 0.6 ? 255 : 0;
  for (SegmentationMethod m : {SegmentationMethod::kOtsu, SegmentationMethod::kOtsuRegion, SegmentationMethod::kKmeans,
                               SegmentationMethod::kGrabCut, SegmentationMethod::kSkyClassifier}) {
    const SegmentationResult r = SegmentImage(img, m);
    ASSERT_TRUE(r.ok()) << SegmentationMethodName(m) << ": " << r.reason;
    EXPECT_GT(SkyIou(r.sky, testing::ToMask(truth), ValidRegion::Inscribed(img.cols, img.rows)), 0.9)
        << SegmentationMethodName(m);
  }
}

TEST(Segmentation, BlackImageIsUnknownWithReason) {
  cv::Mat img(120, 160, CV_8UC3, cv::Scalar(3, 4, 2));
  img(cv::Rect(70, 50, 10, 10)).setTo(cv::Scalar(30, 30, 30));
  const SegmentationResult r = SegmentImage(img);
  EXPECT_EQ(r.status, MaskStatus::kBlack);
  EXPECT_NE(r.reason.find("black image: mean grey"), std::string::npos) << r.reason;
  EXPECT_STREQ(MaskStatusName(r.status), "BLACK");
}

TEST(Segmentation, SaturatedImageIsUnknownWithReason) {
  cv::Mat img(120, 160, CV_8UC3, cv::Scalar(255, 255, 255));
  img(cv::Rect(0, 0, 160, 12)).setTo(cv::Scalar(40, 50, 60));
  const SegmentationResult r = SegmentImage(img);
  EXPECT_EQ(r.status, MaskStatus::kSaturated);
  EXPECT_NE(r.reason.find("saturated image"), std::string::npos) << r.reason;
}

TEST(Segmentation, UniformImageIsUnknownWithReason) {
  cv::Mat img(120, 160, CV_8UC3);
  cv::RNG rng(3);
  rng.fill(img, cv::RNG::NORMAL, 128, 4);  // overcast / lens cap: noise only, no structure
  const SegmentationResult r = SegmentImage(img);
  EXPECT_EQ(r.status, MaskStatus::kUniform);
  EXPECT_NE(r.reason.find("between-class variance"), std::string::npos) << r.reason;
  EXPECT_LT(r.region_otsu.between_class_variance, SegmentationOptions{}.degeneracy.uniform_min_between_var);
}

TEST(Segmentation, FrozenFrameNeedsHistoryAndRecovers) {
  const cv::Mat a = SyntheticSky(160, 120, 1), b = SyntheticSky(160, 120, 2);
  FrameHistory h;
  EXPECT_TRUE(SegmentImage(a, SegmentationMethod::kOtsu, &h).ok());
  const SegmentationResult again = SegmentImage(a.clone(), SegmentationMethod::kOtsu, &h);
  EXPECT_EQ(again.status, MaskStatus::kFrozen);
  EXPECT_NE(again.reason.find("identical to the previous 1 frame"), std::string::npos) << again.reason;
  EXPECT_EQ(SegmentImage(a, SegmentationMethod::kOtsu, &h).status, MaskStatus::kFrozen);
  EXPECT_EQ(h.repeats, 2);
  EXPECT_TRUE(SegmentImage(b, SegmentationMethod::kOtsu, &h).ok());  // live again
  EXPECT_EQ(h.repeats, 0);
  EXPECT_TRUE(SegmentImage(a, SegmentationMethod::kOtsu, nullptr).ok());  // no history: no frozen test
}

TEST(Segmentation, ImplausibleSkyFractionIsUnknownWithReason) {
  // Bright sky over the whole lens circle but for one small dark patch: 99.5 % sky is not a real
  // scene for a 190 deg lens (something always stands above the horizon).
  cv::Mat img(400, 400, CV_8UC3, cv::Scalar(235, 215, 190));
  img(cv::Rect(190, 190, 20, 20)).setTo(cv::Scalar(30, 30, 30));
  cv::RNG rng(5);
  cv::Mat n(img.size(), CV_8UC3);
  rng.fill(n, cv::RNG::UNIFORM, 0, 3);
  img += n;
  const SegmentationResult r = SegmentImage(img);
  EXPECT_EQ(r.status, MaskStatus::kImplausibleSkyFraction);
  EXPECT_NE(r.reason.find("implausible sky fraction 0.9"), std::string::npos) << r.reason;
  EXPECT_GT(r.sky_fraction, 0.97);
}

TEST(Segmentation, BadInputIsReportedNotCrashed) {
  SegmentationResult r;
  std::vector<uint8_t> px(10 * 10 * 3, 0);
  Segment(ImageView{10, 10, PixelFormat::kBgr8, 30, nullptr}, ValidRegion::Full(10, 10), {}, nullptr, nullptr, &r);
  EXPECT_EQ(r.status, MaskStatus::kBadInput);
  EXPECT_NE(r.reason.find("null"), std::string::npos);
  Segment(ImageView{10, 10, PixelFormat::kBgr8, 30, px.data()}, ValidRegion::Full(12, 10), {}, nullptr, nullptr, &r);
  EXPECT_EQ(r.status, MaskStatus::kBadInput);
  EXPECT_NE(r.reason.find("does not match"), std::string::npos) << r.reason;
  SegmentationOptions bad;
  bad.degeneracy.min_sky_fraction = 0.9;
  bad.degeneracy.max_sky_fraction = 0.1;
  Segment(ImageView{10, 10, PixelFormat::kBgr8, 30, px.data()}, ValidRegion::Full(10, 10), bad, nullptr, nullptr, &r);
  EXPECT_EQ(r.status, MaskStatus::kBadInput);
  EXPECT_NE(r.reason.find("options"), std::string::npos);
}

TEST(Segmentation, SkyIouCountsOnlyInsideTheRegion) {
  Mask a, b;
  a.Reset(4, 1, 0);
  b.Reset(4, 1, 0);
  a.data = {255, 255, 0, 255};
  b.data = {255, 0, 0, 0};
  ValidRegion r = ValidRegion::Full(4, 1);
  EXPECT_DOUBLE_EQ(SkyIou(a, b, r), 1.0 / 3.0);
  r.rows[0] = {0, 2};
  EXPECT_DOUBLE_EQ(SkyIou(a, b, r), 0.5);
  r.rows[0] = {2, 3};
  EXPECT_DOUBLE_EQ(SkyIou(a, b, r), 1.0);  // both empty
  EXPECT_EQ(SkyIou(a, b, ValidRegion::Full(5, 1)), -1.0);
}

// On the real labelled images: the paper's method lands near the 0.55 measured in ALGORITHMS.md,
// and every image is a valid (non-degenerate) frame for every method.
TEST(Segmentation, RealImagesTable2Floors) {
  const auto data = testing::LoadLabelled();
  if (data.empty()) GTEST_SKIP() << "no data in " << testing::SkyDataDir();
  double otsu = 0, ours = 0;
  for (const auto& li : data) {
    const ValidRegion region = ValidRegion::Inscribed(li.bgr.cols, li.bgr.rows);
    const Mask truth = testing::ToMask(li.mask);
    const SegmentationResult ro = SegmentImage(li.bgr, SegmentationMethod::kOtsu);
    const SegmentationResult rb = SegmentImage(li.bgr, kBestSegmentationMethod);
    ASSERT_TRUE(ro.ok()) << li.name << ": " << ro.reason;
    ASSERT_TRUE(rb.ok()) << li.name << ": " << rb.reason;
    otsu += SkyIou(ro.sky, truth, region);
    ours += SkyIou(rb.sky, truth, region);
  }
  otsu /= data.size();
  ours /= data.size();
  EXPECT_NEAR(otsu, 0.55, 0.03);
  // The shipped model was trained on these images, so this is a regression floor, not its
  // accuracy on unseen images (that is the leave-one-out figure in trained/skyclf.txt).
  EXPECT_GT(ours, 0.90);
  EXPECT_GT(ours, otsu + 0.25);
}

}  // namespace
}  // namespace skygvins::sky
