#include "tools/sim/forward_render.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/core.hpp>

#include "tools/sim/rng.h"

namespace skygvins::sim {
namespace {

using V3 = Eigen::Vector3f;
constexpr float kNear = 0.05f;  // near plane, m
constexpr float kInf = std::numeric_limits<float>::infinity();

uint32_t Hash(uint64_t a, uint64_t b = 0, uint64_t c = 0) {
  // splitmix64 finalizer over a simple combination: a fixed, platform-independent integer hash.
  uint64_t z = a * 0x9E3779B97F4A7C15ULL + b * 0xC2B2AE3D27D4EB4FULL + c * 0x165667B19E3779F9ULL + 0x27D4EB2F165667C5ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return static_cast<uint32_t>((z ^ (z >> 31)) >> 16);
}
float Hash01(uint64_t a, uint64_t b = 0, uint64_t c = 0) { return static_cast<float>(Hash(a, b, c) & 0xFFFFFF) / 16777216.0f; }

// Smooth value noise in [-1, 1] (low-frequency background shading): smoothstep interpolation of a
// 256 x 256 periodic lattice of hashed values (a table, so a lookup costs no hashing).
struct NoiseTable {
  static constexpr int kN = 256;
  float v[kN * kN];
  NoiseTable() {
    for (int j = 0; j < kN; ++j)
      for (int i = 0; i < kN; ++i) v[j * kN + i] = 2.0f * Hash01(static_cast<uint64_t>(i), static_cast<uint64_t>(j), 7) - 1.0f;
  }
};
const NoiseTable& Noise() {
  static const NoiseTable table;
  return table;
}
float ValueNoise(float x, float y, uint64_t seed) {
  const NoiseTable& T = Noise();
  x += static_cast<float>(seed % 97) * 17.0f;
  y += static_cast<float>(seed % 89) * 29.0f;
  const float fx = std::floor(x), fy = std::floor(y);
  const int ix = static_cast<int>(static_cast<int64_t>(fx) & (NoiseTable::kN - 1));
  const int iy = static_cast<int>(static_cast<int64_t>(fy) & (NoiseTable::kN - 1));
  const int ix1 = (ix + 1) & (NoiseTable::kN - 1), iy1 = (iy + 1) & (NoiseTable::kN - 1);
  float tx = x - fx, ty = y - fy;
  tx = tx * tx * (3 - 2 * tx);
  ty = ty * ty * (3 - 2 * ty);
  const float* r0 = &T.v[iy * NoiseTable::kN];
  const float* r1 = &T.v[iy1 * NoiseTable::kN];
  const float a = r0[ix] + tx * (r0[ix1] - r0[ix]);
  const float b = r1[ix] + tx * (r1[ix1] - r1[ix]);
  return a + ty * (b - a);
}

struct Frame {
  int w = 0, h = 0;
  float fx = 0, fy = 0, cx = 0, cy = 0;
  std::vector<float> gray, depth;
  std::vector<int32_t> id;
  Eigen::Matrix3f R_c_w, R_w_c;
  V3 c_w;  // camera centre in the world
  V3 ToCam(const Eigen::Vector3d& p_w) const { return R_c_w * (p_w.cast<float>() - c_w); }
};

// Rasterizes a convex planar polygon given in camera coordinates. shade(P_c, dP_du, dP_dv) returns the
// grey value of the surface point P_c; dP_du, dP_dv (camera frame, metres per pixel) span the pixel's
// footprint on the surface, for anisotropic texture filtering. Depth per pixel
// is the exact ray-plane intersection; edges are anti-aliased by pixel coverage (signed distance to
// the projected edges). Returns false if nothing was in view.
template <class Shade>
bool FillPolygon(Frame& f, const V3* vin, int n_in, int32_t id, Shade&& shade) {
  // Plane of the polygon (Newell normal).
  V3 nrm = V3::Zero();
  for (int i = 0; i < n_in; ++i) nrm += vin[i].cross(vin[(i + 1) % n_in]);
  if (nrm.squaredNorm() < 1e-18f) return false;
  nrm.normalize();
  const float dn = nrm.dot(vin[0]);
  if (std::abs(dn) < 1e-6f) return false;  // seen edge-on
  // Clip against the near plane (Sutherland-Hodgman).
  V3 v[12];
  int n = 0;
  for (int i = 0; i < n_in && n < 11; ++i) {
    const V3& a = vin[i];
    const V3& b = vin[(i + 1) % n_in];
    const bool ia = a.z() >= kNear, ib = b.z() >= kNear;
    if (ia) v[n++] = a;
    if (ia != ib) v[n++] = a + (b - a) * ((kNear - a.z()) / (b.z() - a.z()));
  }
  if (n < 3) return false;
  float px[12], py[12];
  float umin = 1e30f, umax = -1e30f, vmin = 1e30f, vmax = -1e30f;
  for (int i = 0; i < n; ++i) {
    px[i] = f.fx * v[i].x() / v[i].z() + f.cx;
    py[i] = f.fy * v[i].y() / v[i].z() + f.cy;
    umin = std::min(umin, px[i]);
    umax = std::max(umax, px[i]);
    vmin = std::min(vmin, py[i]);
    vmax = std::max(vmax, py[i]);
  }
  const int u0 = std::max(0, static_cast<int>(std::floor(umin - 1))), u1 = std::min(f.w - 1, static_cast<int>(std::ceil(umax + 1)));
  const int v0 = std::max(0, static_cast<int>(std::floor(vmin - 1))), v1 = std::min(f.h - 1, static_cast<int>(std::ceil(vmax + 1)));
  if (u0 > u1 || v0 > v1) return false;
  // Edge lines as signed distances in pixels, positive inside.
  float area = 0;
  for (int i = 0; i < n; ++i) area += px[i] * py[(i + 1) % n] - px[(i + 1) % n] * py[i];
  const float sgn = area >= 0 ? 1.0f : -1.0f;
  float ea[12], eb[12], ec[12];
  int ne = 0;
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    const float dx = px[j] - px[i], dy = py[j] - py[i];
    const float len = std::sqrt(dx * dx + dy * dy);
    if (len < 1e-6f) continue;
    // Inside for a counter-clockwise (area > 0) polygon in (u, v): cross(d, p - p_i) > 0.
    ea[ne] = -sgn * dy / len;
    eb[ne] = sgn * dx / len;
    ec[ne] = -(ea[ne] * px[i] + eb[ne] * py[i]);
    ++ne;
  }
  if (ne < 3) return false;
  const float inv_fx = 1.0f / f.fx, inv_fy = 1.0f / f.fy;
  bool any = false;
  for (int y = v0; y <= v1; ++y) {
    const float ry = (y - f.cy) * inv_fy;
    float* grow = &f.gray[static_cast<size_t>(y) * f.w];
    float* drow = &f.depth[static_cast<size_t>(y) * f.w];
    int32_t* irow = &f.id[static_cast<size_t>(y) * f.w];
    for (int x = u0; x <= u1; ++x) {
      float dmin = 1e30f;
      for (int e = 0; e < ne; ++e) dmin = std::min(dmin, ea[e] * x + eb[e] * y + ec[e]);
      if (dmin <= -0.5f) continue;
      const V3 r((x - f.cx) * inv_fx, ry, 1.0f);
      const float den = nrm.dot(r);
      if (std::abs(den) < 1e-9f) continue;
      const float t = dn / den;  // camera z of the hit (r.z = 1)
      if (t <= kNear || t >= drow[x]) continue;
      // P = t(r) r with t = dn / (n.r): dP/du = t (r_u - r (n.r_u) / (n.r)), r_u = (1/fx, 0, 0).
      const V3 dPdu = t * (V3(inv_fx, 0, 0) - r * (nrm.x() * inv_fx / den));
      const V3 dPdv = t * (V3(0, inv_fy, 0) - r * (nrm.y() * inv_fy / den));
      const float val = shade(V3(t * r), dPdu, dPdv);
      const float alpha = std::min(1.0f, dmin + 0.5f);
      grow[x] = alpha * val + (1 - alpha) * grow[x];
      if (alpha >= 0.5f) {
        drow[x] = t;
        irow[x] = id;
      }
      any = true;
    }
  }
  return any;
}

// Box-filtered lookup of a 4x4 piecewise-constant texture at cell coordinates (x, y) with filter widths
// (wx, wy) in cells: the exact average of the texture over that axis-aligned footprint rectangle.
float BoxFiltered4x4(const float* cells, float x, float y, float wx_cells, float wy_cells) {
  auto weights = [](float c, float w, float* wt) {
    w = std::clamp(w, 1e-3f, 4.0f);
    const float lo = c - 0.5f * w, hi = c + 0.5f * w;
    for (int i = 0; i < 4; ++i) {
      const float a = std::max(lo, i == 0 ? -1e9f : static_cast<float>(i));
      const float b = std::min(hi, i == 3 ? 1e9f : static_cast<float>(i + 1));
      wt[i] = std::max(0.0f, b - a) / w;
    }
  };
  float wx[4], wy[4];
  weights(x, wx_cells, wx);
  weights(y, wy_cells, wy);
  float s = 0;
  for (int j = 0; j < 4; ++j) {
    if (wy[j] == 0) continue;
    float r = 0;
    for (int i = 0; i < 4; ++i) r += wx[i] * cells[j * 4 + i];
    s += wy[j] * r;
  }
  return s;
}

}  // namespace

struct ForwardRenderer::Impl {
  Impl(const World& w, const ForwardCameraSim& l) : world(w), lms(l) {}
  const World& world;
  const ForwardCameraSim& lms;
  dataset::CameraIntrinsics K;
  ForwardLook look;
  std::vector<Eigen::Vector3d> road_c, road_l;  // road band centre (road level) and unit left, every 2 m
  // Per landmark: patch centre, axes (scaled to half the side) and 4x4 texture.
  struct Patch {
    Eigen::Vector3f c, a, b;
    float cells[16];
  };
  Patch MakePatch(int k) const;
};

ForwardRenderer::ForwardRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ForwardRenderer::~ForwardRenderer() = default;
int ForwardRenderer::width() const { return impl_->K.width; }
int ForwardRenderer::height() const { return impl_->K.height; }

std::unique_ptr<ForwardRenderer> ForwardRenderer::Create(const World& world, const Trajectory& traj,
                                                         const ForwardCameraSim& landmarks,
                                                         const dataset::CameraIntrinsics& K, const ForwardLook& look,
                                                         std::string* error) {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return nullptr;
  };
  if (K.model != "pinhole") return fail("model: '" + K.model + "' (the forward renderer draws pinhole images only)");
  for (double k : K.k)
    if (k != 0) return fail("k: distortion is not rendered (must be all zero)");
  if (K.alpha != 0) return fail("alpha: skew is not rendered (must be 0)");
  if (K.width <= 0 || K.height <= 0 || K.width > 8192 || K.height > 8192) return fail("width/height: out of range");
  if (!(K.fx > 0 && K.fy > 0)) return fail("fx/fy: must be > 0");
  auto impl = std::make_unique<Impl>(world, landmarks);
  impl->K = K;
  impl->look = look;
  // Road band along the driven path, continued straight past the end (as the road landmarks are).
  const TrajectoryState s_end = traj.At(traj.duration());
  const double v_end = std::max(0.5, s_end.v_w.norm());
  const double t_end = traj.duration() + look.scene_range_m / v_end;
  Eigen::Vector3d prev(1e18, 0, 0);
  for (double t = 0; t <= t_end; t += 0.05) {
    TrajectoryState s = traj.At(std::min(t, traj.duration()));
    if (t > traj.duration()) s.p_w = s_end.p_w + s_end.v_w.normalized() * v_end * (t - traj.duration());
    if ((s.p_w - prev).norm() < 2.0) continue;
    prev = s.p_w;
    const Eigen::Vector3d fwd = s.v_w.normalized();
    impl->road_c.push_back(s.p_w - Eigen::Vector3d(0, 0, 0.5));  // the road landmarks' level (0.5 m below the body)
    impl->road_l.push_back(Eigen::Vector3d::UnitZ().cross(fwd).normalized());
  }
  return std::unique_ptr<ForwardRenderer>(new ForwardRenderer(std::move(impl)));
}

ForwardRenderer::Impl::Patch ForwardRenderer::Impl::MakePatch(int k) const {
  const auto& lm = lms.landmarks()[k];
  const Eigen::Vector3d n = lms.normals()[k].normalized();
  const uint64_t id = static_cast<uint64_t>(lm.id);
  Patch p;
  const Eigen::Vector3d ref = std::abs(n.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  Eigen::Vector3d a = ref.cross(n).normalized();
  Eigen::Vector3d b = n.cross(a);
  const double ang = 2 * M_PI * Hash01(id, 1);
  const Eigen::Vector3d ar = std::cos(ang) * a + std::sin(ang) * b, br = n.cross(ar);
  const double side = look.patch_min_m + (look.patch_max_m - look.patch_min_m) * Hash01(id, 2);
  // 2 cm in front of the surface so the patch never fights with the facade / road it lies on.
  p.c = (lm.p_w + 0.02 * n).cast<float>();
  p.a = (0.5 * side * ar).cast<float>();
  p.b = (0.5 * side * br).cast<float>();
  // Outer ring: random greys; centre 2x2: an X-junction (dark/light diagonals), well above the noise.
  for (int c = 0; c < 16; ++c) p.cells[c] = 20.0f + 215.0f * Hash01(id, 3, static_cast<uint64_t>(c));
  const bool flip = Hash(id, 4) & 1;
  const float dark = 25.0f + 50.0f * Hash01(id, 5), light = 175.0f + 60.0f * Hash01(id, 6);
  p.cells[5] = p.cells[10] = flip ? dark : light;
  p.cells[6] = p.cells[9] = flip ? light : dark;
  return p;
}

void ForwardRenderer::Render(const Eigen::Isometry3d& T_w_c, uint64_t frame_seed, cv::Mat* gray, cv::Mat* depth,
                             cv::Mat* patch_id, ForwardRenderStats* stats) const {
  const Impl& m = *impl_;
  Frame f;
  f.w = m.K.width;
  f.h = m.K.height;
  f.fx = static_cast<float>(m.K.fx);
  f.fy = static_cast<float>(m.K.fy);
  f.cx = static_cast<float>(m.K.cx);
  f.cy = static_cast<float>(m.K.cy);
  f.R_w_c = T_w_c.rotation().cast<float>();
  f.R_c_w = f.R_w_c.transpose();
  f.c_w = T_w_c.translation().cast<float>();
  const size_t npx = static_cast<size_t>(f.w) * f.h;
  f.gray.assign(npx, 0.0f);
  f.depth.assign(npx, kInf);
  f.id.assign(npx, -1);
  ForwardRenderStats st;
  const V3 sun = m.look.sun_dir_w.cast<float>();
  const Eigen::Vector3d cam = T_w_c.translation();

  // 1. Background: sky (gradient, distant skyline) and the ground plane z = 0 (depth written).
  const float inv_fx = 1.0f / f.fx, inv_fy = 1.0f / f.fy;
  for (int y = 0; y < f.h; ++y) {
    const V3 row = f.R_w_c * V3(-f.cx * inv_fx, (y - f.cy) * inv_fy, 1.0f);
    const V3 step = f.R_w_c.col(0) * inv_fx;
    for (int x = 0; x < f.w; ++x) {
      const V3 d = row + step * static_cast<float>(x);
      const size_t i = static_cast<size_t>(y) * f.w + x;
      const float dn = d.norm();
      const float sin_el = d.z() / dn;
      const float sky = 215.0f - 60.0f * std::max(0.0f, sin_el);  // brighter towards the horizon
      if (d.z() < -1e-6f && f.c_w.z() > 0) {
        const float t = -f.c_w.z() / d.z();
        const float gx = f.c_w.x() + t * d.x(), gy = f.c_w.y() + t * d.y();
        float g = 105.0f + 8.0f * ValueNoise(gx * 0.25f, gy * 0.25f, 11);
        const float fog = std::min(1.0f, t * dn / 400.0f);  // haze towards the horizon
        f.gray[i] = g + fog * (sky - 20.0f - g);
        f.depth[i] = t;
      } else {
        const bool far = sin_el < 0.35f && m.world.BelowSkyline(d.cast<double>() / dn);
        f.gray[i] = far ? 150.0f : sky;
      }
    }
  }
  // 2. Road band (two triangles per 2 m) at the road landmarks' level, 1 cm above it.
  const double R = m.look.scene_range_m;
  for (size_t k = 0; k + 1 < m.road_c.size(); ++k) {
    if ((m.road_c[k] - cam).norm() > R) continue;
    const Eigen::Vector3d up(0, 0, 0.01);
    const V3 A = f.ToCam(m.road_c[k] + 4.0 * m.road_l[k] + up), B = f.ToCam(m.road_c[k] - 4.0 * m.road_l[k] + up);
    const V3 C = f.ToCam(m.road_c[k + 1] - 4.0 * m.road_l[k + 1] + up), D = f.ToCam(m.road_c[k + 1] + 4.0 * m.road_l[k + 1] + up);
    if (A.z() < kNear && B.z() < kNear && C.z() < kNear && D.z() < kNear) continue;
    auto shade = [&](const V3& P_c, const V3&, const V3&) {
      const V3 P = f.R_w_c * P_c + f.c_w;
      return 80.0f + 5.0f * ValueNoise(P.x() * 0.5f, P.y() * 0.5f, 12);
    };
    const V3 t1[3] = {A, B, C}, t2[3] = {A, C, D};
    st.polygons += FillPolygon(f, t1, 3, -1, shade);
    st.polygons += FillPolygon(f, t2, 3, -1, shade);
  }
  // 3. Boxes (buildings, structures) within range, near to far: every face that faces the camera.
  std::vector<std::pair<double, int>> boxes;
  for (size_t b = 0; b < m.world.boxes().size(); ++b) {
    const Box& bx = m.world.boxes()[b];
    const Eigen::Vector3d q = cam.cwiseMax(bx.lo).cwiseMin(bx.hi);  // nearest point of the box
    const double d = (q - cam).norm();
    if (d < R) boxes.push_back({d, static_cast<int>(b)});
  }
  // Near to far: the z-test rejects hidden pixels before they are shaded.
  std::sort(boxes.begin(), boxes.end());
  for (const auto& [dist, bi] : boxes) {
    const Box& bx = m.world.boxes()[bi];
    const float albedo = bx.albedo;
    for (int axis = 0; axis < 3; ++axis) {
      for (int s : {-1, 1}) {
        const double coord = s < 0 ? bx.lo[axis] : bx.hi[axis];
        if ((cam[axis] - coord) * s <= 0) continue;  // back face
        const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
        Eigen::Vector3d c[4];
        const double u[4] = {bx.lo[a1], bx.hi[a1], bx.hi[a1], bx.lo[a1]};
        const double w[4] = {bx.lo[a2], bx.lo[a2], bx.hi[a2], bx.hi[a2]};
        V3 vc[4];
        for (int i = 0; i < 4; ++i) {
          c[i][axis] = coord;
          c[i][a1] = u[i];
          c[i][a2] = w[i];
          vc[i] = f.ToCam(c[i]);
        }
        V3 nw = V3::Zero();
        nw[axis] = static_cast<float>(s);
        const float lambert = std::max(0.0f, nw.dot(sun));
        const float base = albedo * 255.0f * (0.45f + 0.5f * lambert);
        const uint64_t seed = 100 + static_cast<uint64_t>(bi) * 8 + axis * 2 + (s > 0);
        auto shade = [&](const V3& P_c, const V3&, const V3&) {
          const V3 P = f.R_w_c * P_c + f.c_w;
          // Low-frequency weathering only (about 5 m scale), darker at the foot of the wall.
          const float fade = 0.85f + 0.15f * std::min(1.0f, std::max(0.0f, P.z()) / 4.0f);
          return base * fade + 6.0f * ValueNoise(P[a1] * 0.2f, P[a2] * 0.2f, seed);
        };
        st.polygons += FillPolygon(f, vc, 4, -1, shade);
      }
    }
  }
  // 4. Tree crowns: vertical cylinders, per-pixel ray intersection inside their projected bounds.
  for (const Tree& tr : m.world.trees()) {
    const Eigen::Vector2d dxy = tr.c - cam.head<2>();
    if (dxy.norm() - tr.radius > R) continue;
    float umin = 1e30f, umax = -1e30f, vmin = 1e30f, vmax = -1e30f;
    bool behind = false, all_behind = true;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d p(tr.c.x() + ((i & 1) ? tr.radius : -tr.radius), tr.c.y() + ((i & 2) ? tr.radius : -tr.radius),
                              (i & 4) ? tr.z_hi : tr.z_lo);
      const V3 pc = f.ToCam(p);
      if (pc.z() < kNear) {
        behind = true;
        continue;
      }
      all_behind = false;
      const float u = f.fx * pc.x() / pc.z() + f.cx, v = f.fy * pc.y() / pc.z() + f.cy;
      umin = std::min(umin, u), umax = std::max(umax, u), vmin = std::min(vmin, v), vmax = std::max(vmax, v);
    }
    if (all_behind) continue;
    if (behind) umin = vmin = 0, umax = static_cast<float>(f.w), vmax = static_cast<float>(f.h);
    const int u0 = std::max(0, static_cast<int>(umin) - 1), u1 = std::min(f.w - 1, static_cast<int>(umax) + 1);
    const int v0 = std::max(0, static_cast<int>(vmin) - 1), v1 = std::min(f.h - 1, static_cast<int>(vmax) + 1);
    if (u0 > u1 || v0 > v1) continue;
    ++st.polygons;
    const float ox = f.c_w.x() - static_cast<float>(tr.c.x()), oy = f.c_w.y() - static_cast<float>(tr.c.y());
    const float r2 = static_cast<float>(tr.radius * tr.radius), zlo = static_cast<float>(tr.z_lo), zhi = static_cast<float>(tr.z_hi);
    for (int y = v0; y <= v1; ++y) {
      for (int x = u0; x <= u1; ++x) {
        const V3 d = f.R_w_c * V3((x - f.cx) * inv_fx, (y - f.cy) * inv_fy, 1.0f);  // camera z = t
        const size_t i = static_cast<size_t>(y) * f.w + x;
        float best = kInf;
        V3 nrm = V3::UnitZ();
        const float a = d.x() * d.x() + d.y() * d.y();
        const float b = ox * d.x() + oy * d.y();
        const float c = ox * ox + oy * oy - r2;
        if (a > 1e-12f) {
          const float disc = b * b - a * c;
          if (disc >= 0) {
            const float sq = std::sqrt(disc);
            for (float t : {(-b - sq) / a, (-b + sq) / a}) {
              const float z = f.c_w.z() + t * d.z();
              if (t > kNear && z >= zlo && z <= zhi) {
                best = t;
                nrm = V3(ox + t * d.x(), oy + t * d.y(), 0).normalized();
                break;
              }
            }
          }
        }
        for (float zc : {zlo, zhi}) {  // caps
          if (std::abs(d.z()) < 1e-9f) continue;
          const float t = (zc - f.c_w.z()) / d.z();
          const float hx = ox + t * d.x(), hy = oy + t * d.y();
          if (t > kNear && t < best && hx * hx + hy * hy <= r2) {
            best = t;
            nrm = V3(0, 0, zc == zhi ? 1.0f : -1.0f);
          }
        }
        if (best >= f.depth[i]) continue;
        f.depth[i] = best;
        f.id[i] = -1;
        f.gray[i] = 45.0f + 35.0f * std::max(0.0f, nrm.dot(sun));
      }
    }
  }
  // 5. Landmark patches within range, far to near.
  std::vector<int> near;
  m.lms.LandmarksNear(cam, m.look.patch_range_m, &near);
  std::vector<std::pair<double, int>> vis;
  for (int k : near) {
    const Eigen::Vector3d d = m.lms.landmarks()[k].p_w - cam;
    const double dist = d.norm();
    if (dist > m.look.patch_range_m || dist < 0.3) continue;
    if (m.lms.normals()[k].dot(d) >= -0.05 * dist) continue;  // back-facing or grazing (as the tracks)
    const V3 pc = f.ToCam(m.lms.landmarks()[k].p_w);
    if (pc.z() < kNear) continue;
    const float u = f.fx * pc.x() / pc.z() + f.cx, v = f.fy * pc.y() / pc.z() + f.cy;
    const float margin = 0.3f * f.fx / pc.z() + 2;
    if (u < -margin || v < -margin || u > f.w + margin || v > f.h + margin) continue;
    vis.push_back({-dist, k});
  }
  std::sort(vis.begin(), vis.end());
  for (const auto& [negd, k] : vis) {
    const Impl::Patch p = m.MakePatch(k);
    const Eigen::Vector3f pw[4] = {p.c - p.a - p.b, p.c + p.a - p.b, p.c + p.a + p.b, p.c - p.a + p.b};
    V3 vc[4];
    for (int i = 0; i < 4; ++i) vc[i] = f.R_c_w * (pw[i] - f.c_w);
    const V3 cc = f.R_c_w * (p.c - f.c_w), ac = f.R_c_w * p.a, bc = f.R_c_w * p.b;
    const float ia = 1.0f / ac.squaredNorm(), ib = 1.0f / bc.squaredNorm();
    auto shade = [&](const V3& P_c, const V3& dPdu, const V3& dPdv) {
      const V3 q = P_c - cc;
      const float x = (q.dot(ac) * ia + 1.0f) * 2.0f, y = (q.dot(bc) * ib + 1.0f) * 2.0f;  // 0..4 cells
      // Footprint in cells: bounding box of the pixel's parallelogram (d cells / d pixel).
      const float wx = 2.0f * ia * (std::abs(dPdu.dot(ac)) + std::abs(dPdv.dot(ac)));
      const float wy = 2.0f * ib * (std::abs(dPdu.dot(bc)) + std::abs(dPdv.dot(bc)));
      return BoxFiltered4x4(p.cells, x, y, wx, wy);
    };
    st.patches += FillPolygon(f, vc, 4, static_cast<int32_t>(m.lms.landmarks()[k].id), shade);
  }
  // 6. Sensor noise (sum of four uniform bytes: close to Gaussian) and quantization.
  gray->create(f.h, f.w, CV_8UC1);
  Rng rng(frame_seed, static_cast<uint64_t>(RngStream::kForwardImage));
  const float k_noise = static_cast<float>(m.look.noise_dn) / 147.80f;  // sd of a sum of 4 bytes: sqrt(4 (256^2-1)/12)
  uint8_t* out = gray->ptr<uint8_t>(0);
  for (size_t i = 0; i < npx; i += 2) {
    const uint64_t r = rng.NextU64();
    for (size_t j = 0; j < 2 && i + j < npx; ++j) {
      const uint64_t q = r >> (32 * j);
      const int s = static_cast<int>(q & 0xFF) + static_cast<int>((q >> 8) & 0xFF) + static_cast<int>((q >> 16) & 0xFF) +
                    static_cast<int>((q >> 24) & 0xFF);
      const float v = f.gray[i + j] + k_noise * static_cast<float>(s - 510);
      out[i + j] = static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }
  if (depth) cv::Mat(f.h, f.w, CV_32FC1, f.depth.data()).copyTo(*depth);
  if (patch_id) cv::Mat(f.h, f.w, CV_32SC1, f.id.data()).copyTo(*patch_id);
  if (stats) *stats = st;
}

}  // namespace skygvins::sim
