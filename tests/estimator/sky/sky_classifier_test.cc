#include "estimator/sky/sky_classifier.h"

#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "estimator/sky/segmentation.h"
#include "tests/estimator/sky/test_util.h"

namespace skygvins::sky {
namespace {

TEST(SkyClassifier, ShippedModelIsValid) {
  std::string why;
  const SkyClassifierModel& m = DefaultSkyClassifier();
  EXPECT_TRUE(m.IsValid(&why)) << why;
  EXPECT_GE(m.stage1.hidden, 4);
  EXPECT_EQ(m.stage1.inputs, kSkyFeatureCount);
  EXPECT_EQ(m.fine.inputs, kSkyFineFeatureCount);  // the shipped model has its full-resolution stage
  EXPECT_GT(m.fine_band, 0.0f);
  EXPECT_GT(m.work_radius, 0);  // and classifies at a reduced scale
}

TEST(SkyClassifier, WriteThenParseIsExact) {
  const SkyClassifierModel& m = DefaultSkyClassifier();
  std::stringstream ss;
  WriteSkyClassifier(m, ss, "two\nline comment");
  SkyClassifierModel q;
  std::string err;
  ASSERT_TRUE(ParseSkyClassifier(ss, &q, &err)) << err;
  for (auto [a, b] :
       {std::pair{&q.stage1, &m.stage1}, std::pair{&q.stage2, &m.stage2}, std::pair{&q.fine, &m.fine}}) {
    EXPECT_EQ(a->hidden, b->hidden);
    EXPECT_EQ(a->w1, b->w1);
    EXPECT_EQ(a->b1, b->b1);
    EXPECT_EQ(a->w2, b->w2);
    EXPECT_EQ(a->b2, b->b2);
    EXPECT_EQ(a->mean, b->mean);
    EXPECT_EQ(a->inv_std, b->inv_std);
  }
  EXPECT_EQ(q.threshold, m.threshold);
  EXPECT_EQ(q.smooth_kernel, m.smooth_kernel);
  EXPECT_EQ(q.work_radius, m.work_radius);
  EXPECT_EQ(q.fine_band, m.fine_band);
}

TEST(SkyClassifier, ParseErrorsNameTheLine) {
  std::stringstream good;
  WriteSkyClassifier(DefaultSkyClassifier(), good);
  const std::string text = good.str();
  auto parse = [](const std::string& t, std::string* err) {
    std::istringstream in(t);
    SkyClassifierModel m;
    return ParseSkyClassifier(in, &m, err, "m.txt");
  };
  std::string err;
  EXPECT_FALSE(parse("", &err));
  EXPECT_FALSE(parse("skyclf 2\n", &err));
  EXPECT_NE(err.find("m.txt:1:"), std::string::npos) << err;
  EXPECT_FALSE(parse(text + "bogus 1\n", &err));
  EXPECT_NE(err.find("unknown key 'bogus'"), std::string::npos) << err;
  std::string t2 = text;
  t2.replace(t2.find("features blue"), 13, "features BLUE");
  EXPECT_FALSE(parse(t2, &err));
  EXPECT_NE(err.find("m.txt:2: feature 0 is 'BLUE'"), std::string::npos) << err;
  std::string t3 = text;
  t3.replace(t3.find("\nb2 "), 4, "\nb2 nan ");
  EXPECT_FALSE(parse(t3, &err));
  std::string t4 = text;
  const size_t hpos = t4.find("\nhidden ");
  t4.replace(hpos, t4.find('\n', hpos + 1) - hpos, "\nhidden 0");
  EXPECT_FALSE(parse(t4, &err));
  EXPECT_NE(err.find("hidden must be an integer in [1, 256]"), std::string::npos) << err;
}

// The 32-pixel vector tiles and the scalar tail compute the same logits, bit for bit, and both
// equal a plain double-precision evaluation of the perceptron.
TEST(SkyClassifier, MlpLogitsTilesEqualTailAndReference) {
  const SkyMlp& m = DefaultSkyClassifier().fine;
  const int F = m.inputs, n = 77;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.5f);
  std::vector<float> z(static_cast<size_t>(F) * n);
  for (float& v : z) v = u(rng);
  std::vector<float> zb = z, all(n);
  MlpLogits(m, zb.data(), n, all.data());
  for (int i = 0; i < n; ++i) {
    std::vector<float> one(static_cast<size_t>(F));
    for (int k = 0; k < F; ++k) one[static_cast<size_t>(k)] = z[static_cast<size_t>(k) * n + i];
    float o = 0.0f;
    MlpLogits(m, one.data(), 1, &o);  // one pixel: always the scalar tail
    EXPECT_EQ(o, all[static_cast<size_t>(i)]) << "pixel " << i;
    double ref = m.b2;
    for (int j = 0; j < m.hidden; ++j) {
      double a = m.b1[static_cast<size_t>(j)];
      for (int k = 0; k < F; ++k)
        a += static_cast<double>(m.w1[static_cast<size_t>(j) * F + k]) *
             ((z[static_cast<size_t>(k) * n + i] - m.mean[static_cast<size_t>(k)]) * m.inv_std[static_cast<size_t>(k)]);
      ref += m.w2[static_cast<size_t>(j)] * std::max(a, 0.0);
    }
    EXPECT_NEAR(o, ref, 1e-4 * (1.0 + std::abs(ref))) << "pixel " << i;
  }
}

// Our integer-factor downsample equals OpenCV's INTER_AREA where both are exact (integer ratio).
TEST(SkyClassifier, BoxDownsampleEqualsOpenCvAreaAtIntegerRatios) {
  cv::Mat img(96, 120, CV_8UC3);
  cv::RNG rng(5);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  for (int k : {1, 2, 3, 4}) {
    std::vector<uint8_t> ours;
    BoxDownsample(img.data, img.cols, img.rows, img.step[0], 3, k, &ours);
    cv::Mat ref;
    cv::resize(img, ref, cv::Size(img.cols / k, img.rows / k), 0, 0, cv::INTER_AREA);
    ASSERT_EQ(ours.size(), ref.total() * 3) << "k " << k;
    int maxdiff = 0;
    for (size_t i = 0; i < ours.size(); ++i) maxdiff = std::max(maxdiff, std::abs(int{ours[i]} - int{ref.data[i]}));
    EXPECT_LE(maxdiff, 1) << "k " << k;  // rounding of the mean (ours: to nearest, half up)
  }
}

TEST(SkyClassifier, DownsampleRegionKeepsBlocksWhoseCentreIsInside) {
  const ValidRegion full = ValidRegion::Circle(131, 101, 64.3, 49.1, 47.5);
  for (int k : {2, 3, 4, 5}) {
    const ValidRegion r = DownsampleRegion(full, k);
    ASSERT_EQ(r.width, 131 / k);
    ASSERT_EQ(r.height, 101 / k);
    for (int y = 0; y < r.height; ++y)
      for (int x = 0; x < r.width; ++x)
        ASSERT_EQ(r.Contains(x, y), full.Contains(x * k + k / 2, y * k + k / 2)) << k << " " << x << "," << y;
  }
}

// The C++ inference through the public Segment API reproduces the trainer's own predictions: the
// per-image training-set IoU written by tools/sky_train into the shipped model's header.
TEST(SkyClassifier, InferenceReproducesTrainerPredictions) {
  const auto data = testing::LoadLabelled();
  if (data.empty()) GTEST_SKIP() << "no data in " << testing::SkyDataDir();
  const std::string path = std::string(SKYGVINS_SOURCE_DIR) + "/estimator/sky/trained/skyclf.txt";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::map<std::string, double> want;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("# training-set IoU", 0) != 0) continue;
    std::istringstream ls(line.substr(line.find(':') + 1));
    for (std::string tok; ls >> tok;) want[tok.substr(0, tok.find('='))] = std::stod(tok.substr(tok.find('=') + 1));
  }
  ASSERT_EQ(want.size(), data.size()) << "per-image training IoU line missing in " << path;
  SegmentationOptions opt;
  opt.method = SegmentationMethod::kSkyClassifier;
  SegmentationWorkspace ws;  // reused across images, as in the service
  for (const auto& li : data) {
    const ValidRegion region = ValidRegion::Inscribed(li.bgr.cols, li.bgr.rows);
    SegmentationResult r;
    Segment(testing::View(li.bgr), region, opt, nullptr, &ws, &r);
    ASSERT_TRUE(r.ok()) << li.name << ": " << r.reason;
    const std::string id = li.name.substr(0, 6);
    ASSERT_TRUE(want.count(id)) << id;
    // Same machine: equal to the 6 printed decimals. The margin (about 100 of ~800k circle pixels)
    // covers OpenCV's CPU-dispatched float box filters moving boundary pixels on another CPU.
    EXPECT_NEAR(SkyIou(r.sky, testing::ToMask(li.mask), region), want[id], 2e-4) << li.name;
  }
}

}  // namespace
}  // namespace skygvins::sky
