#include "estimator/sky/otsu.h"

#include <numeric>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "test_util.h"

namespace skygvins::sky {
namespace {

Histogram256 Hist(const cv::Mat& grey) {
  Histogram256 h{};
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x) ++h[grey.at<uint8_t>(y, x)];
  return h;
}

int OpenCvOtsu(const cv::Mat& grey) {
  cv::Mat dst;
  return static_cast<int>(cv::threshold(grey, dst, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU));
}

TEST(Otsu, EqualsOpenCvOnSyntheticImages) {
  std::mt19937 rng(7);
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int w = 16 + static_cast<int>(rng() % 200), h = 16 + static_cast<int>(rng() % 150);
    cv::Mat g(h, w, CV_8UC1);
    const int kind = trial % 4;
    std::normal_distribution<double> n0(20 + rng() % 100, 3 + rng() % 30), n1(120 + rng() % 130, 3 + rng() % 30);
    std::uniform_int_distribution<int> u(0, 255);
    const double split = 0.05 + 0.9 * (rng() % 1000) / 1000.0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        double v = 0;
        if (kind == 0) v = (x < split * w) ? n0(rng) : n1(rng);                 // bimodal
        else if (kind == 1) v = u(rng);                                        // uniform noise
        else if (kind == 2) v = 255.0 * x / w + n0(rng) - n0.mean();           // gradient + noise
        else v = ((x / 7 + y / 5) % 3) * 90 + n0(rng) - n0.mean();             // three levels
        g.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(v);
      }
    const OtsuResult r = OtsuThreshold(Hist(g));
    ASSERT_TRUE(r.valid);
    EXPECT_EQ(r.threshold, OpenCvOtsu(g)) << "trial " << trial << " kind " << kind;
    ++checked;
  }
  EXPECT_EQ(checked, 300);
}

TEST(Otsu, EqualsOpenCvOnRealImages) {
  const auto data = testing::LoadLabelled();
  if (data.empty()) GTEST_SKIP() << "no data in " << testing::SkyDataDir();
  for (const auto& li : data) {
    for (int k : {1, 3, 5, 9}) {
      cv::Mat grey, blur;
      cv::cvtColor(li.bgr, grey, cv::COLOR_BGR2GRAY);
      cv::blur(grey, blur, cv::Size(k, k));
      const OtsuResult r = OtsuThreshold(Hist(blur));
      EXPECT_EQ(r.threshold, OpenCvOtsu(blur)) << li.name << " k " << k;
      EXPECT_GT(r.between_class_variance, 100.0);
    }
    for (int c = 0; c < 3; ++c) {  // single channels too (blue is the sky-sensitive one)
      cv::Mat ch;
      cv::extractChannel(li.bgr, ch, c);
      EXPECT_EQ(OtsuThreshold(Hist(ch)).threshold, OpenCvOtsu(ch)) << li.name << " channel " << c;
    }
  }
}

TEST(Otsu, DegenerateHistograms) {
  Histogram256 h{};
  EXPECT_FALSE(OtsuThreshold(h).valid);  // empty
  h[77] = 1000;
  const OtsuResult one = OtsuThreshold(h);
  EXPECT_FALSE(one.valid);  // one level: no split
  EXPECT_EQ(one.threshold, 77);
  EXPECT_EQ(one.between_class_variance, 0.0);
  h[200] = 1000;
  const OtsuResult two = OtsuThreshold(h);
  EXPECT_TRUE(two.valid);
  EXPECT_EQ(two.threshold, 77);  // first maximum of the plateau 77..199
  EXPECT_NEAR(two.between_class_variance, 0.25 * 123.0 * 123.0, 1e-9);
}

// BT.601 grey in 14-bit fixed point (the documented cv::cvtColor formula; its SIMD kernels round a
// few colours differently, see GreyIsWithinOneLevelOfCvtColor).
cv::Mat ReferenceGrey(const cv::Mat& img, PixelFormat f) {
  if (f == PixelFormat::kGray8) return img.clone();
  cv::Mat g(img.rows, img.cols, CV_8UC1);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      const int b = f == PixelFormat::kBgr8 ? p[0] : p[2], r = f == PixelFormat::kBgr8 ? p[2] : p[0];
      g.at<uint8_t>(y, x) = static_cast<uint8_t>((b * 1868 + p[1] * 9617 + r * 4899 + 8192) >> 14);
    }
  return g;
}

cv::Mat RandomImage(int w, int h, int type, uint32_t seed) {
  cv::Mat m(h, w, type);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  cv::Mat smooth;
  cv::GaussianBlur(m, smooth, cv::Size(0, 0), 2.0);  // some structure, plus the raw noise
  return (seed % 2) ? smooth : m;
}

TEST(PaperPipeline, GreyIsWithinOneLevelOfCvtColor) {
  // Every 8-bit colour once: ours vs cv::cvtColor(BGR2GRAY).
  cv::Mat img(256, 65536, CV_8UC3);
  for (int r = 0; r < 256; ++r)
    for (int i = 0; i < 65536; ++i) img.at<cv::Vec3b>(r, i) = cv::Vec3b(i >> 8, i & 255, r);
  cv::Mat cvg;
  cv::cvtColor(img, cvg, cv::COLOR_BGR2GRAY);
  const cv::Mat ours = ReferenceGrey(img, PixelFormat::kBgr8);
  cv::Mat diff;
  cv::absdiff(ours, cvg, diff);
  double maxd = 0;
  cv::minMaxLoc(diff, nullptr, &maxd);
  EXPECT_LE(maxd, 1.0);
  EXPECT_LT(cv::countNonZero(diff), static_cast<int>(0.005 * img.total()));
  // And GreyBoxBlur with k = 1 is exactly that grey.
  PaperPipelineWorkspace ws;
  std::vector<uint8_t> out(img.total());
  Histogram256 a, b;
  GreyBoxBlur(testing::View(img), ValidRegion::Full(img.cols, img.rows), 1, &ws, out.data(), &a, &b);
  EXPECT_EQ(cv::countNonZero(cv::Mat(img.rows, img.cols, CV_8UC1, out.data()) != ours), 0);
}

TEST(PaperPipeline, BlurAndHistogramsBitIdenticalToOpenCv) {
  const std::pair<int, int> sizes[] = {{1, 1}, {2, 3}, {3, 2}, {7, 5}, {64, 48}, {333, 211}};
  uint32_t seed = 1;
  for (auto [w, h] : sizes)
    for (int k : {1, 3, 5, 7, 15})
      for (PixelFormat f : {PixelFormat::kBgr8, PixelFormat::kRgb8, PixelFormat::kGray8}) {
        const cv::Mat img = RandomImage(w, h, f == PixelFormat::kGray8 ? CV_8UC1 : CV_8UC3, seed++);
        cv::Mat ref;
        cv::blur(ReferenceGrey(img, f), ref, cv::Size(k, k));
        ImageView v = testing::View(img);
        v.format = f;
        PaperPipelineWorkspace ws;
        std::vector<uint8_t> out(static_cast<size_t>(w) * h);
        Histogram256 hin, hout;
        const ValidRegion region = ValidRegion::Inscribed(w, h);
        GreyBoxBlur(v, region, k, &ws, out.data(), &hin, &hout);
        int diff = 0;
        for (int y = 0; y < h; ++y)
          for (int x = 0; x < w; ++x) diff += out[static_cast<size_t>(y) * w + x] != ref.at<uint8_t>(y, x);
        EXPECT_EQ(diff, 0) << w << "x" << h << " k " << k << " format " << static_cast<int>(f);
        uint64_t total = 0;
        for (int i = 0; i < 256; ++i) total += hin[i] + hout[i];
        EXPECT_EQ(total, static_cast<uint64_t>(w) * h);
        EXPECT_EQ(std::accumulate(hin.begin(), hin.end(), uint64_t{0}), region.Area());
      }
}

TEST(PaperPipeline, MaskEqualsOpenCvCompositionOnRealImages) {
  const auto data = testing::LoadLabelled();
  if (data.empty()) GTEST_SKIP() << "no data in " << testing::SkyDataDir();
  PaperPipelineWorkspace ws;
  Mask sky;
  for (const auto& li : data) {
    const ValidRegion region = ValidRegion::Inscribed(li.bgr.cols, li.bgr.rows);
    // Same steps from OpenCV calls, on the same grey image.
    cv::Mat blur, bin;
    cv::blur(ReferenceGrey(li.bgr, PixelFormat::kBgr8), blur, cv::Size(5, 5));
    const double t = cv::threshold(blur, bin, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    cv::Mat ref;
    cv::bitwise_and(bin, cv::Mat(li.bgr.rows, li.bgr.cols, CV_8UC1, region.ToMask().data.data()), ref);
    PaperPipelineResult r;
    std::string err;
    ASSERT_TRUE(RunPaperPipeline(testing::View(li.bgr), region, PaperPipelineOptions{}, &ws, &sky, &r, &err)) << err;
    EXPECT_EQ(r.otsu.threshold, static_cast<int>(t)) << li.name;
    EXPECT_EQ(cv::countNonZero(ref != cv::Mat(sky.height, sky.width, CV_8UC1, sky.data.data())), 0) << li.name;
  }
}

TEST(PaperPipeline, AgreesWithCvtColorCompositionOnRealImages) {
  // With cv::cvtColor's grey (which rounds ~0.4 % of colours one level apart): threshold within one
  // level and masks agreeing on > 99.5 % of the pixels.
  const auto data = testing::LoadLabelled();
  if (data.empty()) GTEST_SKIP() << "no data in " << testing::SkyDataDir();
  PaperPipelineWorkspace ws;
  Mask sky;
  for (const auto& li : data) {
    const ValidRegion region = ValidRegion::Full(li.bgr.cols, li.bgr.rows);
    cv::Mat grey, blur, bin;
    cv::cvtColor(li.bgr, grey, cv::COLOR_BGR2GRAY);
    cv::blur(grey, blur, cv::Size(5, 5));
    const double t = cv::threshold(blur, bin, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    PaperPipelineResult r;
    std::string err;
    ASSERT_TRUE(RunPaperPipeline(testing::View(li.bgr), region, PaperPipelineOptions{}, &ws, &sky, &r, &err)) << err;
    EXPECT_LE(std::abs(r.otsu.threshold - static_cast<int>(t)), 1) << li.name;
    const int differ = cv::countNonZero(bin != cv::Mat(sky.height, sky.width, CV_8UC1, sky.data.data()));
    EXPECT_LT(differ, static_cast<int>(0.005 * bin.total())) << li.name;
  }
}

TEST(PaperPipeline, RejectsBadInput) {
  PaperPipelineWorkspace ws;
  Mask sky;
  PaperPipelineResult r;
  std::string err;
  std::vector<uint8_t> px(30 * 20 * 3, 100);
  const ImageView v{30, 20, PixelFormat::kBgr8, 90, px.data()};
  PaperPipelineOptions opt;
  opt.blur_kernel = 4;
  EXPECT_FALSE(RunPaperPipeline(v, ValidRegion::Full(30, 20), opt, &ws, &sky, &r, &err));
  EXPECT_NE(err.find("blur_kernel"), std::string::npos) << err;
  EXPECT_FALSE(RunPaperPipeline(v, ValidRegion::Full(31, 20), PaperPipelineOptions{}, &ws, &sky, &r, &err));
  EXPECT_NE(err.find("does not match"), std::string::npos) << err;
  ImageView bad = v;
  bad.stride = 10;
  EXPECT_FALSE(RunPaperPipeline(bad, ValidRegion::Full(30, 20), PaperPipelineOptions{}, &ws, &sky, &r, &err));
  EXPECT_NE(err.find("stride"), std::string::npos) << err;
  bad = v;
  bad.data = nullptr;
  EXPECT_FALSE(RunPaperPipeline(bad, ValidRegion::Full(30, 20), PaperPipelineOptions{}, &ws, &sky, &r, &err));
}

}  // namespace
}  // namespace skygvins::sky
