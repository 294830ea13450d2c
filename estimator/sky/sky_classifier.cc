#include "estimator/sky/sky_classifier.h"

#include <algorithm>
#include <cmath>
#include <istream>
#include <limits>
#include <ostream>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "estimator/sky/methods.h"
#include "estimator/sky/otsu.h"

namespace skygvins::sky {

// Defined in the generated skyclf_default.cc (the text of estimator/sky/trained/skyclf.txt).
extern const char* const kDefaultSkyClassifierText;

namespace {

constexpr const char* kFeatureNames[kSkyFeatureCount] = {
    "blue", "green", "red", "rel_brightness", "blue_minus_red", "blue_minus_green", "saturation",
    "std_s", "std_m", "std_l", "gradient_s", "gradient_m", "radius", "blue_minus_otsu", "grey_minus_otsu",
    "mean_blue_minus_red_m", "mean_blue_minus_red_l", "mean_brightness_l", "contrast_m", "mean_saturation_l"};

int OddWindow(double size) { return std::max(3, 2 * static_cast<int>(std::lround(size / 2.0)) + 1); }

// Otsu threshold (0..1) of an 8-bit-quantised plane inside the region.
float RegionOtsu(const cv::Mat& plane, const ValidRegion& region) {
  Histogram256 h{};
  for (int y = 0; y < region.height; ++y) {
    const RowSpan s = region.rows[static_cast<size_t>(y)];
    const float* p = plane.ptr<float>(y);
    for (int x = s.begin; x < s.end; ++x) ++h[std::clamp(static_cast<int>(p[x] * 255.0f + 0.5f), 0, 255)];
  }
  return static_cast<float>(OtsuThreshold(h).threshold) / 255.0f;
}

float RegionPercentile(const cv::Mat& plane, const ValidRegion& region, double q) {
  Histogram256 h{};
  uint64_t n = 0;
  for (int y = 0; y < region.height; ++y) {
    const RowSpan s = region.rows[static_cast<size_t>(y)];
    const float* p = plane.ptr<float>(y);
    for (int x = s.begin; x < s.end; ++x, ++n) ++h[std::clamp(static_cast<int>(p[x] * 255.0f + 0.5f), 0, 255)];
  }
  uint64_t acc = 0;
  for (int i = 0; i < 256; ++i) {
    acc += h[i];
    if (static_cast<double>(acc) >= q * static_cast<double>(n)) return std::max(1, i) / 255.0f;
  }
  return 1.0f;
}

cv::Mat LocalStd(const cv::Mat& grey, int k) {
  cv::Mat m, m2, sq;
  cv::blur(grey, m, cv::Size(k, k));
  cv::multiply(grey, grey, sq);
  cv::blur(sq, m2, cv::Size(k, k));
  cv::Mat var = m2 - m.mul(m);
  cv::max(var, 0.0, var);
  cv::sqrt(var, var);
  return var;
}

}  // namespace

const char* SkyFeatureName(int i) { return i >= 0 && i < kSkyFeatureCount ? kFeatureNames[i] : "?"; }

bool ComputeSkyFeatures(const ImageView& img, const ValidRegion& region, SkyFeatureImage* out, std::string* error) {
  std::string why;
  if (!img.IsValid(&why) || !region.Matches(img.width, img.height) || region.Area() == 0) {
    if (error) *error = why.empty() ? "region does not match the image or is empty" : why;
    return false;
  }
  const int w = img.width, h = img.height;
  const cv::Mat raw(h, w, img.format == PixelFormat::kGray8 ? CV_8UC1 : CV_8UC3, const_cast<uint8_t*>(img.data),
                    img.stride);
  cv::Mat bgr8;
  if (img.format == PixelFormat::kGray8) cv::cvtColor(raw, bgr8, cv::COLOR_GRAY2BGR);
  else if (img.format == PixelFormat::kRgb8) cv::cvtColor(raw, bgr8, cv::COLOR_RGB2BGR);
  else bgr8 = raw;
  cv::Mat bgr;
  bgr8.convertTo(bgr, CV_32FC3, 1.0 / 255.0);
  cv::Mat ch[3];
  cv::split(bgr, ch);
  const cv::Mat &B = ch[0], &G = ch[1], &R = ch[2];
  cv::Mat I = (B + G + R) * (1.0 / 3.0);
  double cx, cy, rad;
  detail::RegionDisc(region, &cx, &cy, &rad);
  // Windows scale with the lens circle: 5, 17 and 49 px at the 463 px radius of the training images.
  const int ks = OddWindow(rad / 90.0), km = OddWindow(rad / 27.0), kl = OddWindow(rad / 9.5);
  const float p95 = RegionPercentile(I, region, 0.95);
  const float tb = RegionOtsu(B, region), ti = RegionOtsu(I, region);
  cv::Mat sat;
  {
    cv::Mat mx = cv::max(cv::max(B, G), R), mn = cv::min(cv::min(B, G), R);
    sat = (mx - mn) / (mx + 1e-3);
  }
  const cv::Mat std_s = LocalStd(I, ks), std_m = LocalStd(I, km), std_l = LocalStd(I, kl);
  cv::Mat gx, gy, grad, grad_s, grad_m;
  cv::Sobel(I, gx, CV_32F, 1, 0, 3);
  cv::Sobel(I, gy, CV_32F, 0, 1, 3);
  cv::magnitude(gx, gy, grad);
  cv::blur(grad, grad_s, cv::Size(ks, ks));
  cv::blur(grad, grad_m, cv::Size(km, km));
  const cv::Mat bmr = B - R;
  cv::Mat bmr_m, bmr_l, i_m, i_l, sat_l;
  cv::blur(bmr, bmr_m, cv::Size(km, km));
  cv::blur(bmr, bmr_l, cv::Size(kl, kl));
  cv::blur(I, i_m, cv::Size(km, km));
  cv::blur(I, i_l, cv::Size(kl, kl));
  cv::blur(sat, sat_l, cv::Size(kl, kl));
  const cv::Mat* planes[kSkyFeatureCount] = {&B,     &G,      &R,     nullptr, nullptr, nullptr, &sat,
                                             &std_s, &std_m,  &std_l, &grad_s, &grad_m, nullptr, nullptr,
                                             nullptr, &bmr_m, &bmr_l, nullptr, nullptr, &sat_l};
  out->width = w;
  out->height = h;
  const size_t np = static_cast<size_t>(w) * h;
  out->planes.reserve(static_cast<size_t>(kSkyStage2FeatureCount) * np);  // room for stage 2's context
  out->planes.assign(static_cast<size_t>(kSkyFeatureCount) * np, 0.0f);
  const float inv_p95 = 1.0f / p95;
  for (int y = 0; y < h; ++y) {
    const RowSpan s = region.rows[static_cast<size_t>(y)];
    const size_t row = static_cast<size_t>(y) * w;
    float* o = out->planes.data() + row;
    for (int k = 0; k < kSkyFeatureCount; ++k) {
      if (!planes[k]) continue;
      const float* src = planes[k]->ptr<float>(y);
      std::copy(src + s.begin, src + s.end, o + k * np + s.begin);
    }
    const float *b = B.ptr<float>(y), *r = R.ptr<float>(y), *g = G.ptr<float>(y), *i = I.ptr<float>(y);
    const float *im = i_m.ptr<float>(y), *il = i_l.ptr<float>(y);
    const float dy = static_cast<float>((y - cy) / rad);
    for (int x = s.begin; x < s.end; ++x) {
      const float dx = static_cast<float>((x - cx) / rad);
      o[3 * np + x] = std::min(2.0f, i[x] * inv_p95);
      o[4 * np + x] = b[x] - r[x];
      o[5 * np + x] = b[x] - g[x];
      o[12 * np + x] = std::sqrt(dx * dx + dy * dy);
      o[13 * np + x] = b[x] - tb;
      o[14 * np + x] = i[x] - ti;
      o[17 * np + x] = std::min(2.0f, il[x] * inv_p95);
      o[18 * np + x] = i[x] - im[x];
    }
  }
  return true;
}

bool SkyMlp::IsValid(int expected_inputs, std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  const size_t F = static_cast<size_t>(inputs), H = static_cast<size_t>(hidden);
  if (inputs != expected_inputs)
    return fail("expects " + std::to_string(expected_inputs) + " inputs, has " + std::to_string(inputs));
  if (hidden < 1 || hidden > 256) return fail("hidden must be in [1, 256]");
  if (mean.size() != F || inv_std.size() != F) return fail("mean/inv_std need one value per input");
  if (w1.size() != H * F || b1.size() != H || w2.size() != H) return fail("weight sizes do not match hidden x inputs");
  auto finite = [](const std::vector<float>& v) {
    return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
  };
  if (!finite(mean) || !finite(inv_std) || !finite(w1) || !finite(b1) || !finite(w2) || !std::isfinite(b2))
    return fail("non-finite parameter");
  return true;
}

bool SkyClassifierModel::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  std::string w;
  if (!stage1.IsValid(kSkyFeatureCount, &w)) return fail("stage 1: " + w);
  if (stage2.hidden != 0 && !stage2.IsValid(kSkyStage2FeatureCount, &w)) return fail("stage 2: " + w);
  if (!(threshold > 0.0f && threshold < 1.0f)) return fail("threshold must be in (0, 1)");
  if (smooth_kernel < 1 || smooth_kernel > 31 || smooth_kernel % 2 == 0) return fail("smooth must be odd in [1, 31]");
  if (work_radius < 0 || work_radius > 8192) return fail("work_radius must be in [0, 8192]");
  if (!(min_component >= 0.0f && min_component < 0.5f)) return fail("min_component must be in [0, 0.5)");
  return true;
}

bool ParseSkyClassifier(std::istream& in, SkyClassifierModel* out, std::string* error, const std::string& source) {
  SkyClassifierModel m;
  m.stage1.inputs = kSkyFeatureCount;
  std::string line;
  int lineno = 0;
  bool header = false, have_b2 = false, have_s2_b2 = false;
  auto fail = [&](const std::string& msg) {
    if (error) *error = source + ":" + std::to_string(lineno) + ": " + msg;
    return false;
  };
  while (std::getline(in, line)) {
    ++lineno;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream ls(line);
    std::string key;
    if (!(ls >> key)) continue;
    auto read_floats = [&](std::vector<float>* v, size_t n) {
      v->clear();
      std::string tok;
      while (ls >> tok) {
        char* end = nullptr;
        const float f = std::strtof(tok.c_str(), &end);
        if (end == tok.c_str() || *end != '\0' || !std::isfinite(f)) return false;
        v->push_back(f);
      }
      return v->size() == n;
    };
    const bool s2 = key.rfind("s2_", 0) == 0;
    SkyMlp& mlp = s2 ? m.stage2 : m.stage1;
    const std::string k = s2 ? key.substr(3) : key;
    const size_t F = static_cast<size_t>(s2 ? kSkyStage2FeatureCount : kSkyFeatureCount);
    const size_t H = static_cast<size_t>(std::max(mlp.hidden, 0));
    if (!header) {
      int version = 0;
      if (key != "skyclf" || !(ls >> version) || version != 1) return fail("expected 'skyclf 1' header");
      header = true;
    } else if (key == "features") {
      std::vector<std::string> names;
      std::string n;
      while (ls >> n) names.push_back(n);
      if (names.size() != static_cast<size_t>(kSkyFeatureCount))
        return fail("model has " + std::to_string(names.size()) + " features, this build " +
                    std::to_string(kSkyFeatureCount));
      for (size_t i = 0; i < names.size(); ++i)
        if (names[i] != kFeatureNames[i])
          return fail("feature " + std::to_string(i) + " is '" + names[i] + "', expected '" + kFeatureNames[i] + "'");
    } else if (key == "threshold") {
      if (!(ls >> m.threshold)) return fail("threshold: expected a number");
    } else if (key == "smooth") {
      if (!(ls >> m.smooth_kernel)) return fail("smooth: expected an integer");
    } else if (key == "min_component") {
      if (!(ls >> m.min_component)) return fail("min_component: expected a number");
    } else if (key == "work_radius") {
      if (!(ls >> m.work_radius)) return fail("work_radius: expected an integer");
    } else if (k == "hidden") {
      if (!(ls >> mlp.hidden) || mlp.hidden < 1 || mlp.hidden > 256) return fail(key + " must be an integer in [1, 256]");
      mlp.inputs = static_cast<int>(F);
    } else if (k == "mean" || k == "inv_std") {
      if (!read_floats(k == "mean" ? &mlp.mean : &mlp.inv_std, F))
        return fail(key + ": expected " + std::to_string(F) + " numbers");
    } else if (k == "w1") {
      if (H == 0) return fail(key + " before " + (s2 ? "s2_hidden" : "hidden"));
      if (!read_floats(&mlp.w1, H * F)) return fail(key + ": expected " + std::to_string(H * F) + " numbers");
    } else if (k == "b1" || k == "w2") {
      if (!read_floats(k == "b1" ? &mlp.b1 : &mlp.w2, H)) return fail(key + ": expected " + std::to_string(H) + " numbers");
    } else if (k == "b2") {
      std::vector<float> v;
      if (!read_floats(&v, 1)) return fail(key + ": expected 1 number");
      mlp.b2 = v[0];
      (s2 ? have_s2_b2 : have_b2) = true;
    } else {
      return fail("unknown key '" + key + "'");
    }
  }
  if (!header) return fail("empty model");
  if (!have_b2) return fail("missing b2");
  if (m.stage2.hidden != 0 && !have_s2_b2) return fail("missing s2_b2");
  std::string why;
  if (!m.IsValid(&why)) return fail(why);
  *out = std::move(m);
  return true;
}

void WriteSkyClassifier(const SkyClassifierModel& m, std::ostream& out, const std::string& comment) {
  const auto prec = out.precision(std::numeric_limits<float>::max_digits10);
  std::istringstream cs(comment);
  std::string l;
  while (std::getline(cs, l)) out << "# " << l << "\n";
  out << "skyclf 1\nfeatures";
  for (const char* n : kFeatureNames) out << ' ' << n;
  out << "\nthreshold " << m.threshold << "\nsmooth " << m.smooth_kernel << "\nwork_radius " << m.work_radius << "\nmin_component " << m.min_component << "\n";
  auto put = [&](const std::string& k, const std::vector<float>& v) {
    out << k;
    for (float f : v) out << ' ' << f;
    out << "\n";
  };
  auto put_mlp = [&](const std::string& pre, const SkyMlp& p) {
    out << pre << "hidden " << p.hidden << "\n";
    put(pre + "mean", p.mean);
    put(pre + "inv_std", p.inv_std);
    put(pre + "w1", p.w1);
    put(pre + "b1", p.b1);
    put(pre + "w2", p.w2);
    out << pre << "b2 " << p.b2 << "\n";
  };
  put_mlp("", m.stage1);
  if (m.stage2.hidden != 0) put_mlp("s2_", m.stage2);
  out.precision(prec);
}

const SkyClassifierModel& DefaultSkyClassifier() {
  // A constant built once from compiled-in text (thread-safe static initialisation; never mutated).
  static const SkyClassifierModel model = [] {
    SkyClassifierModel m;
    std::istringstream in(kDefaultSkyClassifierText);
    std::string err;
    if (!ParseSkyClassifier(in, &m, &err, "estimator/sky/trained/skyclf.txt")) m = SkyClassifierModel{};
    return m;
  }();
  return model;
}

void PredictMlp(const SkyFeatureImage& f, const ValidRegion& region, const SkyMlp& m, std::vector<float>* prob) {
  const int w = f.width, h = f.height, F = m.inputs, H = m.hidden;
  prob->assign(static_cast<size_t>(w) * h, 0.0f);
  std::vector<float> z(static_cast<size_t>(F) * w), acc(static_cast<size_t>(w)), out(static_cast<size_t>(w));
  for (int y = 0; y < h; ++y) {
    const RowSpan s = region.rows[static_cast<size_t>(y)];
    const int n = s.end - s.begin;
    if (n <= 0) continue;
    for (int k = 0; k < F; ++k) {
      const float* src = f.plane(k) + static_cast<size_t>(y) * w + s.begin;
      float* dst = z.data() + static_cast<size_t>(k) * w;
      const float mu = m.mean[static_cast<size_t>(k)], is = m.inv_std[static_cast<size_t>(k)];
      for (int x = 0; x < n; ++x) dst[x] = (src[x] - mu) * is;
    }
    std::fill(out.begin(), out.begin() + n, m.b2);
    for (int j = 0; j < H; ++j) {
      const float* wj = m.w1.data() + static_cast<size_t>(j) * F;
      std::fill(acc.begin(), acc.begin() + n, m.b1[static_cast<size_t>(j)]);
      for (int k = 0; k < F; ++k) {
        const float wk = wj[k];
        const float* zk = z.data() + static_cast<size_t>(k) * w;
        for (int x = 0; x < n; ++x) acc[x] += wk * zk[x];
      }
      const float v = m.w2[static_cast<size_t>(j)];
      for (int x = 0; x < n; ++x) out[x] += v * std::max(acc[x], 0.0f);  // ReLU
    }
    float* p = prob->data() + static_cast<size_t>(y) * w + s.begin;
    for (int x = 0; x < n; ++x) p[x] = 1.0f / (1.0f + std::exp(-out[x]));
  }
}

void AppendContextFeatures(const SkyFeatureImage& f, const ValidRegion& region, const std::vector<float>& p1,
                           SkyFeatureImage* out) {
  const int w = f.width, h = f.height;
  const size_t np = static_cast<size_t>(w) * h;
  const int nf = static_cast<int>(f.planes.size() / np);
  out->width = w;
  out->height = h;
  out->planes.resize(static_cast<size_t>(nf + kSkyContextFeatureCount) * np);
  if (&f != out) std::copy(f.planes.begin(), f.planes.end(), out->planes.begin());
  double cx, cy, rad;
  detail::RegionDisc(region, &cx, &cy, &rad);
  // Context windows: 17, 49 and 97 px at the 463 px radius of the training images.
  const int ks[3] = {OddWindow(rad / 27.0), OddWindow(rad / 9.5), OddWindow(rad / 4.8)};
  const cv::Mat p(h, w, CV_32F, const_cast<float*>(p1.data()));
  float* base = out->planes.data() + static_cast<size_t>(nf) * np;
  std::copy(p1.begin(), p1.end(), base);
  for (int i = 0; i < 3; ++i) {
    cv::Mat dst(h, w, CV_32F, base + static_cast<size_t>(i + 1) * np);
    cv::blur(p, dst, cv::Size(ks[i], ks[i]));
  }
}

bool ComputeWorkFeatures(const ImageView& img, const ValidRegion& region, int work_radius, SkyWorkImage* out,
                         std::string* error) {
  std::string why;
  if (!img.IsValid(&why) || !region.Matches(img.width, img.height) || region.Area() == 0) {
    if (error) *error = why.empty() ? "region does not match the image or is empty" : why;
    return false;
  }
  double cx, cy, rad;
  detail::RegionDisc(region, &cx, &cy, &rad);
  const double scale = (work_radius > 0 && work_radius < rad) ? work_radius / rad : 1.0;
  const cv::Mat raw(img.height, img.width, img.format == PixelFormat::kGray8 ? CV_8UC1 : CV_8UC3,
                    const_cast<uint8_t*>(img.data), img.stride);
  cv::Mat bgr;
  if (img.format == PixelFormat::kGray8) cv::cvtColor(raw, bgr, cv::COLOR_GRAY2BGR);
  else if (img.format == PixelFormat::kRgb8) cv::cvtColor(raw, bgr, cv::COLOR_RGB2BGR);
  else bgr = raw;
  cv::Mat small;
  if (scale < 1.0) {
    const int sw = std::max(1, static_cast<int>(std::lround(img.width * scale)));
    const int sh = std::max(1, static_cast<int>(std::lround(img.height * scale)));
    cv::resize(bgr, small, cv::Size(sw, sh), 0, 0, cv::INTER_AREA);
    out->region = region.Resampled(sw, sh);
  } else {
    small = bgr.isContinuous() ? bgr : bgr.clone();
    out->region = region;
  }
  out->width = small.cols;
  out->height = small.rows;
  out->bgr.assign(small.data, small.data + small.total() * 3);
  const ImageView sv{small.cols, small.rows, PixelFormat::kBgr8, static_cast<size_t>(small.cols) * 3, out->bgr.data()};
  if (out->region.Area() == 0) {
    if (error) *error = "valid region vanishes at work scale";
    return false;
  }
  return ComputeSkyFeatures(sv, out->region, &out->features, error);
}

bool SkyProbability(const ImageView& img, const ValidRegion& region, const SkyClassifierModel& m,
                    std::vector<float>* prob_full, std::string* error) {
  std::string why;
  if (!m.IsValid(&why)) {
    if (error) *error = "model: " + why;
    return false;
  }
  SkyWorkImage work;
  if (!ComputeWorkFeatures(img, region, m.work_radius, &work, error)) return false;
  std::vector<float> prob;
  PredictMlp(work.features, work.region, m.stage1, &prob);
  if (m.stage2.hidden != 0) {
    AppendContextFeatures(work.features, work.region, prob, &work.features);
    PredictMlp(work.features, work.region, m.stage2, &prob);
  }
  cv::Mat p(work.height, work.width, CV_32F, prob.data());
  if (m.smooth_kernel > 1) cv::blur(p, p, cv::Size(m.smooth_kernel, m.smooth_kernel));
  prob_full->resize(static_cast<size_t>(img.width) * img.height);
  cv::Mat full(img.height, img.width, CV_32F, prob_full->data());
  if (work.width != img.width || work.height != img.height)
    cv::resize(p, full, full.size(), 0, 0, cv::INTER_LINEAR);
  else
    p.copyTo(full);
  return true;
}

void RemoveSmallSkyComponents(Mask* mask, const ValidRegion& region, double min_fraction) {
  if (min_fraction <= 0.0) return;
  cv::Mat m(mask->height, mask->width, CV_8UC1, mask->data.data()), labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(m, labels, stats, centroids, 8, CV_32S);
  const double amin = min_fraction * static_cast<double>(region.Area());
  std::vector<uint8_t> drop(static_cast<size_t>(n), 0);
  for (int l = 1; l < n; ++l) drop[static_cast<size_t>(l)] = stats.at<int>(l, cv::CC_STAT_AREA) < amin;
  for (int y = 0; y < mask->height; ++y) {
    const int* lab = labels.ptr<int>(y);
    uint8_t* o = mask->row(y);
    for (int x = 0; x < mask->width; ++x)
      if (drop[static_cast<size_t>(lab[x])]) o[x] = 0;
  }
}

bool ClassifySky(const ImageView& img, const ValidRegion& region, const SkyClassifierModel& m, Mask* out,
                 std::string* error) {
  std::vector<float> prob;
  if (!SkyProbability(img, region, m, &prob, error)) return false;
  out->Reset(img.width, img.height);
  for (int y = 0; y < img.height; ++y) {
    const RowSpan s = region.rows[static_cast<size_t>(y)];
    const float* pr = prob.data() + static_cast<size_t>(y) * img.width;
    uint8_t* o = out->row(y);
    for (int x = s.begin; x < s.end; ++x) o[x] = pr[x] >= m.threshold ? 255 : 0;
  }
  RemoveSmallSkyComponents(out, region, m.min_component);
  return true;
}

}  // namespace skygvins::sky
