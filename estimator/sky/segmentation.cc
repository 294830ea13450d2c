#include "estimator/sky/segmentation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "estimator/sky/methods.h"
#include "estimator/sky/sky_classifier.h"

namespace skygvins::sky {
namespace {

struct MethodName {
  SegmentationMethod m;
  const char* name;
};
constexpr MethodName kMethods[] = {
    {SegmentationMethod::kOtsu, "otsu"},       {SegmentationMethod::kOtsuRegion, "otsu-region"},
    {SegmentationMethod::kLocal, "local"},     {SegmentationMethod::kGrabCut, "grabcut"},
    {SegmentationMethod::kSvm, "svm"},         {SegmentationMethod::kKmeans, "kmeans"},
    {SegmentationMethod::kSkyClassifier, "skyclf"},
};

std::string Fmt(const char* fmt, double a, double b) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), fmt, a, b);
  return buf;
}

// Sparse, fixed sample of the raw bytes: ~1 in 97 bytes over every 7th row. A live camera's noise
// changes these between frames; a frozen driver buffer repeats them exactly.
void FrameSignature(const ImageView& img, std::vector<uint8_t>* sig) {
  sig->clear();
  const size_t row_bytes = static_cast<size_t>(img.width) * img.channels();
  for (int y = 0; y < img.height; y += 7) {
    const uint8_t* r = img.row(y);
    for (size_t x = static_cast<size_t>(y) % 97; x < row_bytes; x += 97) sig->push_back(r[x]);
  }
}

}  // namespace

const char* SegmentationMethodName(SegmentationMethod m) {
  for (const auto& e : kMethods)
    if (e.m == m) return e.name;
  return "?";
}

std::optional<SegmentationMethod> ParseSegmentationMethod(std::string_view name) {
  if (name == "best") return kBestSegmentationMethod;
  for (const auto& e : kMethods)
    if (name == e.name) return e.m;
  return std::nullopt;
}

std::vector<SegmentationMethod> AllSegmentationMethods() {
  std::vector<SegmentationMethod> v;
  for (const auto& e : kMethods) v.push_back(e.m);
  return v;
}

const char* MaskStatusName(MaskStatus s) {
  switch (s) {
    case MaskStatus::kOk: return "OK";
    case MaskStatus::kBadInput: return "BAD_INPUT";
    case MaskStatus::kBlack: return "BLACK";
    case MaskStatus::kSaturated: return "SATURATED";
    case MaskStatus::kFrozen: return "FROZEN";
    case MaskStatus::kUniform: return "UNIFORM";
    case MaskStatus::kImplausibleSkyFraction: return "IMPLAUSIBLE_SKY_FRACTION";
  }
  return "BAD_INPUT";
}

bool DegeneracyOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(black_max_mean >= 0.0 && black_max_mean < 255.0)) return fail("black_max_mean must be in [0, 255)");
  if (!(saturated_min_fraction > 0.0 && saturated_min_fraction <= 1.0))
    return fail("saturated_min_fraction must be in (0, 1]");
  if (!(uniform_min_between_var >= 0.0 && std::isfinite(uniform_min_between_var)))
    return fail("uniform_min_between_var must be finite and >= 0");
  if (!(min_sky_fraction >= 0.0 && max_sky_fraction <= 1.0 && min_sky_fraction < max_sky_fraction))
    return fail("need 0 <= min_sky_fraction < max_sky_fraction <= 1");
  if (frozen_min_repeats < 1) return fail("frozen_min_repeats must be >= 1");
  return true;
}

bool SegmentationOptions::IsValid(std::string* why) const {
  if (!paper.IsValid(why) || !degeneracy.IsValid(why)) return false;
  if (local.block_size < 3 || local.block_size % 2 == 0 || !std::isfinite(local.offset)) {
    if (why) *why = "local.block_size must be odd and >= 3, local.offset finite";
    return false;
  }
  if (work_max_side < 32 || work_max_side > 4096) {
    if (why) *why = "work_max_side must be in [32, 4096]";
    return false;
  }
  return true;
}

void Segment(const ImageView& img, const ValidRegion& region, const SegmentationOptions& opt, FrameHistory* history,
             SegmentationWorkspace* ws_in, SegmentationResult* out) {
  SegmentationWorkspace local_ws;
  SegmentationWorkspace* ws = ws_in ? ws_in : &local_ws;
  out->method = opt.method;
  out->reason.clear();
  out->sky_fraction = out->mean_grey = out->saturated_fraction = 0.0;
  out->threshold = -1;
  out->region_otsu = OtsuResult{};
  auto bad = [&](MaskStatus s, std::string reason) {
    out->status = s;
    out->reason = std::move(reason);
  };
  std::string why;
  if (!img.IsValid(&why)) return bad(MaskStatus::kBadInput, "image: " + why);
  if (!opt.IsValid(&why)) return bad(MaskStatus::kBadInput, "options: " + why);
  if (!region.Matches(img.width, img.height))
    return bad(MaskStatus::kBadInput, "valid region " + std::to_string(region.width) + "x" +
                                          std::to_string(region.height) + " does not match image " +
                                          std::to_string(img.width) + "x" + std::to_string(img.height));
  const size_t area = region.Area();
  if (area == 0) return bad(MaskStatus::kBadInput, "valid region is empty");

  // Frozen-frame state: compare with the previous frame, then remember this one.
  bool frozen = false;
  if (history) {
    std::vector<uint8_t>& sig = ws->signature;
    FrameSignature(img, &sig);
    const bool same = history->has_previous && history->width == img.width && history->height == img.height &&
                      history->signature == sig;
    history->repeats = same ? history->repeats + 1 : 0;
    history->signature.swap(sig);
    history->width = img.width;
    history->height = img.height;
    history->has_previous = true;
    frozen = history->repeats >= opt.degeneracy.frozen_min_repeats;
  }

  // Grey statistics (and the paper's mask) from one fused pass.
  PaperPipelineOptions po = opt.paper;
  po.histogram_in_region = opt.method == SegmentationMethod::kOtsuRegion;
  PaperPipelineResult pr;
  RunPaperPipeline(img, region, po, &ws->paper, &out->sky, &pr, &why);
  uint64_t n = 0, sum = 0, sat = 0;
  for (int i = 0; i < 256; ++i) {
    n += pr.hist_region[i];
    sum += static_cast<uint64_t>(i) * pr.hist_region[i];
    if (i >= 250) sat += pr.hist_region[i];
  }
  out->mean_grey = static_cast<double>(sum) / static_cast<double>(n);
  out->saturated_fraction = static_cast<double>(sat) / static_cast<double>(n);
  out->region_otsu = OtsuThreshold(pr.hist_region);
  const DegeneracyOptions& d = opt.degeneracy;
  if (out->mean_grey < d.black_max_mean)
    return bad(MaskStatus::kBlack, Fmt("black image: mean grey %.1f < %.1f", out->mean_grey, d.black_max_mean));
  if (out->saturated_fraction > d.saturated_min_fraction)
    return bad(MaskStatus::kSaturated, Fmt("saturated image: %.0f%% of pixels >= 250 (limit %.0f%%)",
                                           100.0 * out->saturated_fraction, 100.0 * d.saturated_min_fraction));
  if (frozen)
    return bad(MaskStatus::kFrozen, "frozen image: identical to the previous " + std::to_string(history->repeats) +
                                        " frame(s)");
  if (out->region_otsu.between_class_variance < d.uniform_min_between_var)
    return bad(MaskStatus::kUniform, Fmt("uniform image: Otsu between-class variance %.1f < %.1f",
                                         out->region_otsu.between_class_variance, d.uniform_min_between_var));

  switch (opt.method) {
    case SegmentationMethod::kOtsu:
    case SegmentationMethod::kOtsuRegion:
      out->threshold = pr.otsu.threshold;
      break;
    case SegmentationMethod::kLocal:
      detail::SegmentLocal(img, region, ws->paper.blurred.data(), opt.local, &out->sky);
      break;
    case SegmentationMethod::kGrabCut:
      detail::SegmentGrabCut(img, region, opt.work_max_side, &out->sky);
      break;
    case SegmentationMethod::kSvm:
      detail::SegmentSvm(img, region, opt.work_max_side, &out->sky);
      break;
    case SegmentationMethod::kKmeans:
      detail::SegmentKmeans(img, region, opt.work_max_side, &out->sky);
      break;
    case SegmentationMethod::kSkyClassifier:
      if (!ClassifySky(img, region, DefaultSkyClassifier(), &out->sky, &why, &ws->skyclf))
        return bad(MaskStatus::kBadInput, "skyclf: " + why);
      break;
  }
  size_t sky = 0;
  if (out->threshold >= 0) {  // Otsu: the sky pixels are the region histogram above the threshold
    for (int i = out->threshold + 1; i < 256; ++i) sky += pr.hist_region[i];
  } else {
    for (int y = 0; y < img.height; ++y) {
      const RowSpan s = region.rows[static_cast<size_t>(y)];
      const uint8_t* m = out->sky.row(y);
      for (int x = s.begin; x < s.end; ++x) sky += m[x] != 0;
    }
  }
  out->sky_fraction = static_cast<double>(sky) / static_cast<double>(area);
  if (out->sky_fraction < d.min_sky_fraction || out->sky_fraction > d.max_sky_fraction)
    return bad(MaskStatus::kImplausibleSkyFraction,
               Fmt("implausible sky fraction %.3f", out->sky_fraction, 0.0) +
                   Fmt(" (plausible %.2f..%.2f)", d.min_sky_fraction, d.max_sky_fraction));
  out->status = MaskStatus::kOk;
}

double SkyIou(const Mask& pred, const Mask& truth, const ValidRegion& region) {
  if (pred.width != truth.width || pred.height != truth.height || !region.Matches(pred.width, pred.height)) return -1.0;
  size_t inter = 0, uni = 0;
  for (int y = 0; y < pred.height; ++y) {
    const RowSpan s = region.rows[static_cast<size_t>(y)];
    const uint8_t* p = pred.row(y);
    const uint8_t* t = truth.row(y);
    for (int x = s.begin; x < s.end; ++x) {
      const bool a = p[x] != 0, b = t[x] != 0;
      inter += a && b;
      uni += a || b;
    }
  }
  return uni == 0 ? 1.0 : static_cast<double>(inter) / static_cast<double>(uni);
}

}  // namespace skygvins::sky
