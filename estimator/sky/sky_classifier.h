#pragma once
// "skyclf": our sky segmentation, a coarse-to-fine cascade of small per-pixel perceptrons.
//  1. Coarse, at a reduced "work" scale (the lens circle resampled to work_radius px): stage 1 on
//     colour and texture features normalised per image (colour, blue-ness, saturation, brightness
//     relative to the image, local grey variation at three scales, gradient energy, distance from
//     the lens centre); stage 2 (auto-context) adds stage 1's P(sky) and its local means.
//  2. Fine, at full resolution, only where the coarse logit is uncertain (|logit| < fine_band:
//     tree crowns, silhouettes): a third perceptron on the bilinearly upsampled coarse logit and
//     the pixel's own colour and its difference from the local (work-scale) colour. Thin gaps in
//     foliage and sharp roof lines come back without paying full-resolution features everywhere.
// Trained offline by tools/sky_train on ../shared/data/sky_fisheye_masks with leave-one-image-out
// validation; the parameters are estimator/sky/trained/skyclf.txt, compiled in as the default model.
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "estimator/sky/image.h"
#include "estimator/sky/valid_region.h"

namespace skygvins::sky {

inline constexpr int kSkyFeatureCount = 20;
const char* SkyFeatureName(int i);  // names written in the model file (checked on load)

// Feature planes, plane-major: planes[f * width * height + y * width + x]. Pixels outside the
// region are zero.
struct SkyFeatureImage {
  int width = 0, height = 0;
  std::vector<float> planes;
  const float* plane(int f) const { return planes.data() + static_cast<size_t>(f) * width * height; }
};

// Reusable OpenCV buffers of the feature computation (opaque; defined in sky_classifier.cc).
struct SkyClassifierScratch;

bool ComputeSkyFeatures(const ImageView& img, const ValidRegion& region, SkyFeatureImage* out, std::string* error,
                        SkyClassifierScratch* scratch = nullptr);

// One-hidden-layer ReLU perceptron with a logistic output, inputs standardised.
struct SkyMlp {
  int inputs = 0;
  int hidden = 0;                    // 0: absent
  std::vector<float> mean, inv_std;  // per input
  std::vector<float> w1;             // hidden x inputs, row-major
  std::vector<float> b1;             // hidden
  std::vector<float> w2;             // hidden
  float b2 = 0.0f;
  bool IsValid(int expected_inputs, std::string* why = nullptr) const;
};

// Stage 2 (auto-context) sees the pixel features plus stage 1's P(sky) and its local means at
// three scales, so it can overrule isolated sky-coloured patches inside facades and trees.
inline constexpr int kSkyContextFeatureCount = 4;
inline constexpr int kSkyStage2FeatureCount = kSkyFeatureCount + kSkyContextFeatureCount;

// Full-resolution refinement inputs: coarse logit (bilinear), colour / p95 brightness (b, g, r),
// colour minus the bilinear work-scale colour (b, g, r, / p95), blue minus red.
inline constexpr int kSkyFineFeatureCount = 8;
const char* SkyFineFeatureName(int i);

struct SkyClassifierModel {
  SkyMlp stage1;        // kSkyFeatureCount inputs
  SkyMlp stage2;        // kSkyStage2FeatureCount inputs; optional (hidden == 0)
  SkyMlp fine;          // kSkyFineFeatureCount inputs; optional (hidden == 0)
  float fine_band = 4.0f;  // refine full-resolution pixels whose coarse logit is inside (-band, band)
  float threshold = 0.5f;  // sky if P(sky) >= threshold
  int smooth_kernel = 1;   // odd box size applied to P(sky) (at work scale) before thresholding
  int work_radius = 0;     // classify at a scale where the lens circle has this radius
                           // (px; 0 = full resolution), then upsample P(sky) bilinearly
  float min_component = 0.0f;  // drop sky components smaller than this share of the region
                               // (sky-coloured window reflections in facades); 0 = keep all
  bool IsValid(std::string* why = nullptr) const;
};

// Text format (see estimator/sky/trained/skyclf.txt). Errors name the line: "<source>:12: ...".
bool ParseSkyClassifier(std::istream& in, SkyClassifierModel* out, std::string* error,
                        const std::string& source = "<skyclf model>");
void WriteSkyClassifier(const SkyClassifierModel& m, std::ostream& out, const std::string& comment = "");

// The trained model shipped in the repo (parsed once from the compiled-in text; immutable).
const SkyClassifierModel& DefaultSkyClassifier();

// The work scale: an integer factor k = max(1, round(radius / work_radius)) (1 when work_radius is
// 0), so a work pixel is the mean of a k x k block (work size floor(W / k) x floor(H / k)) and full
// pixel x maps to work coordinate (x + 0.5) / k - 0.5. An integer factor keeps resampling exact and
// cheap (OpenCV's INTER_AREA at non-integer ratios cost more than the whole classifier).
int SkyWorkFactor(const ValidRegion& region, int work_radius);

// k x k block means of an 8-bit image with `channels` interleaved channels (floor(w/k) x floor(h/k)),
// rounded to nearest; the work image of the classifier and of the trainer's labels.
void BoxDownsample(const uint8_t* src, int w, int h, size_t stride, int channels, int k, std::vector<uint8_t>* out);

// The work-scale region: a work pixel is inside iff its block centre is inside the full region.
ValidRegion DownsampleRegion(const ValidRegion& region, int k);

// The image and region at the work scale, and its features. The trainer samples these.
struct SkyWorkImage {
  std::vector<uint8_t> bgr;  // packed BGR, width * 3 bytes per row
  int width = 0, height = 0;
  int factor = 1;            // full pixels per work pixel along each axis
  ValidRegion region;
  SkyFeatureImage features;
};
bool ComputeWorkFeatures(const ImageView& img, const ValidRegion& region, int work_radius, SkyWorkImage* out,
                         std::string* error, SkyClassifierScratch* scratch = nullptr);

// P(sky) of one perceptron per pixel (0 outside the region); f has mlp.inputs planes.
void PredictMlp(const SkyFeatureImage& f, const ValidRegion& region, const SkyMlp& mlp, std::vector<float>* prob);

// Stage-2 input planes: f's planes followed by the context of the stage-1 map p1.
void AppendContextFeatures(const SkyFeatureImage& f, const ValidRegion& region, const std::vector<float>& p1,
                           SkyFeatureImage* out);

// The coarse stages at work scale: work image, features and the logit of P(sky) (after the
// optional smoothing; clamped to +-kSkyLogitClamp, -kSkyLogitClamp outside the work region), and
// the image's 95th-percentile grey level (0..1) used to normalise the fine features.
inline constexpr float kSkyLogitClamp = 9.0f;
struct SkyCoarse {
  SkyWorkImage work;
  std::vector<float> logit;  // work.width * work.height
  float p95 = 1.0f;
};
bool SkyCoarseLogit(const ImageView& img, const ValidRegion& region, const SkyClassifierModel& m, SkyCoarse* out,
                    std::string* error, SkyClassifierScratch* scratch = nullptr);

// Everything one classification needs, reusable across frames (a frame then allocates nothing
// once the sizes are stable). Not shared between threads.
struct SkyClassifierWorkspace {
  SkyClassifierWorkspace();
  ~SkyClassifierWorkspace();
  SkyClassifierWorkspace(SkyClassifierWorkspace&&) noexcept;
  SkyClassifierWorkspace& operator=(SkyClassifierWorkspace&&) noexcept;
  std::unique_ptr<SkyClassifierScratch> scratch;
  SkyCoarse coarse;
  std::vector<float> out, score;
};

// Visits the region's full-resolution pixels row by row. For each row y the callback gets the
// column span [x0, x1) and the coarse logit upsampled bilinearly (cv::resize INTER_LINEAR
// convention) in coarse[0 .. x1-x0), plus the list of columns whose |coarse| < band with their
// fine features (plane-major, feats[k * n + i], n = number of such columns).
struct SkyFineRow {
  int y = 0, x0 = 0, x1 = 0;
  const float* coarse = nullptr;
  int n = 0;
  const int* cols = nullptr;
  float* feats = nullptr;  // kSkyFineFeatureCount x n; the callback may overwrite them
};
void VisitFineRows(const ImageView& img, const ValidRegion& region, const SkyCoarse& c, float band,
                   void (*fn)(const SkyFineRow&, void*), void* ctx);

// Logits of one perceptron on n inputs stored plane-major (z[k * n + i]); z is overwritten.
void MlpLogits(const SkyMlp& m, float* z, int n, float* out);

// Final sky score (logit of P(sky)) at full resolution, row-major width * height,
// -kSkyLogitClamp outside the region: coarse cascade, upsampling, fine refinement in the band.
bool SkyScore(const ImageView& img, const ValidRegion& region, const SkyClassifierModel& m, std::vector<float>* score,
              std::string* error);

// Clears 8-connected sky components of *mask smaller than min_fraction * region.Area().
void RemoveSmallSkyComponents(Mask* mask, const ValidRegion& region, double min_fraction);

// SkyScore -> threshold -> RemoveSmallSkyComponents, into *out (255 = sky inside region).
bool ClassifySky(const ImageView& img, const ValidRegion& region, const SkyClassifierModel& m, Mask* out,
                 std::string* error, SkyClassifierWorkspace* ws = nullptr);

}  // namespace skygvins::sky
