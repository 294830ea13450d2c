#include "tools/sim/sky_render.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <opencv2/core.hpp>

#include "estimator/camera/camera_model.h"
#include "tools/dataset/sky_images.h"
#include "tools/sim/rng.h"
#include "tools/sim/sensor_hooks.h"

namespace skygvins::sim {
namespace {

constexpr float kPiF = 3.14159265f;

uint32_t Hash(int32_t x, int32_t y, uint32_t s) {
  uint32_t h = static_cast<uint32_t>(x) * 374761393u + static_cast<uint32_t>(y) * 668265263u + s * 2246822519u;
  h = (h ^ (h >> 13)) * 1274126177u;
  return h ^ (h >> 16);
}
float Hash01(int32_t x, int32_t y, uint32_t s) { return static_cast<float>(Hash(x, y, s) & 0xFFFFFF) / 16777216.0f; }

// Smooth value noise with 4 octaves (fractal), in [0, 1).
float ValueNoise(float x, float y, uint32_t s) {
  const int32_t xi = static_cast<int32_t>(std::floor(x)), yi = static_cast<int32_t>(std::floor(y));
  const float fx = x - xi, fy = y - yi;
  const float ux = fx * fx * (3 - 2 * fx), uy = fy * fy * (3 - 2 * fy);
  const float a = Hash01(xi, yi, s), b = Hash01(xi + 1, yi, s), c = Hash01(xi, yi + 1, s), d = Hash01(xi + 1, yi + 1, s);
  return a + (b - a) * ux + (c - a) * uy + (a - b - c + d) * ux * uy;
}
float Fbm(float x, float y, uint32_t s) {
  float v = 0, amp = 0.5f;
  for (int o = 0; o < 4; ++o) {
    v += amp * ValueNoise(x, y, s + o);
    x *= 2.03f;
    y *= 2.03f;
    amp *= 0.5f;
  }
  return v / 0.9375f;
}

// atan2 with |error| < 1e-5 rad (minimax polynomial on [0, 1], octant reduction). Azimuth bins
// have a one-bin margin, so this is more than enough.
float FastAtan2(float y, float x) {
  const float ax = std::abs(x), ay = std::abs(y);
  const float mx = std::max(ax, ay), mn = std::min(ax, ay);
  if (mx == 0.0f) return 0.0f;
  const float a = mn / mx, s = a * a;
  float r = ((((-0.0134804f * s + 0.0574773f) * s - 0.1212391f) * s + 0.1956359f) * s - 0.3329946f) * s * a + a;
  if (ay > ax) r = 1.5707963f - r;
  if (x < 0) r = 3.1415927f - r;
  return y < 0 ? -r : r;
}

// Candidate object for the current frame.
struct Cand {
  int index;       // box index or -1 - tree index
  float d_min;     // nearest horizontal distance
  float el_max;    // highest elevation the object reaches
};

}  // namespace

Eigen::Vector3f SkyColour(const Eigen::Vector3f& d, const SkyLook& look) {
  const float el = std::asin(std::clamp(d.z(), -1.0f, 1.0f));
  // Gradient: horizon pale (BGR ~ 235,225,215), zenith deeper blue (~ 225,170,120).
  const float t = std::pow(std::max(0.0f, std::sin(el)), 0.6f);
  Eigen::Vector3f c = (1 - t) * Eigen::Vector3f(235, 225, 215) + t * Eigen::Vector3f(225, 165, 115);
  // Sun: disc and glow.
  const Eigen::Vector3f s(static_cast<float>(std::cos(look.sun_el_rad) * std::sin(look.sun_az_rad)),
                          static_cast<float>(std::cos(look.sun_el_rad) * std::cos(look.sun_az_rad)),
                          static_cast<float>(std::sin(look.sun_el_rad)));
  const float cs = d.dot(s);
  const float glow = std::pow(std::max(0.0f, cs), 64.0f) * 60.0f + (cs > 0.9996f ? 255.0f : 0.0f);
  c += Eigen::Vector3f(glow, glow, glow);
  // Clouds on a plane 2 km up, scaled per km; brighter white-grey puffs.
  if (d.z() > 0.02f && look.cloud_cover > 0) {
    const float k = 2.0f / d.z();
    const float n = Fbm(d.x() * k * 0.9f + 11.3f, d.y() * k * 0.9f - 4.1f, 77u);
    const float thr = 1.0f - static_cast<float>(look.cloud_cover);
    if (n > thr - 0.08f) {
      const float a = std::clamp((n - (thr - 0.08f)) / 0.16f, 0.0f, 1.0f) * 0.85f;
      const float shade = 215.0f + 35.0f * Fbm(d.x() * k * 3.0f, d.y() * k * 3.0f, 91u);
      c = (1 - a) * c + a * Eigen::Vector3f(shade, shade, shade);
    }
  }
  return c.cwiseMin(255.0f);
}

std::unique_ptr<SkyRenderer> SkyRenderer::Create(const World& world, const dataset::CameraIntrinsics& K,
                                                 const SkyLook& look, std::string* error) {
  camera::CameraParams p;
  p.model = K.model == "kannala_brandt" ? camera::CameraModelType::kKannalaBrandt
                                        : camera::CameraModelType::kPinholeRadtan;
  p.width = K.width;
  p.height = K.height;
  p.fx = K.fx, p.fy = K.fy, p.cx = K.cx, p.cy = K.cy, p.alpha = K.alpha;
  for (int i = 0; i < 4; ++i) p.dist[i] = K.k[i];
  p.fov_deg = K.fov_deg;
  auto model = camera::MakeCameraModel(p, error);
  if (!model) return nullptr;
  std::unique_ptr<SkyRenderer> r(new SkyRenderer(world, look));
  r->w_ = K.width;
  r->h_ = K.height;
  r->rays_c_.assign(static_cast<size_t>(r->w_) * r->h_, Eigen::Vector3f::Zero());
  r->vignette_.assign(r->rays_c_.size(), 0.0f);
  r->dome_.assign(static_cast<size_t>(kDome) * kDome * 3, 0);
  for (int j = 0; j < kDome; ++j) {
    for (int i = 0; i < kDome; ++i) {
      const float sx = (i + 0.5f) / kDome * 2 - 1, sy = (j + 0.5f) / kDome * 2 - 1;
      const float q = sx * sx + sy * sy;
      if (q > 1.0f) continue;
      // Inverse stereographic projection from the disk to the upper hemisphere.
      const Eigen::Vector3f d(2 * sx / (1 + q), 2 * sy / (1 + q), (1 - q) / (1 + q));
      const Eigen::Vector3f c = SkyColour(d, look);
      for (int ch = 0; ch < 3; ++ch)
        r->dome_[(static_cast<size_t>(j) * kDome + i) * 3 + ch] = static_cast<uint8_t>(std::lround(c[ch]));
    }
  }
  const double theta_max = model->MaxIncidenceRad();
  for (int v = 0; v < r->h_; ++v) {
    for (int u = 0; u < r->w_; ++u) {
      Eigen::Vector3d ray;
      if (!model->Unproject(Eigen::Vector2d(u, v), &ray)) continue;
      const double theta = std::atan2(ray.head<2>().norm(), ray.z());
      if (theta > theta_max) continue;
      const size_t i = static_cast<size_t>(v) * r->w_ + u;
      r->rays_c_[i] = ray.cast<float>();
      // Natural vignetting of a fisheye: ~cos(theta/2)^2, kept mild.
      const float c = static_cast<float>(std::cos(theta / 2));
      r->vignette_[i] = 0.55f + 0.45f * c * c;
    }
  }
  return r;
}

void SkyRenderer::Render(const Eigen::Isometry3d& T_w_c, uint64_t frame_seed, cv::Mat* bgr, cv::Mat* mask) const {
  bgr->create(h_, w_, CV_8UC3);
  mask->create(h_, w_, CV_8UC1);
  const Eigen::Matrix3f R = T_w_c.linear().cast<float>();
  const Eigen::Vector3d o = T_w_c.translation();
  // Bin the objects within 400 m by azimuth.
  constexpr int kBins = 1024;
  constexpr double kRange = 400.0;
  std::vector<std::vector<Cand>> bins(kBins);
  auto add = [&](int index, double x0, double y0, double x1, double y1, double z_top) {
    // Nearest horizontal distance from the camera to the footprint (rectangle).
    const double dx = std::max({x0 - o.x(), 0.0, o.x() - x1}), dy = std::max({y0 - o.y(), 0.0, o.y() - y1});
    const double d = std::hypot(dx, dy);
    if (d > kRange || z_top <= o.z()) return;
    const double el_max_rad = std::atan2(z_top - o.z(), std::max(d, 0.01));
    const float el_max = static_cast<float>(std::sin(el_max_rad));  // compared with d.z() = sin(el)
    if (d < 0.01) {  // camera above/inside the footprint: every azimuth
      for (auto& b : bins) b.push_back({index, 0.0f, el_max});
      return;
    }
    double amin = 1e9, amax = -1e9;
    const double ref = std::atan2(0.5 * (x0 + x1) - o.x(), 0.5 * (y0 + y1) - o.y());
    for (double cx : {x0, x1})
      for (double cy : {y0, y1}) {
        double a = std::atan2(cx - o.x(), cy - o.y()) - ref;
        while (a > M_PI) a -= 2 * M_PI;
        while (a < -M_PI) a += 2 * M_PI;
        amin = std::min(amin, a);
        amax = std::max(amax, a);
      }
    const int b0 = static_cast<int>(std::floor((ref + amin) / (2 * M_PI) * kBins)) - 1;
    const int b1 = static_cast<int>(std::floor((ref + amax) / (2 * M_PI) * kBins)) + 1;
    for (int b = b0; b <= b1; ++b) bins[((b % kBins) + kBins) % kBins].push_back({index, static_cast<float>(d), el_max});
  };
  const auto& boxes = world_.boxes();
  const auto& trees = world_.trees();
  for (size_t k = 0; k < boxes.size(); ++k)
    add(static_cast<int>(k), boxes[k].lo.x(), boxes[k].lo.y(), boxes[k].hi.x(), boxes[k].hi.y(), boxes[k].hi.z());
  for (size_t k = 0; k < trees.size(); ++k) {
    const auto& t = trees[k];
    add(-1 - static_cast<int>(k), t.c.x() - t.radius, t.c.y() - t.radius, t.c.x() + t.radius, t.c.y() + t.radius,
        t.z_hi);
  }
  for (auto& b : bins) std::sort(b.begin(), b.end(), [](const Cand& a, const Cand& c) { return a.d_min < c.d_min; });

  const Eigen::Vector3f sun(static_cast<float>(std::cos(look_.sun_el_rad) * std::sin(look_.sun_az_rad)),
                            static_cast<float>(std::cos(look_.sun_el_rad) * std::cos(look_.sun_az_rad)),
                            static_cast<float>(std::sin(look_.sun_el_rad)));
  Rng noise(frame_seed, static_cast<uint64_t>(RngStream::kSky));
  for (int v = 0; v < h_; ++v) {
    uint8_t* prow = bgr->ptr<uint8_t>(v);
    uint8_t* mrow = mask->ptr<uint8_t>(v);
    for (int u = 0; u < w_; ++u) {
      const size_t i = static_cast<size_t>(v) * w_ + u;
      const Eigen::Vector3f& rc = rays_c_[i];
      if (rc.isZero()) {
        prow[3 * u] = prow[3 * u + 1] = prow[3 * u + 2] = 0;
        mrow[u] = 0;
        continue;
      }
      const Eigen::Vector3f d = R * rc;
      Eigen::Vector3f col;
      bool sky = false;
      if (d.z() <= 0.0f) {
        col = Eigen::Vector3f(70, 72, 75);  // asphalt / ground below the horizon
      } else {
        const float el = d.z();  // sin(elevation), compared with Cand::el_max (also a sine)
        float az = FastAtan2(d.x(), d.y());
        if (az < 0) az += 2 * kPiF;
        const int b = std::min(kBins - 1, static_cast<int>(az / (2 * kPiF) * kBins));
        double best = 1e18;
        RayHit hit;
        bool found = false;
        const Eigen::Vector3d dd = d.cast<double>();
        const double horiz = std::max(1e-6, std::sqrt(std::max(0.0, 1.0 - dd.z() * dd.z())));
        for (const Cand& c : bins[b]) {
          if (el > c.el_max + 1e-4f) continue;
          if (c.d_min / horiz > best) break;  // sorted by distance: nothing nearer remains
          double t;
          Eigen::Vector3d n;
          if (c.index >= 0) {
            if (World::RayBox(o, dd, boxes[c.index], best, &t, &n, 1e-6)) {
              best = t;
              found = true;
              hit = {t, boxes[c.index].kind, c.index, n};
            }
          } else if (World::RayTree(o, dd, trees[-1 - c.index], best, &t, &n, 1e-6)) {
            best = t;
            found = true;
            hit = {t, ObjectKind::kTree, -1 - c.index, n};
          }
        }
        if (!found && world_.BelowSkyline(dd)) {
          // Distant skyline: hazy silhouettes, darker towards the ground.
          const float k = 1.0f / (1.0f + d.z());
          const int i_d = std::clamp(static_cast<int>((d.x() * k + 1) * 0.5f * kDome), 0, kDome - 1);
          const int j_d = std::clamp(static_cast<int>((d.y() * k + 1) * 0.5f * kDome), 0, kDome - 1);
          const uint8_t* dc = &dome_[(static_cast<size_t>(j_d) * kDome + i_d) * 3];
          const float haze = 0.45f + 0.1f * ValueNoise(az * 60.0f, d.z() * 200.0f, 5u);
          col = haze * Eigen::Vector3f(dc[0], dc[1], dc[2]);
        } else if (!found) {
          sky = true;
          const float k = 1.0f / (1.0f + d.z());
          const int i_d = std::clamp(static_cast<int>((d.x() * k + 1) * 0.5f * kDome), 0, kDome - 1);
          const int j_d = std::clamp(static_cast<int>((d.y() * k + 1) * 0.5f * kDome), 0, kDome - 1);
          const uint8_t* dc = &dome_[(static_cast<size_t>(j_d) * kDome + i_d) * 3];
          col = Eigen::Vector3f(dc[0], dc[1], dc[2]);
        } else {
          const Eigen::Vector3d p = o + best * dd;
          const float lit = 0.55f + 0.45f * std::max(0.0f, hit.normal.cast<float>().dot(sun));
          if (hit.kind == ObjectKind::kTree) {
            const uint32_t s = trees[hit.index].texture_seed;
            const float n = Fbm(static_cast<float>(p.x() * 2.5 + p.z() * 1.7), static_cast<float>(p.y() * 2.5 - p.z()), s);
            const float g = (0.45f + 0.9f * n) * lit;
            col = Eigen::Vector3f(35 * g, 80 * g, 45 * g);
          } else {
            const Box& bx = boxes[hit.index];
            // Facade coordinates: horizontal along the wall, and height.
            const int axis = std::abs(hit.normal.x()) > 0.5 ? 0 : (std::abs(hit.normal.y()) > 0.5 ? 1 : 2);
            const double s_h = axis == 0 ? p.y() : p.x();
            float base = 255.0f * bx.albedo * 0.55f;
            if (hit.kind == ObjectKind::kBuilding && axis < 2) {
              const double fs = std::fmod(std::abs(s_h - bx.lo[1 - axis]), 3.2), fz = std::fmod(p.z(), 3.0);
              const bool window = fs > 0.6 && fs < 2.4 && fz > 0.9 && fz < 2.3;
              if (window) base = 40.0f + 50.0f * Hash01(static_cast<int32_t>(s_h / 3.2), static_cast<int32_t>(p.z() / 3.0), bx.texture_seed);
            }
            const float grain = 0.85f + 0.3f * ValueNoise(static_cast<float>(s_h * 4), static_cast<float>(p.z() * 4), bx.texture_seed);
            const float g = base * grain * lit;
            col = hit.kind == ObjectKind::kStructure ? Eigen::Vector3f(g * 1.02f, g, g * 0.97f)
                                                     : Eigen::Vector3f(g * 0.95f, g, g * 1.05f);
          }
        }
      }
      col *= vignette_[i];
      const float nz = static_cast<float>(look_.noise_dn) *
                       (static_cast<float>(noise.Uniform()) + static_cast<float>(noise.Uniform()) - 1.0f) * 1.7320508f;
      for (int ch = 0; ch < 3; ++ch) prow[3 * u + ch] = static_cast<uint8_t>(std::clamp(col[ch] + nz, 0.0f, 255.0f));
      mrow[u] = sky ? 255 : 0;
    }
  }
}

namespace {

class SkyHook final : public SensorHook {
 public:
  SkyHook(const SensorContext& ctx, std::unique_ptr<SkyRenderer> r) : ctx_(ctx), renderer_(std::move(r)) {}
  bool Step(TimeNs t_ns, std::string* error) override {
    const double ts = NsToSec(t_ns - ctx_.info.t_start_ns);
    const TrajectoryState st = ctx_.traj.At(ts);
    Eigen::Isometry3d T_w_b = Eigen::Isometry3d::Identity();
    T_w_b.linear() = st.q_w_b.toRotationMatrix();
    T_w_b.translation() = st.p_w;
    renderer_->Render(T_w_b * ctx_.info.sky.T_b_c, ctx_.opt.seed * 1000003ULL + static_cast<uint64_t>(t_ns), &img_,
                      &mask_);
    namespace fs = std::filesystem;
    const std::string name = dataset::StampedPngName(t_ns);
    return dataset::WritePng((fs::path(ctx_.opt.out_dir) / "sky" / name).string(), img_, error) &&
           dataset::WritePng((fs::path(ctx_.opt.out_dir) / "sky_gt" / name).string(), mask_, error);
  }
  bool Finish(std::string*) override { return true; }

 private:
  const SensorContext& ctx_;
  std::unique_ptr<SkyRenderer> renderer_;
  cv::Mat img_, mask_;
};

}  // namespace

std::unique_ptr<SensorHook> MakeSkyHook(const SensorContext& ctx, std::string* error) {
  namespace fs = std::filesystem;
  SkyLook look;
  Rng rng(ctx.opt.seed, static_cast<uint64_t>(RngStream::kSky) + 100);
  look.sun_az_rad = rng.Uniform(0, 2 * M_PI);
  look.sun_el_rad = rng.Uniform(0.5, 1.2);
  look.cloud_cover = rng.Uniform(0.15, 0.45);
  std::string why;
  auto r = SkyRenderer::Create(ctx.world, ctx.info.sky.intrinsics, look, &why);
  if (!r) {
    if (error) *error = "cameras.sky.intrinsics: " + why;
    return nullptr;
  }
  // Fresh image folders: stale images of an earlier run would mix with this one.
  for (const char* sub : {"sky", "sky_gt"}) {
    const fs::path dir = fs::path(ctx.opt.out_dir) / sub;
    std::error_code ec;
    if (fs::exists(dir, ec)) {
      for (const auto& e : fs::directory_iterator(dir, ec))
        if (e.path().extension() == ".png") fs::remove(e.path(), ec);
    }
    fs::create_directories(dir, ec);
    if (ec) {
      if (error) *error = dir.string() + ": " + ec.message();
      return nullptr;
    }
  }
  return std::make_unique<SkyHook>(ctx, std::move(r));
}

}  // namespace skygvins::sim
