#include "tools/sim/world.h"

#include "tools/sim/rng.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skygvins::sim {

void World::Finalize(double cell_m) {
  cell_ = cell_m;
  double xmin = 1e18, ymin = 1e18, xmax = -1e18, ymax = -1e18;
  max_z_ = 0;
  auto grow = [&](double x0, double y0, double x1, double y1) {
    xmin = std::min(xmin, x0);
    ymin = std::min(ymin, y0);
    xmax = std::max(xmax, x1);
    ymax = std::max(ymax, y1);
  };
  for (const auto& b : boxes_) {
    grow(b.lo.x(), b.lo.y(), b.hi.x(), b.hi.y());
    max_z_ = std::max(max_z_, b.hi.z());
  }
  for (const auto& t : trees_) {
    grow(t.c.x() - t.radius, t.c.y() - t.radius, t.c.x() + t.radius, t.c.y() + t.radius);
    max_z_ = std::max(max_z_, t.z_hi);
  }
  if (xmin > xmax) xmin = ymin = xmax = ymax = 0;
  x0_ = xmin - cell_;
  y0_ = ymin - cell_;
  nx_ = static_cast<int>(std::ceil((xmax - x0_) / cell_)) + 2;
  ny_ = static_cast<int>(std::ceil((ymax - y0_) / cell_)) + 2;
  cells_.assign(static_cast<size_t>(nx_) * ny_, {});
  auto insert = [&](double ax, double ay, double bx, double by, int id) {
    const int i0 = static_cast<int>((ax - x0_) / cell_), i1 = static_cast<int>((bx - x0_) / cell_);
    const int j0 = static_cast<int>((ay - y0_) / cell_), j1 = static_cast<int>((by - y0_) / cell_);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) cells_[CellIndex(i, j)].push_back(id);
  };
  for (size_t k = 0; k < boxes_.size(); ++k)
    insert(boxes_[k].lo.x(), boxes_[k].lo.y(), boxes_[k].hi.x(), boxes_[k].hi.y(), static_cast<int>(k));
  for (size_t k = 0; k < trees_.size(); ++k) {
    const auto& t = trees_[k];
    insert(t.c.x() - t.radius, t.c.y() - t.radius, t.c.x() + t.radius, t.c.y() + t.radius, -1 - static_cast<int>(k));
  }
  stamp_.assign(boxes_.size() + trees_.size(), 0);
  stamp_now_ = 0;
}

bool World::RayBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Box& b, double t_max, double* t,
                   Eigen::Vector3d* n, double t_min) {
  double t0 = t_min, t1 = t_max;
  int axis = -1;
  double sign = 0;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < b.lo[a] || o[a] > b.hi[a]) return false;
      continue;
    }
    const double inv = 1.0 / d[a];
    double ta = (b.lo[a] - o[a]) * inv, tb = (b.hi[a] - o[a]) * inv;
    double s = -1;  // entering through the lo face has normal -e_a
    if (ta > tb) {
      std::swap(ta, tb);
      s = 1;
    }
    if (ta > t0) {
      t0 = ta;
      axis = a;
      sign = s;
    }
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  if (axis < 0) return false;  // origin inside the box: not a surface hit
  *t = t0;
  if (n) {
    n->setZero();
    (*n)[axis] = sign;
  }
  return true;
}

bool World::RayTree(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Tree& tr, double t_max, double* t,
                    Eigen::Vector3d* n, double t_min) {
  // Vertical cylinder: side wall, then top and bottom caps.
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d bn = Eigen::Vector3d::Zero();
  const double ox = o.x() - tr.c.x(), oy = o.y() - tr.c.y();
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 1e-18) {
    const double b = ox * d.x() + oy * d.y();
    const double c = ox * ox + oy * oy - tr.radius * tr.radius;
    const double disc = b * b - a * c;
    if (disc >= 0) {
      const double sq = std::sqrt(disc);
      for (double ts : {(-b - sq) / a, (-b + sq) / a}) {
        if (ts <= t_min || ts > t_max) continue;
        const double z = o.z() + ts * d.z();
        if (z >= tr.z_lo && z <= tr.z_hi && c > 0 && ts < best) {
          best = ts;
          bn = Eigen::Vector3d(ox + ts * d.x(), oy + ts * d.y(), 0).normalized();
        }
        break;  // only the entering root matters from outside
      }
    }
  }
  if (std::abs(d.z()) > 1e-15) {
    for (double zc : {tr.z_lo, tr.z_hi}) {
      const double ts = (zc - o.z()) / d.z();
      if (ts <= t_min || ts > t_max || ts >= best) continue;
      const double x = ox + ts * d.x(), y = oy + ts * d.y();
      if (x * x + y * y <= tr.radius * tr.radius) {
        best = ts;
        bn = Eigen::Vector3d(0, 0, zc == tr.z_lo ? -1 : 1);
      }
    }
  }
  if (!std::isfinite(best)) return false;
  *t = best;
  if (n) *n = bn;
  return true;
}

bool World::Cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, RayHit* hit, double t_min) const {
  if (cells_.empty()) return false;
  // Clip t_max where the ray leaves the height band [0, max_z] of the objects.
  if (d.z() > 1e-12) t_max = std::min(t_max, (max_z_ - o.z()) / d.z() + 1e-9);
  if (d.z() < -1e-12 && o.z() > max_z_) t_min = std::max(t_min, (max_z_ - o.z()) / d.z() - 1e-9);
  if (t_max <= t_min) return false;
  if (++stamp_now_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    stamp_now_ = 1;
  }
  // Clip to the grid rectangle, then walk the cells the horizontal projection crosses (2-D DDA).
  const double gx1 = x0_ + nx_ * cell_, gy1 = y0_ + ny_ * cell_;
  for (int a = 0; a < 2; ++a) {
    const double lo = a == 0 ? x0_ : y0_, hi = a == 0 ? gx1 : gy1;
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < lo || o[a] > hi) return false;
      continue;
    }
    double ta = (lo - o[a]) / d[a], tb = (hi - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t_min = std::max(t_min, ta);
    t_max = std::min(t_max, tb);
  }
  if (t_max <= t_min) return false;
  double best = t_max;
  bool found = false;
  const double px = (o.x() + t_min * d.x() - x0_) / cell_, py = (o.y() + t_min * d.y() - y0_) / cell_;
  int ix = std::clamp(static_cast<int>(std::floor(px)), 0, nx_ - 1);
  int iy = std::clamp(static_cast<int>(std::floor(py)), 0, ny_ - 1);
  const double hx = d.x(), hy = d.y();
  const int sx = hx > 0 ? 1 : -1, sy = hy > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double dtx = std::abs(hx) > 1e-15 ? cell_ / std::abs(hx) : inf;
  const double dty = std::abs(hy) > 1e-15 ? cell_ / std::abs(hy) : inf;
  double tx = std::abs(hx) > 1e-15 ? t_min + ((hx > 0 ? (ix + 1 - px) : (px - ix)) * cell_) / std::abs(hx) : inf;
  double ty = std::abs(hy) > 1e-15 ? t_min + ((hy > 0 ? (iy + 1 - py) : (py - iy)) * cell_) / std::abs(hy) : inf;
  double t_cell_start = t_min;
  while (t_cell_start <= best && ix >= 0 && iy >= 0 && ix < nx_ && iy < ny_) {
    for (int id : cells_[CellIndex(ix, iy)]) {
      const size_t slot = id >= 0 ? static_cast<size_t>(id) : boxes_.size() + static_cast<size_t>(-1 - id);
      if (stamp_[slot] == stamp_now_) continue;
      stamp_[slot] = stamp_now_;
      double t;
      Eigen::Vector3d n;
      if (id >= 0) {
        if (RayBox(o, d, boxes_[id], best, &t, &n, t_min)) {
          best = t;
          found = true;
          if (hit) *hit = {t, boxes_[id].kind, id, n};
        }
      } else if (RayTree(o, d, trees_[-1 - id], best, &t, &n, t_min)) {
        best = t;
        found = true;
        if (hit) *hit = {t, ObjectKind::kTree, -1 - id, n};
      }
    }
    if (tx < ty) {
      t_cell_start = tx;
      tx += dtx;
      ix += sx;
    } else {
      t_cell_start = ty;
      ty += dty;
      iy += sy;
    }
    if (t_cell_start == inf) break;
  }
  return found;
}

void World::SetSkyline(uint64_t seed, double base_deg, double amp_deg) {
  Rng rng(seed, 0x5C71);
  // Smooth periodic profile: sum of a few random harmonics, normalised to [0, 1].
  double a[6], ph[6];
  for (int k = 0; k < 6; ++k) {
    a[k] = rng.Uniform(0.3, 1.0) / (k + 1);
    ph[k] = rng.Uniform(0, 6.283185307179586);
  }
  std::vector<double> v(360);
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < 360; ++i) {
    const double az = i * 3.141592653589793 / 180;
    double x = 0;
    for (int k = 0; k < 6; ++k) x += a[k] * std::sin((3 * k + 2) * az + ph[k]);
    x += 0.25 * rng.Uniform(-1, 1);  // small building-scale jitter
    v[i] = x;
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  skyline_.resize(360);
  for (int i = 0; i < 360; ++i) skyline_[i] = (base_deg + amp_deg * (v[i] - lo) / (hi - lo)) * 3.141592653589793 / 180;
}

double World::SkylineElevation(double az) const {
  if (skyline_.empty()) return 0;
  double deg = az * 180 / 3.141592653589793;
  deg = std::fmod(deg, 360.0);
  if (deg < 0) deg += 360;
  const int i = static_cast<int>(deg) % 360;
  const double f = deg - std::floor(deg);
  return skyline_[i] * (1 - f) + skyline_[(i + 1) % 360] * f;
}

bool World::BelowSkyline(const Eigen::Vector3d& d) const {
  if (skyline_.empty()) return false;
  const double el = std::asin(std::clamp(d.z(), -1.0, 1.0));
  return el < SkylineElevation(std::atan2(d.x(), d.y()));
}

void World::FacadesNear(const Eigen::Vector3d& p, double max_dist, std::vector<Facade>* out) const {
  out->clear();
  const int i0 = std::max(0, static_cast<int>((p.x() - max_dist - x0_) / cell_));
  const int i1 = std::min(nx_ - 1, static_cast<int>((p.x() + max_dist - x0_) / cell_));
  const int j0 = std::max(0, static_cast<int>((p.y() - max_dist - y0_) / cell_));
  const int j1 = std::min(ny_ - 1, static_cast<int>((p.y() + max_dist - y0_) / cell_));
  if (++stamp_now_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    stamp_now_ = 1;
  }
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      for (int id : cells_[CellIndex(i, j)]) {
        if (id < 0 || stamp_[id] == stamp_now_) continue;
        stamp_[id] = stamp_now_;
        const Box& b = boxes_[id];
        if (b.kind != ObjectKind::kBuilding) continue;
        for (int axis = 0; axis < 2; ++axis) {
          const int other = 1 - axis;
          for (int s : {-1, 1}) {
            const double coord = s < 0 ? b.lo[axis] : b.hi[axis];
            const double dist = (p[axis] - coord) * s;  // > 0: p is in front of the facade
            if (dist <= 0 || dist > max_dist) continue;
            out->push_back({id, axis, coord, s, b.lo[other], b.hi[other], b.lo.z(), b.hi.z()});
          }
        }
      }
    }
  }
}

}  // namespace skygvins::sim
