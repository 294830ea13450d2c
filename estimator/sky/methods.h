#pragma once
// Internal: the OpenCV-based comparison methods of Table 2 and our classifier (not a public header).
#include "estimator/sky/image.h"
#include "estimator/sky/segmentation.h"
#include "estimator/sky/valid_region.h"

namespace skygvins::sky::detail {

// Each writes 255 = sky inside region, 0 elsewhere, into *out (resized to the image).
// img is valid and region matches it. grey_blur is the paper pipeline's blurred grey (w*h).
void SegmentLocal(const ImageView& img, const ValidRegion& region, const uint8_t* grey_blur,
                  const LocalThresholdOptions& opt, Mask* out);
void SegmentGrabCut(const ImageView& img, const ValidRegion& region, int work_max_side, Mask* out);
void SegmentSvm(const ImageView& img, const ValidRegion& region, int work_max_side, Mask* out);
void SegmentKmeans(const ImageView& img, const ValidRegion& region, int work_max_side, Mask* out);

// Centre and radius of the region (centroid, sqrt(area / pi)): the fixed seed geometry.
void RegionDisc(const ValidRegion& region, double* cx, double* cy, double* radius);

}  // namespace skygvins::sky::detail
