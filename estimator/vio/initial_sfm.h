#pragma once
// Structure from motion on the window for initialization: relative pose of a reference
// frame to the newest frame (essential matrix, 5-point RANSAC), incremental PnP and
// triangulation for the other frames, then bundle adjustment. Up to scale.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "estimator/vio/feature_manager.h"

namespace skygvins::vio {

struct SfmResult {
  bool ok = false;
  std::string reason;             // why it failed (parallax, tracks, PnP, BA)
  int reference_frame = -1;
  double best_parallax_px = 0.0;  // best mean parallax to the newest frame (focal_px units)
  int best_correspondences = 0;
  // Camera poses in the reference camera frame (scale: |newest - reference| = 1).
  std::vector<Eigen::Matrix3d> R_l_c;
  std::vector<Eigen::Vector3d> p_l_c;
};

// `num_frames` window states 0..num_frames-1 with observations in `fm`.
// `focal_px` converts normalized parallax to pixels for the thresholds.
SfmResult SolveWindowSfm(const FeatureManager& fm, int num_frames, double focal_px,
                         double min_parallax_px, int min_correspondences);

}  // namespace skygvins::vio
