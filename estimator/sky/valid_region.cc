#include "estimator/sky/valid_region.h"

#include <algorithm>
#include <cmath>

namespace skygvins::sky {

bool ImageView::IsValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (data == nullptr) return fail("image data is null");
  if (width <= 0 || height <= 0) return fail("image width/height must be positive");
  if (width > 16384 || height > 16384) return fail("image larger than 16384 pixels on a side");
  if (stride < static_cast<size_t>(width) * channels()) return fail("image stride smaller than width * channels");
  return true;
}

ValidRegion ValidRegion::Full(int width, int height) {
  ValidRegion r;
  r.width = width;
  r.height = height;
  r.rows.assign(static_cast<size_t>(std::max(height, 0)), RowSpan{0, width});
  return r;
}

ValidRegion ValidRegion::Circle(int width, int height, double cx, double cy, double radius) {
  ValidRegion r;
  r.width = width;
  r.height = height;
  r.rows.resize(static_cast<size_t>(std::max(height, 0)));
  for (int y = 0; y < height; ++y) {
    const double dy = y - cy, h2 = radius * radius - dy * dy;
    RowSpan s;
    if (h2 >= 0.0) {
      const double h = std::sqrt(h2);
      // x valid iff (x - cx)^2 <= h^2  <=>  cx - h <= x <= cx + h
      s.begin = std::clamp(static_cast<int>(std::ceil(cx - h)), 0, width);
      s.end = std::clamp(static_cast<int>(std::floor(cx + h)) + 1, 0, width);
      if (s.end < s.begin) s.end = s.begin;
    }
    r.rows[static_cast<size_t>(y)] = s;
  }
  return r;
}

ValidRegion ValidRegion::Inscribed(int width, int height) {
  return Circle(width, height, 0.5 * (width - 1), 0.5 * (height - 1), 0.5 * std::min(width, height));
}

ValidRegion ValidRegion::FromCamera(const camera::CameraModel& cam) {
  const int w = cam.width(), h = cam.height();
  ValidRegion r;
  r.width = w;
  r.height = h;
  r.rows.resize(static_cast<size_t>(h));
  auto ok = [&](int x, int y) {
    Eigen::Vector3d ray;
    return cam.Unproject(Eigen::Vector2d(x, y), &ray);
  };
  for (int y = 0; y < h; ++y) {
    // The valid set of a row is one interval (convex lens region). Find a member by a coarse scan
    // outward from the principal point's column, then the two edges by bisection.
    const int c = std::clamp(static_cast<int>(std::lround(cam.params().cx)), 0, w - 1);
    int seed = -1;
    for (int d = 0; d < w && seed < 0; d += 4) {
      if (c - d >= 0 && ok(c - d, y)) seed = c - d;
      else if (c + d < w && ok(c + d, y)) seed = c + d;
    }
    RowSpan s;
    if (seed >= 0) {
      int lo = -1, hi = seed;  // ok(hi), !ok(lo) or lo out of image
      while (hi - lo > 1) {
        const int mid = (lo + hi) / 2;
        (ok(mid, y) ? hi : lo) = mid;
      }
      s.begin = hi;
      lo = seed;
      hi = w;  // ok(lo), !ok(hi) or hi out of image
      while (hi - lo > 1) {
        const int mid = (lo + hi) / 2;
        (ok(mid, y) ? lo : hi) = mid;
      }
      s.end = hi;
    }
    r.rows[static_cast<size_t>(y)] = s;
  }
  return r;
}

ValidRegion ValidRegion::Resampled(int w, int h) const {
  ValidRegion r;
  r.width = w;
  r.height = h;
  r.rows.resize(static_cast<size_t>(std::max(h, 0)));
  if (width <= 0 || height <= 0) return r;
  const double sx = static_cast<double>(width) / w, sy = static_cast<double>(height) / h;
  for (int y = 0; y < h; ++y) {
    const int fy = std::clamp(static_cast<int>((y + 0.5) * sy), 0, height - 1);
    const RowSpan f = rows[static_cast<size_t>(fy)];
    RowSpan s;
    // Small pixel x is inside iff its centre (x + 0.5) * sx falls in [f.begin, f.end).
    s.begin = std::clamp(static_cast<int>(std::ceil(f.begin / sx - 0.5)), 0, w);
    s.end = std::clamp(static_cast<int>(std::ceil(f.end / sx - 0.5)), 0, w);
    if (s.end < s.begin) s.end = s.begin;
    r.rows[static_cast<size_t>(y)] = s;
  }
  return r;
}

size_t ValidRegion::Area() const {
  size_t a = 0;
  for (const RowSpan& s : rows) a += static_cast<size_t>(s.end - s.begin);
  return a;
}

Mask ValidRegion::ToMask() const {
  Mask m;
  m.Reset(width, height, 0);
  for (int y = 0; y < height; ++y) {
    const RowSpan& s = rows[static_cast<size_t>(y)];
    std::fill(m.row(y) + s.begin, m.row(y) + s.end, uint8_t{255});
  }
  return m;
}

}  // namespace skygvins::sky
