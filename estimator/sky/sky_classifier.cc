#include "estimator/sky/sky_classifier.h"

#include <algorithm>
#include <cmath>
#include <cstring>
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

constexpr const char* kFineFeatureNames[kSkyFineFeatureCount] = {
    "coarse_logit", "blue_rel", "green_rel", "red_rel", "blue_minus_local", "green_minus_local", "red_minus_local",
    "blue_minus_red"};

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

}  // namespace

// OpenCV buffers of the feature computation, kept across frames so a frame allocates nothing.
struct SkyClassifierScratch {
  cv::Mat bgr8, bgr, ch[3], I, sat, mx, mn, tmp, std_s, std_m, std_l, m, m2, sq, gx, gy, grad, grad_s, grad_m, bmr,
      bmr_m, bmr_l, i_m, i_l, sat_l;
  std::vector<uint8_t> small;
};

SkyClassifierWorkspace::SkyClassifierWorkspace() : scratch(std::make_unique<SkyClassifierScratch>()) {}
SkyClassifierWorkspace::~SkyClassifierWorkspace() = default;
SkyClassifierWorkspace::SkyClassifierWorkspace(SkyClassifierWorkspace&&) noexcept = default;
SkyClassifierWorkspace& SkyClassifierWorkspace::operator=(SkyClassifierWorkspace&&) noexcept = default;

namespace {

void LocalStd(const cv::Mat& grey, int k, SkyClassifierScratch& S, cv::Mat* out) {
  cv::blur(grey, S.m, cv::Size(k, k));
  cv::multiply(grey, grey, S.sq);
  cv::blur(S.sq, S.m2, cv::Size(k, k));
  cv::multiply(S.m, S.m, S.sq);
  cv::subtract(S.m2, S.sq, *out);
  cv::max(*out, 0.0, *out);
  cv::sqrt(*out, *out);
}

}  // namespace

const char* SkyFeatureName(int i) { return i >= 0 && i < kSkyFeatureCount ? kFeatureNames[i] : "?"; }
const char* SkyFineFeatureName(int i) { return i >= 0 && i < kSkyFineFeatureCount ? kFineFeatureNames[i] : "?"; }

bool ComputeSkyFeatures(const ImageView& img, const ValidRegion& region, SkyFeatureImage* out, std::string* error,
                        SkyClassifierScratch* scratch) {
  SkyClassifierScratch local;
  SkyClassifierScratch& S = scratch ? *scratch : local;
  std::string why;
  if (!img.IsValid(&why) || !region.Matches(img.width, img.height) || region.Area() == 0) {
    if (error) *error = why.empty() ? "region does not match the image or is empty" : why;
    return false;
  }
  const int w = img.width, h = img.height;
  const cv::Mat raw(h, w, img.format == PixelFormat::kGray8 ? CV_8UC1 : CV_8UC3, const_cast<uint8_t*>(img.data),
                    img.stride);
  cv::Mat in = raw;
  if (img.format == PixelFormat::kGray8) {
    cv::cvtColor(raw, S.bgr8, cv::COLOR_GRAY2BGR);
    in = S.bgr8;
  } else if (img.format == PixelFormat::kRgb8) {
    cv::cvtColor(raw, S.bgr8, cv::COLOR_RGB2BGR);
    in = S.bgr8;
  }
  in.convertTo(S.bgr, CV_32FC3, 1.0 / 255.0);
  cv::split(S.bgr, S.ch);
  const cv::Mat &B = S.ch[0], &G = S.ch[1], &R = S.ch[2];
  cv::add(B, G, S.I);
  cv::add(S.I, R, S.I);
  S.I.convertTo(S.I, -1, 1.0 / 3.0);
  const cv::Mat& I = S.I;
  double cx, cy, rad;
  detail::RegionDisc(region, &cx, &cy, &rad);
  // Windows scale with the lens circle: 5, 17 and 49 px at the 463 px radius of the training images.
  const int ks = OddWindow(rad / 90.0), km = OddWindow(rad / 27.0), kl = OddWindow(rad / 9.5);
  const float p95 = RegionPercentile(I, region, 0.95);
  const float tb = RegionOtsu(B, region), ti = RegionOtsu(I, region);
  cv::max(B, G, S.mx);
  cv::max(S.mx, R, S.mx);
  cv::min(B, G, S.mn);
  cv::min(S.mn, R, S.mn);
  cv::subtract(S.mx, S.mn, S.sat);
  cv::add(S.mx, 1e-3, S.tmp);
  cv::divide(S.sat, S.tmp, S.sat);
  LocalStd(I, ks, S, &S.std_s);
  LocalStd(I, km, S, &S.std_m);
  LocalStd(I, kl, S, &S.std_l);
  cv::Sobel(I, S.gx, CV_32F, 1, 0, 3);
  cv::Sobel(I, S.gy, CV_32F, 0, 1, 3);
  cv::magnitude(S.gx, S.gy, S.grad);
  cv::blur(S.grad, S.grad_s, cv::Size(ks, ks));
  cv::blur(S.grad, S.grad_m, cv::Size(km, km));
  cv::subtract(B, R, S.bmr);
  cv::blur(S.bmr, S.bmr_m, cv::Size(km, km));
  cv::blur(S.bmr, S.bmr_l, cv::Size(kl, kl));
  cv::blur(I, S.i_m, cv::Size(km, km));
  cv::blur(I, S.i_l, cv::Size(kl, kl));
  cv::blur(S.sat, S.sat_l, cv::Size(kl, kl));
  const cv::Mat &i_m = S.i_m, &i_l = S.i_l;
  const cv::Mat* planes[kSkyFeatureCount] = {&B,       &G,       &R,       nullptr,  nullptr, nullptr, &S.sat,
                                             &S.std_s, &S.std_m, &S.std_l, &S.grad_s, &S.grad_m, nullptr, nullptr,
                                             nullptr,  &S.bmr_m, &S.bmr_l, nullptr,  nullptr, &S.sat_l};
  out->width = w;
  out->height = h;
  const size_t np = static_cast<size_t>(w) * h;
  // Room for stage 2's context. Pixels outside the region are zeroed only when the size changes:
  // they are never written and never read by the perceptrons.
  const size_t need = static_cast<size_t>(kSkyFeatureCount) * np;
  if (out->planes.size() != need) {
    out->planes.reserve(static_cast<size_t>(kSkyStage2FeatureCount) * np);
    out->planes.assign(need, 0.0f);
  }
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
  if (fine.hidden != 0 && !fine.IsValid(kSkyFineFeatureCount, &w)) return fail("fine stage: " + w);
  if (!(fine_band >= 0.0f && fine_band <= kSkyLogitClamp)) return fail("fine_band must be in [0, 9]");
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
  bool header = false, have_b2 = false, have_s2_b2 = false, have_fine_b2 = false;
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
    const bool fn = key.rfind("fine_", 0) == 0 && key != "fine_band" && key != "fine_features";
    SkyMlp& mlp = s2 ? m.stage2 : (fn ? m.fine : m.stage1);
    const std::string k = s2 ? key.substr(3) : (fn ? key.substr(5) : key);
    const size_t F =
        static_cast<size_t>(s2 ? kSkyStage2FeatureCount : (fn ? kSkyFineFeatureCount : kSkyFeatureCount));
    const char* hidden_key = s2 ? "s2_hidden" : (fn ? "fine_hidden" : "hidden");
    const size_t H = static_cast<size_t>(std::max(mlp.hidden, 0));
    if (!header) {
      int version = 0;
      if (key != "skyclf" || !(ls >> version) || version != 1) return fail("expected 'skyclf 1' header");
      header = true;
    } else if (key == "features" || key == "fine_features") {
      // The model's feature list must be this build's, name by name.
      const bool fine = key == "fine_features";
      const char* const* expected = fine ? kFineFeatureNames : kFeatureNames;
      const size_t count = static_cast<size_t>(fine ? kSkyFineFeatureCount : kSkyFeatureCount);
      const std::string what = fine ? "fine feature" : "feature";
      std::vector<std::string> names;
      std::string n;
      while (ls >> n) names.push_back(n);
      if (names.size() != count)
        return fail("model has " + std::to_string(names.size()) + " " + what + "s, this build " + std::to_string(count));
      for (size_t i = 0; i < names.size(); ++i)
        if (names[i] != expected[i])
          return fail(what + " " + std::to_string(i) + " is '" + names[i] + "', expected '" + expected[i] + "'");
    } else if (key == "fine_band") {
      if (!(ls >> m.fine_band)) return fail("fine_band: expected a number");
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
      if (H == 0) return fail(key + " before " + hidden_key);
      if (!read_floats(&mlp.w1, H * F)) return fail(key + ": expected " + std::to_string(H * F) + " numbers");
    } else if (k == "b1" || k == "w2") {
      if (!read_floats(k == "b1" ? &mlp.b1 : &mlp.w2, H)) return fail(key + ": expected " + std::to_string(H) + " numbers");
    } else if (k == "b2") {
      std::vector<float> v;
      if (!read_floats(&v, 1)) return fail(key + ": expected 1 number");
      mlp.b2 = v[0];
      (s2 ? have_s2_b2 : (fn ? have_fine_b2 : have_b2)) = true;
    } else {
      return fail("unknown key '" + key + "'");
    }
  }
  if (!header) return fail("empty model");
  if (!have_b2) return fail("missing b2");
  if (m.stage2.hidden != 0 && !have_s2_b2) return fail("missing s2_b2");
  if (m.fine.hidden != 0 && !have_fine_b2) return fail("missing fine_b2");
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
  if (m.fine.hidden != 0) {
    out << "fine_features";
    for (const char* n : kFineFeatureNames) out << ' ' << n;
    out << "\nfine_band " << m.fine_band << "\n";
    put_mlp("fine_", m.fine);
  }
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

namespace {

// The perceptron's hot loop, compiled for AVX-512, AVX2 and the baseline and picked at load time
// (GCC target_clones). Pixels go in tiles of 32 whose hidden accumulators stay in registers; every
// pixel's arithmetic is the same sequence in both versions and in the tail (no FMA contraction in
// ISO C++ mode), so the logits are bit-identical whichever runs.
__attribute__((target_clones("avx512f", "avx2", "default"))) void MlpTiles(const float* w1, const float* b1, const float* w2,
                                                                 float b2, int F, int H, const float* z, int n,
                                                                 float* out) {
  // GCC vector extensions: 16 lanes (one AVX-512 register, two AVX ones, four SSE ones).
  typedef float V16 __attribute__((vector_size(64)));
  auto load = [](const float* p) {
    V16 v;
    std::memcpy(&v, p, sizeof(v));
    return v;
  };
  const V16 zero = {};
  int x0 = 0;
  for (; x0 + 32 <= n; x0 += 32) {
    V16 o0 = zero + b2, o1 = o0;
    for (int j = 0; j < H; ++j) {
      const float* wj = w1 + static_cast<size_t>(j) * F;
      V16 a0 = zero + b1[j], a1 = a0;
      for (int k = 0; k < F; ++k) {
        const float* zk = z + static_cast<size_t>(k) * n + x0;
        const V16 wk = zero + wj[k];
        a0 += wk * load(zk);
        a1 += wk * load(zk + 16);
      }
      const V16 v = zero + w2[j];
      a0 = a0 < zero ? zero : a0;  // ReLU, as std::max(a, 0.0f) below
      a1 = a1 < zero ? zero : a1;
      o0 += v * a0;
      o1 += v * a1;
    }
    std::memcpy(out + x0, &o0, sizeof(o0));
    std::memcpy(out + x0 + 16, &o1, sizeof(o1));
  }
  for (int x = x0; x < n; ++x) {
    float o = b2;
    for (int j = 0; j < H; ++j) {
      const float* wj = w1 + static_cast<size_t>(j) * F;
      float a = b1[j];
      for (int k = 0; k < F; ++k) a += wj[k] * z[static_cast<size_t>(k) * n + x];
      o += w2[j] * std::max(a, 0.0f);
    }
    out[x] = o;
  }
}

}  // namespace

void MlpLogits(const SkyMlp& m, float* z, int n, float* out) {
  const int F = m.inputs;
  for (int k = 0; k < F; ++k) {
    float* zk = z + static_cast<size_t>(k) * n;
    const float mu = m.mean[static_cast<size_t>(k)], is = m.inv_std[static_cast<size_t>(k)];
    for (int x = 0; x < n; ++x) zk[x] = (zk[x] - mu) * is;
  }
  MlpTiles(m.w1.data(), m.b1.data(), m.w2.data(), m.b2, F, m.hidden, z, n, out);
}

namespace {

// Per-pixel logits (as_prob: sigmoid) of one perceptron over the region of f; 0 outside.
void PredictRows(const SkyFeatureImage& f, const ValidRegion& region, const SkyMlp& m, bool as_prob,
                 std::vector<float>* res) {
  const int w = f.width, h = f.height, F = m.inputs;
  res->assign(static_cast<size_t>(w) * h, as_prob ? 0.0f : -kSkyLogitClamp);
  std::vector<float> z(static_cast<size_t>(F) * w), out(static_cast<size_t>(w));
  for (int y = 0; y < h; ++y) {
    const RowSpan s = region.rows[static_cast<size_t>(y)];
    const int n = s.end - s.begin;
    if (n <= 0) continue;
    for (int k = 0; k < F; ++k) {
      const float* src = f.plane(k) + static_cast<size_t>(y) * w + s.begin;
      std::copy(src, src + n, z.data() + static_cast<size_t>(k) * n);
    }
    MlpLogits(m, z.data(), n, out.data());
    float* p = res->data() + static_cast<size_t>(y) * w + s.begin;
    if (as_prob)
      for (int x = 0; x < n; ++x) p[x] = 1.0f / (1.0f + std::exp(-out[x]));
    else
      for (int x = 0; x < n; ++x) p[x] = std::clamp(out[x], -kSkyLogitClamp, kSkyLogitClamp);
  }
}

}  // namespace

void PredictMlp(const SkyFeatureImage& f, const ValidRegion& region, const SkyMlp& m, std::vector<float>* prob) {
  PredictRows(f, region, m, true, prob);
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

int SkyWorkFactor(const ValidRegion& region, int work_radius) {
  if (work_radius <= 0 || region.Area() == 0) return 1;
  double cx, cy, rad;
  detail::RegionDisc(region, &cx, &cy, &rad);
  return std::max(1, static_cast<int>(std::lround(rad / work_radius)));
}

void BoxDownsample(const uint8_t* src, int w, int h, size_t stride, int channels, int k, std::vector<uint8_t>* out) {
  const int sw = w / k, sh = h / k, rw = sw * channels, used = sw * k * channels;
  out->resize(static_cast<size_t>(sw) * sh * channels);
  std::vector<uint32_t> col(static_cast<size_t>(used));
  const uint32_t n = static_cast<uint32_t>(k) * k, half = n / 2;
  for (int ys = 0; ys < sh; ++ys) {
    // Vertical sums of the k rows (contiguous, vectorised), then horizontal sums of k columns.
    const uint8_t* r0 = src + static_cast<size_t>(ys) * k * stride;
    for (int i = 0; i < used; ++i) col[static_cast<size_t>(i)] = r0[i];
    for (int dy = 1; dy < k; ++dy) {
      const uint8_t* row = r0 + static_cast<size_t>(dy) * stride;
      for (int i = 0; i < used; ++i) col[static_cast<size_t>(i)] += row[i];
    }
    uint8_t* o = out->data() + static_cast<size_t>(ys) * rw;
    for (int xs = 0; xs < sw; ++xs)
      for (int c = 0; c < channels; ++c) {
        const uint32_t* p = col.data() + static_cast<size_t>(xs) * k * channels + c;
        uint32_t acc = 0;
        for (int dx = 0; dx < k; ++dx) acc += p[dx * channels];
        o[xs * channels + c] = static_cast<uint8_t>((acc + half) / n);
      }
  }
}

ValidRegion DownsampleRegion(const ValidRegion& region, int k) {
  ValidRegion r;
  r.width = region.width / k;
  r.height = region.height / k;
  r.rows.resize(static_cast<size_t>(std::max(r.height, 0)));
  for (int y = 0; y < r.height; ++y) {
    const RowSpan f = region.rows[static_cast<size_t>(std::min(region.height - 1, y * k + k / 2))];
    // Work pixel x is inside iff its block centre column x * k + k / 2 is in [f.begin, f.end).
    RowSpan s;
    s.begin = std::clamp((f.begin - k / 2 + k - 1) / k, 0, r.width);
    s.end = std::clamp((f.end - 1 - k / 2) / k + 1, 0, r.width);
    if (f.end <= f.begin || f.end - 1 - k / 2 < 0 || s.end < s.begin) s.end = s.begin;
    r.rows[static_cast<size_t>(y)] = s;
  }
  return r;
}

bool ComputeWorkFeatures(const ImageView& img, const ValidRegion& region, int work_radius, SkyWorkImage* out,
                         std::string* error, SkyClassifierScratch* scratch) {
  SkyClassifierScratch local;
  SkyClassifierScratch& S = scratch ? *scratch : local;
  std::string why;
  if (!img.IsValid(&why) || !region.Matches(img.width, img.height) || region.Area() == 0) {
    if (error) *error = why.empty() ? "region does not match the image or is empty" : why;
    return false;
  }
  const int k = SkyWorkFactor(region, work_radius);
  out->factor = k;
  const int ch = img.channels();
  const bool bgr = img.format == PixelFormat::kBgr8;
  std::vector<uint8_t>& small = bgr ? out->bgr : S.small;
  BoxDownsample(img.data, img.width, img.height, img.stride, ch, k, &small);
  const int sw = img.width / k, sh = img.height / k;
  out->width = sw;
  out->height = sh;
  out->region = k == 1 ? region : DownsampleRegion(region, k);
  out->bgr.resize(static_cast<size_t>(sw) * sh * 3);
  const size_t n = static_cast<size_t>(sw) * sh;
  if (bgr) {
  } else if (img.format == PixelFormat::kRgb8) {
    for (size_t i = 0; i < n; ++i) {
      out->bgr[3 * i] = small[3 * i + 2];
      out->bgr[3 * i + 1] = small[3 * i + 1];
      out->bgr[3 * i + 2] = small[3 * i];
    }
  } else {
    for (size_t i = 0; i < n; ++i) out->bgr[3 * i] = out->bgr[3 * i + 1] = out->bgr[3 * i + 2] = small[i];
  }
  if (sw == 0 || sh == 0 || out->region.Area() == 0) {
    if (error) *error = "valid region vanishes at work scale";
    return false;
  }
  const ImageView sv{sw, sh, PixelFormat::kBgr8, static_cast<size_t>(sw) * 3, out->bgr.data()};
  return ComputeSkyFeatures(sv, out->region, &out->features, error, &S);
}

bool SkyCoarseLogit(const ImageView& img, const ValidRegion& region, const SkyClassifierModel& m, SkyCoarse* c,
                    std::string* error, SkyClassifierScratch* scratch) {
  std::string why;
  if (!m.IsValid(&why)) {
    if (error) *error = "model: " + why;
    return false;
  }
  if (!ComputeWorkFeatures(img, region, m.work_radius, &c->work, error, scratch)) return false;
  SkyWorkImage& work = c->work;
  // 95th percentile of the grey level (B+G+R)/3 inside the work region: the fine features' scale.
  {
    Histogram256 hist{};
    uint64_t n = 0;
    for (int y = 0; y < work.height; ++y) {
      const RowSpan s = work.region.rows[static_cast<size_t>(y)];
      const uint8_t* p = work.bgr.data() + static_cast<size_t>(y) * work.width * 3;
      for (int x = s.begin; x < s.end; ++x, ++n) ++hist[(p[3 * x] + p[3 * x + 1] + p[3 * x + 2] + 1) / 3];
    }
    uint64_t acc = 0;
    c->p95 = 1.0f;
    for (int i = 0; i < 256; ++i) {
      acc += hist[static_cast<size_t>(i)];
      if (static_cast<double>(acc) >= 0.95 * static_cast<double>(n)) {
        c->p95 = static_cast<float>(std::max(1, i)) / 255.0f;
        break;
      }
    }
  }
  const bool last_is_stage1 = m.stage2.hidden == 0;
  const bool smooth = m.smooth_kernel > 1;
  if (last_is_stage1 && !smooth) {
    PredictRows(work.features, work.region, m.stage1, false, &c->logit);
    return true;
  }
  std::vector<float> prob;
  PredictMlp(work.features, work.region, m.stage1, &prob);
  if (!last_is_stage1) {
    AppendContextFeatures(work.features, work.region, prob, &work.features);
    if (!smooth) {
      PredictRows(work.features, work.region, m.stage2, false, &c->logit);
      return true;
    }
    PredictMlp(work.features, work.region, m.stage2, &prob);
  }
  cv::Mat p(work.height, work.width, CV_32F, prob.data());
  cv::blur(p, p, cv::Size(m.smooth_kernel, m.smooth_kernel));
  c->logit.assign(prob.size(), -kSkyLogitClamp);
  for (int y = 0; y < work.height; ++y) {
    const RowSpan s = work.region.rows[static_cast<size_t>(y)];
    for (int x = s.begin; x < s.end; ++x) {
      const size_t i = static_cast<size_t>(y) * work.width + x;
      const float q = std::clamp(prob[i], 1e-6f, 1.0f - 1e-6f);
      c->logit[i] = std::clamp(std::log(q / (1.0f - q)), -kSkyLogitClamp, kSkyLogitClamp);
    }
  }
  return true;
}

void VisitFineRows(const ImageView& img, const ValidRegion& region, const SkyCoarse& c, float band,
                   void (*fn)(const SkyFineRow&, void*), void* ctx) {
  const int W = img.width, H = img.height, w = c.work.width, h = c.work.height;
  // Bilinear taps with pixel centres aligned (work x = (x + 0.5) / k - 0.5), clamped at the borders.
  const double sc = 1.0 / c.work.factor;
  auto taps = [sc](int full, int small, std::vector<int>* i0, std::vector<float>* a) {
    i0->resize(static_cast<size_t>(full));
    a->resize(static_cast<size_t>(full));
    for (int x = 0; x < full; ++x) {
      double u = std::clamp((x + 0.5) * sc - 0.5, 0.0, static_cast<double>(small - 1));
      int k = std::min(static_cast<int>(u), std::max(0, small - 2));
      (*i0)[static_cast<size_t>(x)] = k;
      (*a)[static_cast<size_t>(x)] = small > 1 ? static_cast<float>(u - k) : 0.0f;
    }
  };
  std::vector<int> tx0, ty0;
  std::vector<float> ax, ay;
  taps(W, w, &tx0, &ax);
  taps(H, h, &ty0, &ay);
  const int dx1 = w > 1 ? 1 : 0;
  std::vector<float> coarse(static_cast<size_t>(W)), feats(static_cast<size_t>(kSkyFineFeatureCount) * W);
  std::vector<float> lv(static_cast<size_t>(w)), cv3(static_cast<size_t>(w) * 3);
  std::vector<int> cols(static_cast<size_t>(W));
  const int ch = img.channels();
  const int ob = img.format == PixelFormat::kRgb8 ? 2 : 0, og = ch == 3 ? 1 : 0,
            orr = img.format == PixelFormat::kBgr8 ? 2 : 0;
  const float inv255 = 1.0f / 255.0f, inv_p95 = 1.0f / c.p95;
  SkyFineRow row;
  for (int y = 0; y < H; ++y) {
    const RowSpan s = region.rows[static_cast<size_t>(y)];
    if (s.end <= s.begin) continue;
    const int y0 = ty0[static_cast<size_t>(y)], y1 = std::min(y0 + 1, h - 1);
    const float b = ay[static_cast<size_t>(y)];
    // Vertical interpolation once per work column, then horizontal per pixel.
    const int k_lo = tx0[static_cast<size_t>(s.begin)], k_hi = tx0[static_cast<size_t>(s.end - 1)] + dx1;
    const float* l0 = c.logit.data() + static_cast<size_t>(y0) * w;
    const float* l1 = c.logit.data() + static_cast<size_t>(y1) * w;
    for (int k = k_lo; k <= k_hi; ++k) lv[static_cast<size_t>(k)] = l0[k] + b * (l1[k] - l0[k]);
    const int nx = s.end - s.begin;
    int n = 0;
    for (int x = s.begin; x < s.end; ++x) {
      const int k = tx0[static_cast<size_t>(x)];
      const float a = ax[static_cast<size_t>(x)];
      const float v = lv[static_cast<size_t>(k)] + a * (lv[static_cast<size_t>(k + dx1)] - lv[static_cast<size_t>(k)]);
      coarse[static_cast<size_t>(x - s.begin)] = v;
      cols[static_cast<size_t>(n)] = x;
      n += std::abs(v) < band ? 1 : 0;
    }
    if (n > 0) {
      const uint8_t* px = img.row(y);
      const uint8_t* c0 = c.work.bgr.data() + static_cast<size_t>(y0) * w * 3;
      const uint8_t* c1 = c.work.bgr.data() + static_cast<size_t>(y1) * w * 3;
      for (int i = 3 * k_lo; i < 3 * (k_hi + 1); ++i)
        cv3[static_cast<size_t>(i)] = (c0[i] + b * (c1[i] - c0[i])) * inv255;
      float* f = feats.data();
      for (int i = 0; i < n; ++i) {
        const int x = cols[static_cast<size_t>(i)];
        const uint8_t* p = px + static_cast<size_t>(x) * ch;
        const float pb = p[ob] * inv255, pg = p[og] * inv255, pr = p[orr] * inv255;
        const int k = tx0[static_cast<size_t>(x)];
        const float a = ax[static_cast<size_t>(x)];
        const float* q0 = cv3.data() + 3 * static_cast<size_t>(k);
        const float* q1 = cv3.data() + 3 * static_cast<size_t>(k + dx1);
        f[0 * n + i] = coarse[static_cast<size_t>(x - s.begin)];
        f[1 * n + i] = pb * inv_p95;
        f[2 * n + i] = pg * inv_p95;
        f[3 * n + i] = pr * inv_p95;
        f[4 * n + i] = (pb - (q0[0] + a * (q1[0] - q0[0]))) * inv_p95;
        f[5 * n + i] = (pg - (q0[1] + a * (q1[1] - q0[1]))) * inv_p95;
        f[6 * n + i] = (pr - (q0[2] + a * (q1[2] - q0[2]))) * inv_p95;
        f[7 * n + i] = pb - pr;
      }
    }
    row.y = y;
    row.x0 = s.begin;
    row.x1 = s.begin + nx;
    row.coarse = coarse.data();
    row.n = n;
    row.cols = cols.data();
    row.feats = feats.data();
    fn(row, ctx);
  }
}

namespace {

// Final per-row score: the coarse logit, replaced by the fine perceptron's inside the band.
template <typename Sink>
bool ScoreRows(const ImageView& img, const ValidRegion& region, const SkyClassifierModel& m, std::string* error,
               SkyClassifierWorkspace* ws_in, Sink&& sink) {
  SkyClassifierWorkspace local;
  SkyClassifierWorkspace& ws = ws_in ? *ws_in : local;
  if (!SkyCoarseLogit(img, region, m, &ws.coarse, error, ws.scratch.get())) return false;
  struct Ctx {
    const SkyClassifierModel* m;
    Sink* sink;
    SkyClassifierWorkspace* ws;
  } ctx{&m, &sink, &ws};
  ws.score.resize(static_cast<size_t>(img.width));
  const bool fine = m.fine.hidden != 0;
  VisitFineRows(img, region, ws.coarse, fine ? m.fine_band : 0.0f,
                [](const SkyFineRow& r, void* p) {
                  Ctx& x = *static_cast<Ctx*>(p);
                  SkyClassifierWorkspace& w = *x.ws;
                  const int nx = r.x1 - r.x0;
                  std::copy(r.coarse, r.coarse + nx, w.score.begin());
                  if (r.n > 0) {
                    w.out.resize(static_cast<size_t>(r.n));
                    MlpLogits(x.m->fine, r.feats, r.n, w.out.data());  // standardises r.feats in place
                    for (int i = 0; i < r.n; ++i)
                      w.score[static_cast<size_t>(r.cols[i] - r.x0)] =
                          std::clamp(w.out[static_cast<size_t>(i)], -kSkyLogitClamp, kSkyLogitClamp);
                  }
                  (*x.sink)(r.y, r.x0, r.x1, w.score.data());
                },
                &ctx);
  return true;
}

}  // namespace

bool SkyScore(const ImageView& img, const ValidRegion& region, const SkyClassifierModel& m, std::vector<float>* score,
              std::string* error) {
  score->assign(static_cast<size_t>(std::max(0, img.width)) * std::max(0, img.height), -kSkyLogitClamp);
  return ScoreRows(img, region, m, error, nullptr, [&](int y, int x0, int x1, const float* v) {
    std::copy(v, v + (x1 - x0), score->data() + static_cast<size_t>(y) * img.width + x0);
  });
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
                 std::string* error, SkyClassifierWorkspace* ws) {
  const float t = std::clamp(m.threshold, 1e-6f, 1.0f - 1e-6f);
  const float tl = std::log(t / (1.0f - t));
  std::string why;
  if (!img.IsValid(&why) || !region.Matches(img.width, img.height)) {
    if (error) *error = why.empty() ? "region does not match the image" : why;
    return false;
  }
  // Only the region is written below: clear the rest (a reused mask keeps its buffer).
  if (out->width != img.width || out->height != img.height) out->Reset(img.width, img.height);
  for (int y = 0; y < img.height; ++y) {
    const RowSpan s = region.rows[static_cast<size_t>(y)];
    uint8_t* o = out->row(y);
    std::fill(o, o + s.begin, uint8_t{0});
    std::fill(o + s.end, o + img.width, uint8_t{0});
  }
  if (!ScoreRows(img, region, m, error, ws, [&](int y, int x0, int x1, const float* v) {
        uint8_t* o = out->row(y);
        for (int x = x0; x < x1; ++x) o[x] = v[x - x0] >= tl ? 255 : 0;
      }))
    return false;
  RemoveSmallSkyComponents(out, region, m.min_component);
  return true;
}

}  // namespace skygvins::sky
