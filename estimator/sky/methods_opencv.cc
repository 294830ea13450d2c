// The comparison methods of the paper's Table 2, composed from OpenCV (the only OpenCV-heavy
// translation unit of the sky module besides the classifier's resampling).
#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ml.hpp>

#include "estimator/sky/methods.h"

namespace skygvins::sky::detail {
namespace {

cv::Mat AsBgr(const ImageView& img) {
  const int type = img.format == PixelFormat::kGray8 ? CV_8UC1 : CV_8UC3;
  cv::Mat m(img.height, img.width, type, const_cast<uint8_t*>(img.data), img.stride);
  cv::Mat bgr;
  if (img.format == PixelFormat::kGray8) cv::cvtColor(m, bgr, cv::COLOR_GRAY2BGR);
  else if (img.format == PixelFormat::kRgb8) cv::cvtColor(m, bgr, cv::COLOR_RGB2BGR);
  else bgr = m;
  return bgr;
}

// Shrinks so that the longer side is at most max_side (INTER_AREA).
cv::Mat Shrink(const cv::Mat& m, int max_side, double* scale) {
  *scale = std::min(1.0, static_cast<double>(max_side) / std::max(m.cols, m.rows));
  if (*scale >= 1.0) return m;
  cv::Mat s;
  cv::resize(m, s, cv::Size(), *scale, *scale, cv::INTER_AREA);
  return s;
}

// Fixed seed regions in the small image: 1 = sky seed (central disc, radius 0.2 R: the zenith),
// 2 = non-sky seed (rim ring 0.85 R .. R: the horizon), 0 = unknown, 3 = outside the region.
cv::Mat SeedMap(const ValidRegion& region, const cv::Size& small, double scale) {
  double cx, cy, rad;
  RegionDisc(region, &cx, &cy, &rad);
  cv::Mat seeds(small, CV_8UC1);
  for (int y = 0; y < small.height; ++y)
    for (int x = 0; x < small.width; ++x) {
      const double fx = (x + 0.5) / scale - 0.5, fy = (y + 0.5) / scale - 0.5;
      const int ix = std::clamp(static_cast<int>(std::lround(fx)), 0, region.width - 1);
      const int iy = std::clamp(static_cast<int>(std::lround(fy)), 0, region.height - 1);
      const double r = std::hypot(fx - cx, fy - cy) / rad;
      uint8_t v = 0;
      if (!region.Contains(ix, iy)) v = 3;
      else if (r <= 0.2) v = 1;
      else if (r >= 0.85) v = 2;
      seeds.at<uint8_t>(y, x) = v;
    }
  return seeds;
}

// Upsamples a small 0/255 map to full size (nearest) and clears pixels outside the region.
void UpsampleToMask(const cv::Mat& small, const ValidRegion& region, Mask* out) {
  cv::Mat big;
  cv::resize(small, big, cv::Size(region.width, region.height), 0, 0, cv::INTER_NEAREST);
  out->Reset(region.width, region.height);
  for (int y = 0; y < region.height; ++y) {
    const RowSpan s = region.rows[static_cast<size_t>(y)];
    const uint8_t* b = big.ptr<uint8_t>(y);
    uint8_t* o = out->row(y);
    for (int x = s.begin; x < s.end; ++x) o[x] = b[x] ? 255 : 0;
  }
}

}  // namespace

void RegionDisc(const ValidRegion& region, double* cx, double* cy, double* radius) {
  // Centroid; radius from the widest row (a lens circle clipped by the frame keeps its diameter
  // there) or from the area, whichever is larger.
  double sx = 0, sy = 0, n = 0, widest = 0;
  for (int y = 0; y < region.height; ++y) {
    const RowSpan s = region.rows[static_cast<size_t>(y)];
    const double len = s.end - s.begin;
    if (len <= 0) continue;
    sx += len * 0.5 * (s.begin + s.end - 1);
    sy += len * y;
    n += len;
    widest = std::max(widest, len);
  }
  *cx = n > 0 ? sx / n : 0.5 * region.width;
  *cy = n > 0 ? sy / n : 0.5 * region.height;
  *radius = std::max({1.0, 0.5 * widest, std::sqrt(n / 3.14159265358979323846)});
}

void SegmentLocal(const ImageView& img, const ValidRegion& region, const uint8_t* grey_blur,
                  const LocalThresholdOptions& opt, Mask* out) {
  const cv::Mat grey(img.height, img.width, CV_8UC1, const_cast<uint8_t*>(grey_blur));
  cv::Mat bin;
  // THRESH_BINARY: 255 where pixel > local mean - C; C = offset.
  cv::adaptiveThreshold(grey, bin, 255, cv::ADAPTIVE_THRESH_MEAN_C, cv::THRESH_BINARY, opt.block_size, opt.offset);
  out->Reset(img.width, img.height);
  for (int y = 0; y < img.height; ++y) {
    const RowSpan s = region.rows[static_cast<size_t>(y)];
    const uint8_t* b = bin.ptr<uint8_t>(y);
    uint8_t* o = out->row(y);
    for (int x = s.begin; x < s.end; ++x) o[x] = b[x];
  }
}

void SegmentGrabCut(const ImageView& img, const ValidRegion& region, int work_max_side, Mask* out) {
  double scale = 1.0;
  const cv::Mat small = Shrink(AsBgr(img), work_max_side, &scale);
  const cv::Mat seeds = SeedMap(region, small.size(), scale);
  cv::Mat gc(small.size(), CV_8UC1);
  for (int i = 0; i < static_cast<int>(gc.total()); ++i) {
    const uint8_t s = seeds.data[i];
    gc.data[i] = s == 1 ? cv::GC_FGD : (s == 0 ? cv::GC_PR_FGD : cv::GC_BGD);
  }
  cv::Mat bgd, fgd;
  cv::grabCut(small, gc, cv::Rect(), bgd, fgd, 3, cv::GC_INIT_WITH_MASK);
  cv::Mat bin = (gc == cv::GC_FGD) | (gc == cv::GC_PR_FGD);
  UpsampleToMask(bin, region, out);
}

void SegmentSvm(const ImageView& img, const ValidRegion& region, int work_max_side, Mask* out) {
  double scale = 1.0;
  const cv::Mat small = Shrink(AsBgr(img), work_max_side, &scale);
  const cv::Mat seeds = SeedMap(region, small.size(), scale);
  // Training set: every k-th seed pixel of each class (deterministic), colour scaled to [0, 1].
  std::vector<int> idx[2];
  for (int i = 0; i < static_cast<int>(seeds.total()); ++i)
    if (seeds.data[i] == 1 || seeds.data[i] == 2) idx[seeds.data[i] - 1].push_back(i);
  constexpr size_t kPerClass = 400;
  cv::Mat samples(0, 3, CV_32F), labels(0, 1, CV_32S);
  for (int c = 0; c < 2; ++c) {
    const size_t step = std::max<size_t>(1, idx[c].size() / kPerClass);
    for (size_t j = 0; j < idx[c].size(); j += step) {
      const cv::Vec3b p = small.at<cv::Vec3b>(idx[c][j] / small.cols, idx[c][j] % small.cols);
      const float row[3] = {p[0] / 255.f, p[1] / 255.f, p[2] / 255.f};
      samples.push_back(cv::Mat(1, 3, CV_32F, const_cast<float*>(row)).clone());
      labels.push_back(c == 0 ? 1 : 0);
    }
  }
  cv::Mat bin(small.size(), CV_8UC1, cv::Scalar(0));
  if (samples.rows >= 2 && cv::countNonZero(labels) > 0 && cv::countNonZero(labels) < labels.rows) {
    cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
    svm->setType(cv::ml::SVM::C_SVC);
    svm->setKernel(cv::ml::SVM::RBF);
    svm->setC(1.0);
    svm->setGamma(10.0);
    svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 1000, 1e-4));
    svm->train(samples, cv::ml::ROW_SAMPLE, labels);
    cv::Mat all(static_cast<int>(small.total()), 3, CV_32F);
    for (int i = 0; i < static_cast<int>(small.total()); ++i) {
      const cv::Vec3b p = small.at<cv::Vec3b>(i / small.cols, i % small.cols);
      for (int ch = 0; ch < 3; ++ch) all.at<float>(i, ch) = p[ch] / 255.f;
    }
    cv::Mat pred;
    svm->predict(all, pred);
    for (int i = 0; i < static_cast<int>(small.total()); ++i)
      bin.data[i] = (seeds.data[i] != 3 && pred.at<float>(i) > 0.5f) ? 255 : 0;
  }
  UpsampleToMask(bin, region, out);
}

void SegmentKmeans(const ImageView& img, const ValidRegion& region, int work_max_side, Mask* out) {
  const cv::Mat bgr = AsBgr(img);
  double scale = 1.0;
  const cv::Mat small = Shrink(bgr, work_max_side, &scale);
  const cv::Mat seeds = SeedMap(region, small.size(), scale);
  std::vector<cv::Vec3f> pts;
  for (int i = 0; i < static_cast<int>(small.total()); ++i)
    if (seeds.data[i] != 3) pts.push_back(cv::Vec3f(small.at<cv::Vec3b>(i / small.cols, i % small.cols)));
  out->Reset(img.width, img.height);
  if (pts.size() < 2) return;
  // Deterministic start (no global RNG): label 1 = brighter than the mean brightness.
  double mean = 0;
  for (const auto& p : pts) mean += p[0] + p[1] + p[2];
  mean /= static_cast<double>(pts.size());
  cv::Mat labels(static_cast<int>(pts.size()), 1, CV_32S);
  for (size_t i = 0; i < pts.size(); ++i) labels.at<int>(static_cast<int>(i)) = (pts[i][0] + pts[i][1] + pts[i][2]) > mean;
  cv::Mat centers;
  cv::kmeans(cv::Mat(pts).reshape(1), 2, labels,
             cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 20, 0.1), 1,
             cv::KMEANS_USE_INITIAL_LABELS, centers);
  const cv::Vec3f c0(centers.ptr<float>(0)), c1(centers.ptr<float>(1));
  const int sky_label = (c1[0] + c1[1] + c1[2]) > (c0[0] + c0[1] + c0[2]) ? 1 : 0;  // sky = brighter
  const cv::Vec3f cs = sky_label ? c1 : c0, cn = sky_label ? c0 : c1;
  // Full-resolution assignment to the nearer centre.
  for (int y = 0; y < img.height; ++y) {
    const RowSpan s = region.rows[static_cast<size_t>(y)];
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    uint8_t* o = out->row(y);
    for (int x = s.begin; x < s.end; ++x) {
      const cv::Vec3f p(row[x]);
      o[x] = cv::norm(p - cs, cv::NORM_L2SQR) < cv::norm(p - cn, cv::NORM_L2SQR) ? 255 : 0;
    }
  }
}

}  // namespace skygvins::sky::detail
