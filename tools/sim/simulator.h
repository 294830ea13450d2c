#pragma once
// Writes one complete dataset folder (proto/dataset.md) for a scenario and seed.
// Same options => byte-identical files.
#include <cstdint>
#include <functional>
#include <string>

#include "estimator/common/time.h"
#include "tools/dataset/dataset_info.h"

namespace skygvins::sim {

struct SimOptions {
  std::string scenario = "street01";
  uint64_t seed = 1;
  double duration_s = 120;
  std::string out_dir;
  std::string nav_file;       // empty: nominal constellations; else real broadcast orbits (--nav)
  double imu_rate_hz = 200;
  double camera_rate_hz = 10;
  double sky_rate_hz = 1;
  double gnss_rate_hz = 10;
  bool write_sky = true;
  bool write_gnss = true;
  bool noiseless = false;     // no sensor noise or biases (consistency tests)
  // Also render forward-camera images (cam0/data/<t_ns>.png + cam0/data.csv; tools/sim/forward_render.h).
  // Off by default (about 150 kB per frame); every other output is the same with or without them.
  bool forward_images = false;
  // GPS time of the first sample: default 2024-06-03 02:00:00 GPST (week 2317, tow 93600).
  TimeNs t_start_ns = (2317LL * 604800 + 93600) * 1'000'000'000LL;
  double anchor_lat_deg = 31.03, anchor_lon_deg = 121.44, anchor_height_m = 10.0;
  // Called with the fraction done (0..1) about every 5 %.
  std::function<void(double fraction, const std::string& what)> progress;
};

// Returns false with *error set (naming the option or file) on failure.
bool RunSimulation(const SimOptions& opt, std::string* error);

// The dataset.yaml content RunSimulation writes for these options (sensor layout and defaults).
dataset::DatasetInfo MakeDatasetInfo(const SimOptions& opt);

}  // namespace skygvins::sim
