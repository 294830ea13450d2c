#pragma once
// "skyclf": our sky segmentation. A small per-pixel classifier (one-hidden-layer perceptron) over
// colour and texture features that are normalised per image (so exposure changes move the
// features little): colour, blue-ness, saturation, brightness relative to the image, local grey
// variation at two scales, gradient energy, and the distance from the lens centre. Trained offline
// by tools/sky_train on ../shared/data/sky_fisheye_masks with leave-one-image-out validation;
// the parameters are estimator/sky/trained/skyclf.txt, compiled in as the default model.
#include <iosfwd>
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

bool ComputeSkyFeatures(const ImageView& img, const ValidRegion& region, SkyFeatureImage* out, std::string* error);

struct SkyClassifierModel {
  int hidden = 0;
  std::vector<float> mean, inv_std;  // per-feature standardisation
  std::vector<float> w1;             // hidden x features, row-major
  std::vector<float> b1;             // hidden
  std::vector<float> w2;             // hidden
  float b2 = 0.0f;
  float threshold = 0.5f;            // sky if P(sky) >= threshold
  int smooth_kernel = 1;             // odd box size applied to P(sky) before thresholding
  bool IsValid(std::string* why = nullptr) const;
};

// Text format (see estimator/sky/trained/skyclf.txt). Errors name the line: "<source>:12: ...".
bool ParseSkyClassifier(std::istream& in, SkyClassifierModel* out, std::string* error,
                        const std::string& source = "<skyclf model>");
void WriteSkyClassifier(const SkyClassifierModel& m, std::ostream& out, const std::string& comment = "");

// The trained model shipped in the repo (parsed once from the compiled-in text; immutable).
const SkyClassifierModel& DefaultSkyClassifier();

// P(sky) per pixel (0 outside the region), before smoothing.
void PredictSkyProbability(const SkyFeatureImage& f, const ValidRegion& region, const SkyClassifierModel& m,
                           std::vector<float>* prob);

// Features -> probability -> smoothing -> threshold, into *out (255 = sky inside region).
bool ClassifySky(const ImageView& img, const ValidRegion& region, const SkyClassifierModel& m, Mask* out,
                 std::string* error);

}  // namespace skygvins::sky
