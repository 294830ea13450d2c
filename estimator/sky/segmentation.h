#pragma once
// Sky segmentation of an up-looking fisheye image, with degenerate-image detection.
// Methods (names accepted by ParseSegmentationMethod / `skygvins segment --method`):
//   otsu         the paper: grey, 5x5 mean blur, Otsu over the whole frame, sky = bright, in region
//   otsu-region  the same, but only pixels inside the lens' valid region vote in the histogram
//   local        adaptive (local mean) threshold, the paper's Table 2 "Local"
//   grabcut      GrabCut seeded from fixed regions (centre disc = sky, rim ring = not sky), as the paper
//   svm          SVM on colour, trained per image on the same fixed seed regions, as the paper
//   kmeans       k-means (k = 2) on colour; the brighter cluster is sky
//   skyclf       ours: a coarse-to-fine cascade of small per-pixel perceptrons (colour/texture features
//                at 1/4 scale with auto-context, then a full-resolution stage where the coarse map is
//                uncertain; trained offline on ../shared/data/sky_fisheye_masks, parameters in
//                estimator/sky/trained/, see sky_classifier.h); alias "best"
// The core has no globals: frozen-frame detection keeps its state in a caller-owned FrameHistory.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "estimator/sky/image.h"
#include "estimator/sky/otsu.h"
#include "estimator/sky/sky_classifier.h"
#include "estimator/sky/valid_region.h"

namespace skygvins::sky {

enum class SegmentationMethod : uint8_t { kOtsu, kOtsuRegion, kLocal, kGrabCut, kSvm, kKmeans, kSkyClassifier };

const char* SegmentationMethodName(SegmentationMethod m);
// Accepts the names above and "best" (= skyclf). nullopt for anything else.
std::optional<SegmentationMethod> ParseSegmentationMethod(std::string_view name);
std::vector<SegmentationMethod> AllSegmentationMethods();  // in Table 2 order, ours last
inline constexpr SegmentationMethod kBestSegmentationMethod = SegmentationMethod::kSkyClassifier;

// Machine-readable state of a mask. Anything but kOk means: do not trust the mask.
enum class MaskStatus : uint8_t { kOk, kBadInput, kBlack, kSaturated, kFrozen, kUniform, kImplausibleSkyFraction };
const char* MaskStatusName(MaskStatus s);  // "OK", "BAD_INPUT", "BLACK", "SATURATED", "FROZEN", "UNIFORM", ...

struct DegeneracyOptions {
  double black_max_mean = 15.0;          // mean blurred grey in the region below this: BLACK
  double saturated_min_fraction = 0.80;  // fraction of region pixels >= 250 above this: SATURATED
  double uniform_min_between_var = 50.0; // Otsu sigma_b^2 (grey levels^2) in the region below: UNIFORM
  double min_sky_fraction = 0.01;        // sky fraction of the region outside [min, max]: IMPLAUSIBLE
  double max_sky_fraction = 0.97;        //   (a 190 deg lens always sees some horizon clutter)
  int frozen_min_repeats = 1;            // identical consecutive frames (after the first) for FROZEN
  bool IsValid(std::string* why = nullptr) const;
};

struct LocalThresholdOptions {
  int block_size = 101;  // odd neighbourhood size of the local mean (about R / 4.6 on 926 px images)
  double offset = 5.0;   // sky if blurred grey > local mean - offset (cv::adaptiveThreshold's C)
};

struct SegmentationOptions {
  SegmentationMethod method = SegmentationMethod::kOtsu;
  PaperPipelineOptions paper;
  DegeneracyOptions degeneracy;
  LocalThresholdOptions local;
  int work_max_side = 320;  // grabcut / svm / kmeans run on an image downscaled to this side
  bool IsValid(std::string* why = nullptr) const;
};

// Caller-owned state for frozen-frame detection, one per camera stream.
struct FrameHistory {
  int width = 0, height = 0;
  std::vector<uint8_t> signature;  // sparse sample of the previous frame's raw bytes
  int repeats = 0;                 // consecutive frames identical to their predecessor
  bool has_previous = false;
};

struct SegmentationResult {
  Mask sky;  // 255 = sky (inside the region), 0 otherwise; meaningful only when status == kOk
  MaskStatus status = MaskStatus::kBadInput;
  std::string reason;  // human-readable, with the measured values; empty when kOk
  SegmentationMethod method = SegmentationMethod::kOtsu;
  double sky_fraction = 0.0;       // of the valid region
  double mean_grey = 0.0;          // blurred grey inside the region
  double saturated_fraction = 0.0; // region pixels >= 250
  OtsuResult region_otsu;          // Otsu of the region's blurred grey (used by the UNIFORM test)
  int threshold = -1;              // otsu / otsu-region: the grey threshold used
  bool ok() const { return status == MaskStatus::kOk; }
};

// Scratch buffers, reusable across frames (optional: pass nullptr to use temporary ones).
struct SegmentationWorkspace {
  PaperPipelineWorkspace paper;
  SkyClassifierWorkspace skyclf;
  std::vector<uint8_t> signature;
};

// Segments img inside region. history may be nullptr (no frozen-frame test); it is updated with
// this frame. *out is overwritten (its buffers are reused). Never throws on bad input: the status
// says what was wrong.
void Segment(const ImageView& img, const ValidRegion& region, const SegmentationOptions& opt,
             FrameHistory* history, SegmentationWorkspace* ws, SegmentationResult* out);

// Intersection over union of the sky (non-zero) pixels of pred and truth, inside region.
// Returns 1 when both are empty, -1 on a size mismatch.
double SkyIou(const Mask& pred, const Mask& truth, const ValidRegion& region);

}  // namespace skygvins::sky
