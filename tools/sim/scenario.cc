#include "tools/sim/scenario.h"

#include <algorithm>
#include <cmath>

#include "tools/sim/rng.h"

namespace skygvins::sim {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
// Height of the body origin above the road surface (IMU on a small ground robot).
constexpr double kBodyHeight = 0.5;

void BuildCity(const ScenarioParams& p, Rng& rng, World* w) {
  const double P = p.pitch_m, half = p.road_width_m / 2;
  const int j_lo = -p.blocks_y / 2, j_hi = j_lo + p.blocks_y;
  // Blocks [i, i+1] x [j, j+1] of the road grid, plus one ring of blocks around for context.
  for (int i = -1; i <= p.blocks_x; ++i) {
    for (int j = j_lo - 1; j <= j_hi; ++j) {
      const double bx0 = i * P + half + p.setback_m, bx1 = (i + 1) * P - half - p.setback_m;
      const double by0 = j * P + half + p.setback_m, by1 = (j + 1) * P - half - p.setback_m;
      if (bx1 < 0 - half) continue;  // west of x = 0 is the open start area
      // Cut the block into lots along x and y.
      std::vector<double> xs{bx0}, ys{by0};
      while (xs.back() < bx1) xs.push_back(xs.back() + rng.Uniform(p.building_min_w, p.building_max_w));
      xs.back() = bx1;
      if (xs.size() > 2 && xs[xs.size() - 1] - xs[xs.size() - 2] < p.building_min_w * 0.5) xs.erase(xs.end() - 2);
      while (ys.back() < by1) ys.push_back(ys.back() + rng.Uniform(p.building_min_w, p.building_max_w));
      ys.back() = by1;
      if (ys.size() > 2 && ys[ys.size() - 1] - ys[ys.size() - 2] < p.building_min_w * 0.5) ys.erase(ys.end() - 2);
      for (size_t a = 0; a + 1 < xs.size(); ++a) {
        for (size_t b = 0; b + 1 < ys.size(); ++b) {
          if (rng.Bernoulli(p.gap_prob)) continue;
          Box box;
          const double inset = rng.Uniform(0.0, 1.5);
          box.lo = Eigen::Vector3d(xs[a] + (a ? inset : 0), ys[b] + (b ? inset : 0), 0);
          box.hi = Eigen::Vector3d(xs[a + 1] - (a + 2 < xs.size() ? inset : 0),
                                   ys[b + 1] - (b + 2 < ys.size() ? inset : 0), 0);
          // Heights skewed towards the lower half (few towers), quantised to 3 m storeys.
          const double u = rng.Uniform();
          const double h = p.building_min_h + (p.building_max_h - p.building_min_h) * u * u;
          box.hi.z() = std::max(3.0, std::round(h / 3.0) * 3.0);
          box.kind = ObjectKind::kBuilding;
          box.albedo = static_cast<float>(rng.Uniform(0.25, 0.6));
          box.texture_seed = static_cast<uint32_t>(rng.NextU64());
          if (box.hi.x() - box.lo.x() > 3 && box.hi.y() - box.lo.y() > 3) w->AddBox(box);
        }
      }
    }
  }
  // The open start area west of x = 0: a few kiosks and parked vans (low, for camera features).
  for (int k = 0; k < 10; ++k) {
    const double side = k % 2 ? 1.0 : -1.0;
    const double x = -p.open_start_m - 10 + k * (p.open_start_m / 10.0) + rng.Uniform(-2, 2);
    const double y = side * (half + rng.Uniform(2.0, 12.0));
    Box b{{x, y - 1.2, 0}, {x + rng.Uniform(2.5, 5), y + 1.2, rng.Uniform(1.8, 3.2)}, ObjectKind::kStructure,
          static_cast<float>(rng.Uniform(0.3, 0.7)), static_cast<uint32_t>(rng.NextU64())};
    w->AddBox(b);
  }
  if (p.tree_spacing_m <= 0) return;
  // Street trees on both curbs of every road segment, away from intersections.
  auto plant_row = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const Eigen::Vector2d dir = (b - a).normalized();
    const double len = (b - a).norm();
    for (double s = p.road_width_m; s < len - p.road_width_m; s += p.tree_spacing_m * rng.Uniform(0.8, 1.2)) {
      if (rng.Bernoulli(0.2)) continue;
      Tree t;
      t.c = a + dir * s;
      t.radius = p.tree_radius_m * rng.Uniform(0.8, 1.2);
      t.z_lo = p.tree_z_lo * rng.Uniform(0.9, 1.1);
      t.z_hi = p.tree_z_hi * rng.Uniform(0.85, 1.15);
      t.texture_seed = static_cast<uint32_t>(rng.NextU64());
      w->AddTree(t);
    }
  };
  for (int i = 0; i <= p.blocks_x; ++i) {
    for (int j = j_lo; j < j_hi; ++j) {
      for (double side : {-1.0, 1.0}) {  // road along y at x = iP
        const double x = i * P + side * (half + 0.5);
        plant_row({x, j * P}, {x, (j + 1) * P});
      }
    }
  }
  for (int j = j_lo; j <= j_hi; ++j) {
    for (int i = 0; i < p.blocks_x; ++i) {
      for (double side : {-1.0, 1.0}) {  // road along x at y = jP
        const double y = j * P + side * (half + 0.5);
        plant_row({i * P, y}, {(i + 1) * P, y});
      }
    }
  }
}

void CityRoute(const ScenarioParams& p, Rng& rng, double length_m, Route* r) {
  const double P = p.pitch_m;
  const int j_lo = -p.blocks_y / 2, j_hi = j_lo + p.blocks_y;
  r->waypoints.push_back({-p.open_start_m, 0, kBodyHeight});
  int i = 0, j = 0, di = 1, dj = 0;
  double len = p.open_start_m;
  r->waypoints.push_back({0, 0, kBodyHeight});
  while (len < length_m) {
    // Options at the intersection: straight, left, right (never a U-turn), inside the grid.
    struct Opt {
      int di, dj;
      double w;
    };
    const Opt opts[3] = {{di, dj, 0.5}, {-dj, di, 0.25}, {dj, -di, 0.25}};
    double total = 0;
    bool ok[3];
    for (int k = 0; k < 3; ++k) {
      const int ni = i + opts[k].di, nj = j + opts[k].dj;
      ok[k] = ni >= 0 && ni <= p.blocks_x && nj >= j_lo && nj <= j_hi;
      if (ok[k]) total += opts[k].w;
    }
    int pick = -1;
    if (total > 0) {
      double u = rng.Uniform() * total;
      for (int k = 0; k < 3; ++k) {
        if (!ok[k]) continue;
        pick = k;
        if ((u -= opts[k].w) < 0) break;
      }
    }
    if (pick < 0) {  // dead end (cannot happen on a full grid), turn around
      di = -di;
      dj = -dj;
    } else {
      di = opts[pick].di;
      dj = opts[pick].dj;
    }
    i += di;
    j += dj;
    r->waypoints.push_back({i * P, j * P, kBodyHeight});
    len += P;
  }
}

void BuildBridge(const ScenarioParams& p, Rng& rng, double length_m, World* w, Route* r) {
  // Deck 10 m above the ground from x = 60 to 300 m, ramps of 60 m at each end, two pylons.
  const double deck_z = 10.0, x_ramp0 = 0, x_deck0 = 60, x_deck1 = 300, x_ramp1 = 360;
  // The deck slab stops 8 m short of each ramp, where the rounded vertical curve of the road
  // begins: the ramps are not modelled as geometry, and a slab edge at the slope break would
  // hide the descending road (and everything beyond) from the forward camera, leaving it
  // nothing to track for seconds, which no real bridge end does.
  w->AddBox({{x_deck0 + 8, -7, deck_z - 0.8}, {x_deck1 - 8, 7, deck_z}, ObjectKind::kStructure, 0.55f, 1});
  for (double x : {140.0, 220.0}) w->AddBox({{x - 1.0, -0.8, 0}, {x + 1.0, 0.8, 48}, ObjectKind::kStructure, 0.6f, 2});
  // Railings (1.1 m) along both deck edges, in 10 m panels.
  for (double x = x_deck0; x < x_deck1; x += 10)
    for (double y : {-7.0, 6.7}) w->AddBox({{x, y, deck_z}, {x + 9.5, y + 0.3, deck_z + 1.1}, ObjectKind::kStructure, 0.5f, 3});
  // Lamp posts every 20 m on both edges.
  for (double x = x_deck0 + 5; x < x_deck1; x += 20)
    for (double y : {-7.2, 6.9}) w->AddBox({{x, y, deck_z}, {x + 0.3, y + 0.3, deck_z + 7}, ObjectKind::kStructure, 0.4f, 4});
  // Low buildings on both banks, far from the bridge.
  for (double side : {-1.0, 1.0}) {
    for (double x = -60; x < 420; x += rng.Uniform(25, 45)) {
      Box b;
      const double y0 = side * rng.Uniform(70, 90);
      b.lo = Eigen::Vector3d(x, std::min(y0, y0 + side * 20), 0);
      b.hi = Eigen::Vector3d(x + rng.Uniform(15, 25), std::max(y0, y0 + side * 20), std::round(rng.Uniform(9, 24) / 3) * 3);
      b.kind = ObjectKind::kBuilding;
      b.albedo = static_cast<float>(rng.Uniform(0.3, 0.6));
      b.texture_seed = static_cast<uint32_t>(rng.NextU64());
      w->AddBox(b);
    }
  }
  auto z_at = [&](double x) {
    if (x <= x_ramp0 || x >= x_ramp1) return kBodyHeight;
    if (x < x_deck0) return kBodyHeight + deck_z * (x - x_ramp0) / (x_deck0 - x_ramp0);
    if (x > x_deck1) return kBodyHeight + deck_z * (x_ramp1 - x) / (x_ramp1 - x_deck1);
    return kBodyHeight + deck_z;
  };
  const double xs_east[] = {x_ramp0, x_deck0, x_deck1, x_ramp1};
  auto& wp = r->waypoints;
  wp.push_back({-p.open_start_m, -3, kBodyHeight});
  double len = 0;
  while (len < length_m) {
    for (double x : xs_east) wp.push_back({x, -3, z_at(x)});
    // Teardrop turn on the ground east of the bridge.
    wp.push_back({385, -8, kBodyHeight});
    wp.push_back({405, 0, kBodyHeight});
    wp.push_back({385, 8, kBodyHeight});
    for (int k = 3; k >= 0; --k) wp.push_back({xs_east[k], 3, z_at(xs_east[k])});
    wp.push_back({-25, 8, kBodyHeight});
    wp.push_back({-45, 0, kBodyHeight});
    wp.push_back({-25, -8, kBodyHeight});
    len += 2 * (x_ramp1 + 45) + 100;
  }
}

}  // namespace

std::vector<std::string> ScenarioNames() { return {"street01", "street02", "street03", "bridge01"}; }

bool GetScenario(const std::string& name, ScenarioParams* out) {
  ScenarioParams p;
  p.name = name;
  if (name == "street01") {  // dense urban, trees and buildings
    p.pitch_m = 75, p.road_width_m = 14, p.blocks_x = 6, p.blocks_y = 6;
    p.building_min_h = 9, p.building_max_h = 60, p.setback_m = 4, p.gap_prob = 0.12;
    p.tree_spacing_m = 9, p.tree_radius_m = 2.8, p.tree_z_lo = 3.0, p.tree_z_hi = 9.0;
    p.open_start_m = 50, p.speed_mps = 2.0, p.skyline_base_deg = 3, p.skyline_amp_deg = 5;
  } else if (name == "street02") {  // deep canyon
    p.pitch_m = 60, p.road_width_m = 12, p.blocks_x = 6, p.blocks_y = 6;
    p.building_min_h = 30, p.building_max_h = 110, p.building_min_w = 12, p.building_max_w = 24;
    p.setback_m = 1.5, p.gap_prob = 0.03, p.tree_spacing_m = 14, p.tree_radius_m = 2.2;
    p.tree_z_lo = 3.0, p.tree_z_hi = 7.0, p.open_start_m = 50, p.speed_mps = 1.8;
    p.skyline_base_deg = 4, p.skyline_amp_deg = 8;
  } else if (name == "street03") {  // wide open road
    p.pitch_m = 140, p.road_width_m = 44, p.blocks_x = 4, p.blocks_y = 4;
    p.building_min_h = 6, p.building_max_h = 18, p.building_min_w = 18, p.building_max_w = 40;
    p.setback_m = 14, p.gap_prob = 0.35, p.tree_spacing_m = 30, p.tree_radius_m = 2.0;
    p.tree_z_lo = 2.5, p.tree_z_hi = 6.0, p.open_start_m = 60, p.speed_mps = 2.5;
  } else if (name == "bridge01") {  // elevated bridge, back and forth
    p.bridge = true, p.open_start_m = 60, p.speed_mps = 2.2, p.skyline_base_deg = 1.5, p.skyline_amp_deg = 3;
  } else {
    return false;
  }
  *out = p;
  return true;
}

void BuildScenario(const ScenarioParams& p, uint64_t seed, double length_m, World* world, Route* route) {
  Rng world_rng(seed, static_cast<uint64_t>(RngStream::kWorld));
  Rng route_rng(seed, static_cast<uint64_t>(RngStream::kRoute));
  route->waypoints.clear();
  if (p.bridge) {
    BuildBridge(p, world_rng, length_m, world, route);
  } else {
    BuildCity(p, world_rng, world);
    CityRoute(p, route_rng, length_m, route);
  }
  world->SetSkyline(seed, p.skyline_base_deg, p.skyline_amp_deg);
  world->Finalize();
}

}  // namespace skygvins::sim
