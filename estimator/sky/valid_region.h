#pragma once
// The part of a fisheye image that sees the scene (the image circle), stored as one [begin, end)
// column span per row: the lens circle/ellipse is convex, and spans make masking and histogramming
// a contiguous loop.
#include <cstddef>
#include <vector>

#include "estimator/camera/camera_model.h"
#include "estimator/sky/image.h"

namespace skygvins::sky {

struct RowSpan {
  int begin = 0;  // first valid column
  int end = 0;    // one past the last valid column (begin == end: empty row)
};

struct ValidRegion {
  int width = 0;
  int height = 0;
  std::vector<RowSpan> rows;  // one per image row

  static ValidRegion Full(int width, int height);
  // Pixels whose centre lies within `radius` of (cx, cy).
  static ValidRegion Circle(int width, int height, double cx, double cy, double radius);
  // The circle inscribed in the frame (centre of the frame, radius min(w, h) / 2): the layout of
  // cropped fisheye "roi" images with no stated intrinsics.
  static ValidRegion Inscribed(int width, int height);
  // Pixels that unproject to a direction inside the model's valid range (its image circle).
  static ValidRegion FromCamera(const camera::CameraModel& cam);

  // The same region sampled at the pixel centres of a w x h resampling of the image.
  ValidRegion Resampled(int w, int h) const;

  bool Contains(int x, int y) const {
    if (y < 0 || y >= height) return false;
    const RowSpan& s = rows[static_cast<size_t>(y)];
    return x >= s.begin && x < s.end;
  }
  size_t Area() const;
  bool Matches(int w, int h) const { return w == width && h == height && rows.size() == static_cast<size_t>(h); }
  Mask ToMask() const;  // 255 inside
};

}  // namespace skygvins::sky
