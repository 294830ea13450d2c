#pragma once
// The paper's segmentation (Sky-GVINS §3.4.2): colour -> grey, mean (box) blur, Otsu's global
// threshold (Algorithm 1, eqs. 17-22), sky = bright side, restricted to the lens' valid region.
// Own implementation, fused into one pass over the image. The blur and the threshold are
// bit-identical to cv::blur and cv::threshold(THRESH_OTSU) on the same grey image; the grey is
// BT.601 in 14-bit fixed point (OpenCV's documented formula; cv::cvtColor's SIMD kernels round
// about 0.4 % of the colours one level differently). All tested.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "estimator/sky/image.h"
#include "estimator/sky/valid_region.h"

namespace skygvins::sky {

using Histogram256 = std::array<uint32_t, 256>;

struct OtsuResult {
  int threshold = 0;                   // bright (sky) class is value > threshold (eq. 17)
  double between_class_variance = 0.0; // sigma_b^2 at the threshold (eq. 22), grey levels^2
  double mean = 0.0;                   // mu_T
  uint64_t count = 0;                  // pixels in the histogram
  bool valid = false;                  // false when fewer than two grey levels are present
};

// Otsu's threshold of a 256-bin histogram: the t maximising sigma_b^2(t) = w0 w1 (mu0 - mu1)^2,
// class 0 = levels <= t (first maximum wins, as OpenCV's THRESH_OTSU).
OtsuResult OtsuThreshold(const Histogram256& hist);

struct PaperPipelineOptions {
  int blur_kernel = 5;  // odd box size, 1..15 (1 = no blur). The paper does not publish its size.
  // false: histogram over the whole frame, as the paper and cv::threshold(THRESH_OTSU) do;
  // true: only pixels inside the valid region vote (method "otsu-region").
  bool histogram_in_region = false;
  bool IsValid(std::string* why = nullptr) const;
};

// Caller-owned scratch buffers, reused across frames so the hot path does not allocate.
struct PaperPipelineWorkspace {
  std::vector<uint8_t> blurred;  // width * height
  std::vector<uint8_t> grey_ring;
  std::vector<uint16_t> colsum;
};

struct PaperPipelineResult {
  OtsuResult otsu;
  Histogram256 hist_region{};   // blurred grey inside the valid region
  Histogram256 hist_outside{};  // blurred grey outside it
};

// Fused grey conversion (ITU-R BT.601 weights in OpenCV's 14-bit fixed point) and k x k box blur
// (reflect-101 borders, rounded mean) into `out` (width * height bytes), plus the two histograms.
// img must be valid (ImageView::IsValid) and region must match its size.
void GreyBoxBlur(const ImageView& img, const ValidRegion& region, int kernel, PaperPipelineWorkspace* ws,
                 uint8_t* out, Histogram256* hist_region, Histogram256* hist_outside);

// The whole paper pipeline. sky: 255 where blurred grey > threshold inside the region, else 0.
// Returns false with *error set on bad input (invalid image, region size mismatch, bad options).
bool RunPaperPipeline(const ImageView& img, const ValidRegion& region, const PaperPipelineOptions& opt,
                      PaperPipelineWorkspace* ws, Mask* sky, PaperPipelineResult* out, std::string* error);

}  // namespace skygvins::sky
