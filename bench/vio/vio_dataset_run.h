#pragma once
// Runs the VIO estimator over a loaded dataset folder (tracks + IMU) as fast as it can and
// scores it against the ground truth. Used by the vio_run bench tool and the fixture test.
#include <string>
#include <vector>

#include "estimator/vio/vio_estimator.h"
#include "tools/dataset/dataset.h"

namespace skygvins::vio_bench {

struct RunConfig {
  double max_seconds = 0.0;  // 0: whole dataset
  bool use_images = false;   // not supported by the simulator yet (tracks only)
  // "key=value" overrides of VioOptions applied after dataset.yaml (see ApplyOverride).
  std::vector<std::string> overrides;
};

struct RunReport {
  bool ok = false;
  std::string error;
  std::vector<dataset::StampedPose> trajectory;  // newest window state after every frame
  std::vector<vio::WindowState> states;          // the same states with velocity and biases
  std::vector<double> tilt_sigma_deg;  // per state: roll/pitch 1-sigma the window claims (LatestPose)
  std::vector<vio::SolveTiming> timings;
  vio::VioHealth health;
  double data_seconds = 0.0;   // span of the fed data
  double wall_seconds = 0.0;   // whole run
  double cpu_seconds = 0.0;    // thread CPU time of the whole run
  double ate_se3 = 0.0, ate_sim3 = 0.0, sim3_scale = 1.0, path_length = 0.0;
  int matched = 0;
  double init_time_s = -1.0;   // data time at which tracking started
  double init_window_s = 0.0;  // time spanned by the window that initialized
};

// Options from dataset.yaml (extrinsics, IMU noise, gravity) on top of the defaults.
bool OptionsFromDataset(const dataset::DatasetInfo& info, vio::VioOptions* options, std::string* error);
// Applies one "key=value" override (keys: window_size, keyframe_parallax_px, keyframe_min_tracks,
// focal_for_info, reprojection_sigma_px, cauchy_scale, outlier_reprojection_px, max_iterations, max_solver_time_s,
// acc_n, gyr_n, acc_w, gyr_w). False with *error naming the key or value otherwise.
bool ApplyOverride(const std::string& kv, vio::VioOptions* options, std::string* error);
RunReport RunVio(const dataset::Dataset& data, const RunConfig& config);
// "median p99 max" of a list of values.
void Percentiles(std::vector<double> v, double* median, double* p99, double* max);

}  // namespace skygvins::vio_bench
