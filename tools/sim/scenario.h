#pragma once
// Scenarios mirroring the paper's sequences (Yin et al., sec. 4.3):
//   street01  dense urban blocks, trees along the sidewalks
//   street02  deep, narrow canyon (tall buildings): heavy NLOS
//   street03  wide open road, low buildings set far back
//   bridge01  elevated bridge driven back and forth, open sky
// Every route starts with a straight segment in the open (no buildings within ~40 m) so
// GNSS-VIO initialization can succeed, as in the paper.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tools/sim/world.h"

namespace skygvins::sim {

struct ScenarioParams {
  std::string name;
  // City grid: roads every `pitch_m` along x and y (block = pitch - road width).
  double pitch_m = 80, road_width_m = 16;
  int blocks_x = 6, blocks_y = 6;  // extent of the built area the route stays in
  double building_min_h = 10, building_max_h = 40;
  double building_min_w = 14, building_max_w = 30;  // footprint edge along the street
  double setback_m = 2;        // from the road edge (sidewalk)
  double gap_prob = 0.1;       // chance a lot stays empty
  double tree_spacing_m = 0;   // 0: no street trees
  double tree_radius_m = 2.5, tree_z_lo = 3, tree_z_hi = 8;
  double open_start_m = 60;    // straight run in the open before the city
  double speed_mps = 2.0;
  bool bridge = false;
  double skyline_base_deg = 2, skyline_amp_deg = 4;  // distant skyline beyond the modelled area
};

// Known scenario names; false if unknown.
bool GetScenario(const std::string& name, ScenarioParams* out);
std::vector<std::string> ScenarioNames();

// A polyline route with heights (the trajectory smooths its corners).
struct Route {
  std::vector<Eigen::Vector3d> waypoints;
};

// Builds the world and a route at least `length_m` long, deterministic in (params, seed).
void BuildScenario(const ScenarioParams& p, uint64_t seed, double length_m, World* world, Route* route);

}  // namespace skygvins::sim
