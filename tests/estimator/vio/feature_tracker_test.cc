// Image front end (FeatureTracker) on synthetic images with a known motion: an analytic texture of
// blurred rectangles (exactly shiftable by sub-pixel amounts), rendered at 640x480.
//  - Pure image shifts (sub-pixel, and larger than the KLT window so the pyramid is needed): tracked
//    features move by the shift to a tenth of a pixel and nearly all survive.
//  - Independently moving patches over a shifted background: with an inert RANSAC threshold the KLT
//    follows the patches (they are real outliers, not tracking losses); with the default 1 px
//    fundamental-matrix RANSAC they are rejected while the background tracks are kept.
//  - Occlusion junctions (a background edge ending on a nearer plate's side): they pass the
//    frame-to-frame RANSAC but the long-baseline epipolar test (epipolar_span_frames) drops them, and
//    not the corners on the background or on the plates.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "estimator/vio/camera_projection.h"
#include "estimator/vio/feature_tracker.h"
#include "estimator/vio/vio_options.h"

namespace skygvins::vio {
namespace {

constexpr int kW = 640, kH = 480;

// Axis-aligned rectangle with Gaussian-blurred edges (sigma in px): smooth, so any sub-pixel shift of
// the scene renders exactly.
struct Rect {
  double x0, y0, x1, y1, amplitude;
};

double Edge(double a, double b, double x, double sigma) {
  const double k = 1.0 / (std::sqrt(2.0) * sigma);
  return 0.5 * (std::erf((x - a) * k) - std::erf((x - b) * k));
}

double RectValue(const Rect& r, double x, double y, double sigma = 1.0) {
  return r.amplitude * Edge(r.x0, r.x1, x, sigma) * Edge(r.y0, r.y1, y, sigma);
}

std::vector<Rect> RandomTexture(unsigned seed, int n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> px(-40, kW + 40), py(-40, kH + 40), size(8, 45), amp(35, 90), sign(0, 1);
  std::vector<Rect> rects;
  for (int i = 0; i < n; ++i) {
    const double x = px(rng), y = py(rng);
    rects.push_back({x, y, x + size(rng), y + size(rng), (sign(rng) < 0.5 ? -1 : 1) * amp(rng)});
  }
  return rects;
}

// A patch that moves on its own: an opaque square (it hides the background) with a checker inside.
struct Mover {
  double cx, cy;     // centre in the first image
  double dx, dy;     // its own motion
  double half = 16;  // half size
};

struct Image {
  std::vector<uint8_t> px = std::vector<uint8_t>(kW * kH);
  GrayImageView View() const { return {kW, kH, kW, px.data()}; }
};

// Renders the background texture shifted by (sx, sy) and the movers moved by t * (dx, dy).
Image Render(const std::vector<Rect>& rects, double sx, double sy, const std::vector<Mover>& movers, double t) {
  std::vector<double> v(kW * kH, 128.0);
  for (const Rect& r : rects) {  // each rectangle touches only its blurred bounding box
    const int xa = std::max(0, static_cast<int>(std::floor(r.x0 + sx - 5))), xb = std::min(kW - 1, static_cast<int>(r.x1 + sx + 5));
    const int ya = std::max(0, static_cast<int>(std::floor(r.y0 + sy - 5))), yb = std::min(kH - 1, static_cast<int>(r.y1 + sy + 5));
    for (int y = ya; y <= yb; ++y)
      for (int x = xa; x <= xb; ++x) v[y * kW + x] += RectValue(r, x - sx, y - sy);
  }
  for (const Mover& m : movers) {
    const double mx = m.cx + t * m.dx, my = m.cy + t * m.dy, h = m.half;
    for (int y = std::max(0, static_cast<int>(my - h - 5)); y <= std::min(kH - 1, static_cast<int>(my + h + 5)); ++y)
      for (int x = std::max(0, static_cast<int>(mx - h - 5)); x <= std::min(kW - 1, static_cast<int>(mx + h + 5)); ++x) {
        const double u = x - mx, w = y - my;
        const double inside = Edge(-h, h, u, 0.7) * Edge(-h, h, w, 0.7);
        // Checker of four 0.5*half squares around the centre, on a mid-grey plate.
        const double checker = 90.0 * (Edge(-h * 0.5, 0, u, 1.0) * Edge(-h * 0.5, 0, w, 1.0) +
                                       Edge(0, h * 0.5, u, 1.0) * Edge(0, h * 0.5, w, 1.0)) -
                               90.0 * (Edge(0, h * 0.5, u, 1.0) * Edge(-h * 0.5, 0, w, 1.0) +
                                       Edge(-h * 0.5, 0, u, 1.0) * Edge(0, h * 0.5, w, 1.0));
        double& p = v[y * kW + x];
        p = (1.0 - inside) * p + inside * (120.0 + checker);
      }
  }
  Image im;
  for (int i = 0; i < kW * kH; ++i) im.px[i] = static_cast<uint8_t>(std::clamp(std::lround(v[i]), 0L, 255L));
  return im;
}

std::shared_ptr<const CameraProjection> Camera() {
  return std::make_shared<PinholeProjection>(460, 460, kW / 2.0, kH / 2.0, kW, kH);
}

struct Shift {
  double dx, dy;
};

class TrackerShift : public ::testing::TestWithParam<Shift> {};

TEST_P(TrackerShift, TracksAKnownShiftToATenthOfAPixel) {
  const Shift s = GetParam();
  const auto rects = RandomTexture(5, 260);
  const Image a = Render(rects, 0, 0, {}, 0), b = Render(rects, s.dx, s.dy, {}, 0);
  FeatureTracker tracker(FrontEndOptions{}, Camera());
  const auto f1 = tracker.Track(a.View());
  ASSERT_GE(f1.size(), 100u) << "texture too poor for the corner detector";
  const auto f2 = tracker.Track(b.View());
  std::map<uint64_t, FeatureObservation> first;
  for (const auto& o : f1) first[o.id] = o;
  std::vector<double> err;
  int expected = 0, tracked_inside = 0;  // features whose shifted position is still well inside the image
  auto inside = [&](const FeatureObservation& o) {
    return o.u + s.dx > 12 && o.u + s.dx < kW - 12 && o.v + s.dy > 12 && o.v + s.dy < kH - 12;
  };
  for (const auto& o : f1) expected += inside(o);
  for (const auto& o : f2) {
    auto it = first.find(o.id);
    if (it == first.end()) continue;  // a new corner
    err.push_back(std::hypot(o.u - it->second.u - s.dx, o.v - it->second.v - s.dy));
    tracked_inside += inside(it->second);
  }
  ASSERT_FALSE(err.empty());
  std::sort(err.begin(), err.end());
  const double median = err[err.size() / 2], p95 = err[err.size() * 95 / 100];
  std::printf("shift (%.2f, %.2f): %d of %d tracked, error median %.3f px, p95 %.3f px, max %.3f px, "
              "RANSAC rejected %d\n",
              s.dx, s.dy, tracked_inside, expected, median, p95, err.back(), tracker.last_ransac_rejected());
  EXPECT_GE(tracked_inside, expected * 95 / 100);
  EXPECT_LT(median, 0.05);
  EXPECT_LT(p95, 0.1);
  EXPECT_LE(tracker.last_ransac_rejected(), expected / 50);  // a pure shift has no outliers
  EXPECT_GE(tracker.last_tracked(), static_cast<int>(err.size()));  // minus those pruned by min distance
}

INSTANTIATE_TEST_SUITE_P(SubPixelAndPyramid, TrackerShift,
                         ::testing::Values(Shift{0.37, -0.21}, Shift{2.6, 1.3}, Shift{14.3, -9.6}));

// Features of the first frame that sit on a mover (within its plate, 2 px margin).
bool OnMover(const FeatureObservation& o, const std::vector<Mover>& movers) {
  for (const Mover& m : movers)
    if (std::abs(o.u - m.cx) < m.half + 2 && std::abs(o.v - m.cy) < m.half + 2) return true;
  return false;
}

struct MoverRun {
  int movers_seen = 0, movers_kept = 0, movers_followed = 0;
  int background_seen = 0, background_kept = 0;
  int rejected = 0;
};

MoverRun RunMovers(double ransac_px) {
  const auto rects = RandomTexture(9, 260);
  std::vector<Mover> movers;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> ang(0, 2 * M_PI), mag(4.0, 7.0);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) {
      const double a = ang(rng), r = mag(rng);
      movers.push_back({90.0 + 150.0 * i, 90.0 + 150.0 * j, r * std::cos(a), r * std::sin(a)});
    }
  const Shift bg{2.5, 1.0};
  const Image a = Render(rects, 0, 0, movers, 0), b = Render(rects, bg.dx, bg.dy, movers, 1);
  FrontEndOptions opt;
  opt.ransac_threshold_px = ransac_px;
  FeatureTracker tracker(opt, Camera());
  const auto f1 = tracker.Track(a.View());
  const auto f2 = tracker.Track(b.View());
  std::map<uint64_t, FeatureObservation> second;
  for (const auto& o : f2) second[o.id] = o;
  MoverRun run;
  run.rejected = tracker.last_ransac_rejected();
  for (const auto& o : f1) {
    const auto it = second.find(o.id);
    const bool kept = it != second.end();
    if (OnMover(o, movers)) {
      ++run.movers_seen;
      if (!kept) continue;
      ++run.movers_kept;
      for (const Mover& m : movers)
        if (std::abs(o.u - m.cx) < m.half + 2 && std::abs(o.v - m.cy) < m.half + 2 &&
            std::hypot(it->second.u - o.u - m.dx, it->second.v - o.v - m.dy) < 0.5)
          ++run.movers_followed;
    } else if (o.u > 20 && o.u < kW - 20 && o.v > 20 && o.v < kH - 20) {
      ++run.background_seen;
      run.background_kept += kept && std::hypot(it->second.u - o.u - bg.dx, it->second.v - o.v - bg.dy) < 0.2;
    }
  }
  return run;
}

TEST(FeatureTracker, RansacRejectsIndependentlyMovingPatches) {
  // Control: a threshold no outlier exceeds. The KLT follows each patch with its own motion.
  const MoverRun inert = RunMovers(1000.0);
  ASSERT_GE(inert.movers_seen, 8) << "the detector should find the checker corners";
  EXPECT_GE(inert.movers_followed, inert.movers_seen * 8 / 10);
  // Default (GVINS F_threshold 1 px): the patches are rejected, the background stays.
  const MoverRun def = RunMovers(FrontEndOptions{}.ransac_threshold_px);
  std::printf("movers: %d seen, %d followed by KLT, %d kept after RANSAC; background: %d seen, %d kept; "
              "RANSAC rejected %d\n",
              def.movers_seen, inert.movers_followed, def.movers_kept, def.background_seen, def.background_kept,
              def.rejected);
  EXPECT_LE(def.movers_kept, def.movers_seen / 4);
  EXPECT_GE(def.background_kept, def.background_seen * 95 / 100);
  EXPECT_GE(def.rejected, def.movers_seen - def.movers_kept);
}

// The background texture zoomed by `scale` about the image centre (forward motion towards a wall).
Image RenderZoom(const std::vector<Rect>& rects, double scale) {
  std::vector<double> v(kW * kH, 128.0);
  const double cx = kW / 2.0, cy = kH / 2.0;
  for (const Rect& r : rects) {
    const int xa = std::max(0, static_cast<int>(std::floor(cx + scale * (r.x0 - 5 - cx))));
    const int xb = std::min(kW - 1, static_cast<int>(cx + scale * (r.x1 + 5 - cx)));
    const int ya = std::max(0, static_cast<int>(std::floor(cy + scale * (r.y0 - 5 - cy))));
    const int yb = std::min(kH - 1, static_cast<int>(cy + scale * (r.y1 + 5 - cy)));
    for (int y = ya; y <= yb; ++y)
      for (int x = xa; x <= xb; ++x) v[y * kW + x] += RectValue(r, cx + (x - cx) / scale, cy + (y - cy) / scale);
  }
  Image im;
  for (int i = 0; i < kW * kH; ++i) im.px[i] = static_cast<uint8_t>(std::clamp(std::lround(v[i]), 0L, 255L));
  return im;
}

// Median distance from the true position after `frames` frames of a 2 %-per-frame zoom, over the
// features of the first frame still tracked.
double ZoomDrift(const FrontEndOptions& opt, int frames, int* survivors) {
  const auto rects = RandomTexture(5, 260);
  FeatureTracker tracker(opt, Camera());
  std::map<uint64_t, FeatureObservation> first;
  for (const auto& o : tracker.Track(RenderZoom(rects, 1.0).View())) first[o.id] = o;
  std::vector<FeatureObservation> last;
  double scale = 1.0;
  for (int k = 1; k <= frames; ++k) {
    scale *= 1.02;
    last = tracker.Track(RenderZoom(rects, scale).View());
  }
  std::vector<double> err;
  for (const auto& o : last) {
    const auto it = first.find(o.id);
    if (it == first.end()) continue;
    err.push_back(std::hypot(o.u - (kW / 2.0 + scale * (it->second.u - kW / 2.0)),
                             o.v - (kH / 2.0 + scale * (it->second.v - kH / 2.0))));
  }
  *survivors = static_cast<int>(err.size());
  if (err.empty()) return NAN;
  std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
  return err[err.size() / 2];
}

TEST(FeatureTracker, AffineReferencePatchDriftsLessUnderZoomThanFrameToFrame) {
  FrontEndOptions f2f;
  f2f.klt_window = 15;
  FrontEndOptions ref = f2f;
  ref.reference_mode = 2;
  int n_f2f = 0, n_ref = 0;
  const double d_f2f = ZoomDrift(f2f, 15, &n_f2f), d_ref = ZoomDrift(ref, 15, &n_ref);
  std::printf("15 frames of 2 %% zoom: frame to frame %d tracks, median drift %.3f px; affine reference %d tracks, "
              "%.3f px\n", n_f2f, d_f2f, n_ref, d_ref);
  ASSERT_GE(n_ref, 30);
  EXPECT_GE(n_ref, n_f2f * 8 / 10);
  EXPECT_LT(d_ref, 0.1);
}

TEST(FeatureTracker, ReferenceRefinementKeepsAShiftToATenthOfAPixel) {
  const auto rects = RandomTexture(5, 260);
  for (int mode : {1, 2}) {
    FrontEndOptions opt;
    opt.reference_mode = mode;
    FeatureTracker tracker(opt, Camera());
    std::map<uint64_t, FeatureObservation> first;
    for (const auto& o : tracker.Track(Render(rects, 0, 0, {}, 0).View())) first[o.id] = o;
    std::vector<double> err;
    for (const auto& o : tracker.Track(Render(rects, 2.6, 1.3, {}, 0).View())) {
      const auto it = first.find(o.id);
      if (it != first.end()) err.push_back(std::hypot(o.u - it->second.u - 2.6, o.v - it->second.v - 1.3));
    }
    ASSERT_GE(err.size(), 100u) << "mode " << mode;
    std::sort(err.begin(), err.end());
    std::printf("reference mode %d: shift error median %.3f px, p95 %.3f px\n", mode, err[err.size() / 2],
                err[err.size() * 95 / 100]);
    EXPECT_LT(err[err.size() / 2], 0.05) << "mode " << mode;
    // The affine mode fits part of the blur that bilinear interpolation adds at a fractional shift
    // with a warp, which moves the centre of one-sided patches (measured p95 0.18 px, 31 px patch).
    EXPECT_LT(err[err.size() * 95 / 100], mode == 1 ? 0.1 : 0.25) << "mode " << mode;
  }
}

// Occlusion edges: a textured background moves by t per frame and opaque plain plates in front of it
// (nearer: twice the image motion) by 2 t, both along t = (1.5, 0.75) px, which is the epipolar
// direction of a sideways camera translation. Where a background edge ends on a plate's side edge the
// corner seen (a T-junction) is no 3D point: it moves by (2 t_x, t_y), 0.67 px per frame off its
// epipolar line, within the frame-to-frame RANSAC's 1 px, but 3.4 px after 5 frames.
struct Plate {
  double x0, y0, x1, y1;
};

Image RenderOcclusion(const std::vector<Rect>& rects, const std::vector<Plate>& plates, double k) {
  const double tx = 1.5 * k, ty = 0.75 * k;
  std::vector<double> v(kW * kH, 128.0);
  for (const Rect& r : rects) {
    const int xa = std::max(0, static_cast<int>(std::floor(r.x0 + tx - 5)));
    const int xb = std::min(kW - 1, static_cast<int>(r.x1 + tx + 5));
    const int ya = std::max(0, static_cast<int>(std::floor(r.y0 + ty - 5)));
    const int yb = std::min(kH - 1, static_cast<int>(r.y1 + ty + 5));
    for (int y = ya; y <= yb; ++y)
      for (int x = xa; x <= xb; ++x) v[y * kW + x] += RectValue(r, x - tx, y - ty);
  }
  // Each plate carries a few dark squares, 12 px inside its sides: corners of its own, which are fixed
  // points at its depth (they and the background tell the RANSAC the true epipolar geometry).
  for (const Plate& p : plates)
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const double u = x - 2 * tx, w = y - 2 * ty;
        const double inside = Edge(p.x0, p.x1, u, 0.7) * Edge(p.y0, p.y1, w, 0.7);
        if (inside < 1e-6) continue;
        double plate = 215.0;
        for (double y0 = p.y0 + 30; y0 + 20 < p.y1; y0 += 90)
          plate -= 110.0 * Edge(p.x0 + 12, p.x1 - 12, u, 1.0) * Edge(y0, y0 + 20, w, 1.0);
        v[y * kW + x] = (1.0 - inside) * v[y * kW + x] + inside * plate;
      }
  Image im;
  for (int i = 0; i < kW * kH; ++i) im.px[i] = static_cast<uint8_t>(std::clamp(std::lround(v[i]), 0L, 255L));
  return im;
}

struct OcclusionRun {
  int junctions_seen = 0, junctions_kept = 0, background_seen = 0, background_kept = 0, rejected = 0;
  int plate_seen = 0, plate_kept = 0;  // corners of the plates' squares
};

// Tracks 8 frames. Junctions: first-frame features within 3 px of a plate's side edge and more than 8 px
// from its top and bottom (the plate's own corners are fixed points of the plate); background: more
// than 25 px from every plate and the image border.
OcclusionRun RunOcclusion(const FrontEndOptions& opt) {
  const auto rects = RandomTexture(13, 320);
  const std::vector<Plate> plates = {{100, 60, 160, 420}, {300, 40, 350, 300}, {470, 150, 530, 440}};
  FeatureTracker tracker(opt, Camera());
  const auto first = tracker.Track(RenderOcclusion(rects, plates, 0).View());
  std::vector<FeatureObservation> last;
  OcclusionRun run;
  for (int k = 1; k <= 8; ++k) {
    last = tracker.Track(RenderOcclusion(rects, plates, k).View());
    run.rejected += static_cast<int>(tracker.last_epipolar_rejected().size());
  }
  std::map<uint64_t, FeatureObservation> kept;
  for (const auto& o : last) kept[o.id] = o;
  for (const auto& o : first) {
    bool junction = false, near = o.u < 25 || o.v < 25 || o.u > kW - 25 || o.v > kH - 25;
    for (const Plate& p : plates) {
      const bool side = std::abs(o.u - p.x0) < 3 || std::abs(o.u - p.x1) < 3;
      junction = junction || (side && o.v > p.y0 + 8 && o.v < p.y1 - 8);
      near = near || (o.u > p.x0 - 25 && o.u < p.x1 + 25 && o.v > p.y0 - 25 && o.v < p.y1 + 25);
    }
    bool on_plate = false;
    for (const Plate& p : plates)
      on_plate = on_plate || (o.u > p.x0 + 8 && o.u < p.x1 - 8 && o.v > p.y0 + 8 && o.v < p.y1 - 8);
    const auto it = kept.find(o.id);
    if (on_plate) {
      ++run.plate_seen;
      run.plate_kept += it != kept.end() && std::hypot(it->second.u - o.u - 24.0, it->second.v - o.v - 12.0) < 0.3;
    } else if (junction) {
      ++run.junctions_seen;
      run.junctions_kept += it != kept.end();
    } else if (!near) {
      ++run.background_seen;
      run.background_kept += it != kept.end() && std::hypot(it->second.u - o.u - 12.0, it->second.v - o.v - 6.0) < 0.3;
    }
  }
  return run;
}

TEST(FeatureTracker, LongBaselineEpipolarTestDropsOcclusionJunctionsOnly) {
  FrontEndOptions off;
  off.epipolar_span_frames = 0;
  FrontEndOptions on = off;
  on.epipolar_span_frames = 5;
  const OcclusionRun a = RunOcclusion(off), b = RunOcclusion(on);
  std::printf("junctions: %d seen, output %d (test off) / %d (on); background: %d seen, %d / %d; plate squares: "
              "%d seen, %d / %d; rejected by the test %d\n",
              a.junctions_seen, a.junctions_kept, b.junctions_kept, b.background_seen, a.background_kept,
              b.background_kept, b.plate_seen, a.plate_kept, b.plate_kept, b.rejected);
  // Control: the junctions pass the frame-to-frame RANSAC.
  ASSERT_GE(a.junctions_seen, 8) << "the detector should find corners on the plates' side edges";
  EXPECT_GE(a.junctions_kept, a.junctions_seen / 2);
  EXPECT_GE(a.background_kept, a.background_seen * 9 / 10);
  ASSERT_GE(a.plate_seen, 8);
  // With the test: the junctions go; the background corners and those on the plates (fixed points at
  // another depth) stay.
  EXPECT_LE(b.junctions_kept, b.junctions_seen / 5);
  EXPECT_GE(b.background_kept, a.background_kept * 95 / 100);
  EXPECT_GE(b.plate_kept, a.plate_kept * 9 / 10);
  EXPECT_GE(b.rejected, a.junctions_kept - b.junctions_kept);
}

TEST(FeatureTracker, ReferenceOptionsAreValidated) {
  VioOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.front_end.reference_mode = 3;
  EXPECT_FALSE(o.IsValid(&why));
  o.front_end.reference_mode = 2;
  o.front_end.reference_patch_px = 10;
  EXPECT_FALSE(o.IsValid(&why));
  o.front_end.reference_patch_px = 15;
  o.front_end.reference_max_scale = 1.0;
  EXPECT_FALSE(o.IsValid(&why));
  o.front_end.reference_max_scale = 2.0;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.front_end.epipolar_span_frames = -1;
  EXPECT_FALSE(o.IsValid(&why));
  o.front_end.epipolar_span_frames = 5;
  o.front_end.epipolar_threshold_px = 0;
  EXPECT_FALSE(o.IsValid(&why));
  o.front_end.epipolar_threshold_px = 1.0;
  EXPECT_TRUE(o.IsValid(&why)) << why;
}

}  // namespace
}  // namespace skygvins::vio
