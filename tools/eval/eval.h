#pragma once
// Trajectory evaluation with evo's definitions (Grupp, github.com/MichaelGrupp/evo):
//  - association: each estimate pose is matched to the ground-truth pose nearest in time within
//    max_dt (evo `associate_trajectories`, default 0.01 s); no interpolation.
//  - alignment (Umeyama 1991, as evo `align_trajectory`): none (global estimates), se3
//    (rotation + translation), sim3 (with scale). Computed on the matched positions.
//  - ATE = evo APE "translation part": |p_gt_i - (s R p_est_i + t)|, RMSE over matches; we add
//    the horizontal (ENU x-y) and vertical (z) split.
//  - RPE = evo RPE with delta in frames: E_i = (T_gt_i^-1 T_gt_j)^-1 (T_est_i^-1 T_est_j), j = i + delta;
//    translation |t(E_i)| and rotation angle of E_i (deg). Scale of sim3 applied to estimate translations.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "tools/dataset/tum.h"

namespace skygvins::eval {

enum class Align { kNone, kSe3, kSim3 };
bool ParseAlign(const std::string& s, Align* a);
const char* AlignName(Align a);

struct Stats {
  int n = 0;
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0;
};
Stats ComputeStats(std::vector<double> v);

struct EvalOptions {
  Align align = Align::kNone;
  double max_dt_s = 0.01;
  int rpe_delta = 1;
};

struct EvalResult {
  int matched = 0;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // p_gt ~= scale * R * p_est + t
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double scale = 1;
  Stats ate, ate_horizontal, ate_vertical, rpe_trans, rpe_rot_deg;
  std::vector<dataset::StampedPose> gt_matched, est_aligned;  // same length, aligned estimate
  std::vector<double> ate_errors;                              // per match, metres
};

// Umeyama least-squares similarity taking src onto dst (dst ~= s R src + t). with_scale false: s = 1.
// Returns false when fewer than 3 points or degenerate (all points equal).
bool Umeyama(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst, bool with_scale,
             Eigen::Matrix3d* R, Eigen::Vector3d* t, double* s);

// false with *error when no poses match or the alignment is degenerate.
bool Evaluate(const std::vector<dataset::StampedPose>& gt, const std::vector<dataset::StampedPose>& est,
              const EvalOptions& opt, EvalResult* out, std::string* error);

// PNG plots: trajectory_xy.png (ENU x-y, ground truth vs aligned estimate), error_time.png
// (ATE horizontal/vertical over time), height_time.png. false with *error naming the file.
bool WritePlots(const EvalResult& r, const std::string& dir, std::string* error);

std::string FormatReport(const EvalResult& r, const EvalOptions& opt);

}  // namespace skygvins::eval
