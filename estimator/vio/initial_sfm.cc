#include "estimator/vio/initial_sfm.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <array>
#include <cstdio>
#include <map>

namespace skygvins::vio {
namespace {

struct Pose {  // camera-from-reference: x_c = R x_l + t
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  bool known = false;
};

struct SfmFeature {
  std::vector<std::pair<int, Eigen::Vector2d>> obs;  // (frame, normalized xy)
  Eigen::Vector3d X = Eigen::Vector3d::Zero();
  bool triangulated = false;
};

bool TriangulatePoint(const Pose& a, const Pose& b, const Eigen::Vector2d& ua,
                      const Eigen::Vector2d& ub, Eigen::Vector3d* X) {
  Eigen::Matrix4d A;
  Eigen::Matrix<double, 3, 4> Pa, Pb;
  Pa << a.R, a.t;
  Pb << b.R, b.t;
  A.row(0) = ua.x() * Pa.row(2) - Pa.row(0);
  A.row(1) = ua.y() * Pa.row(2) - Pa.row(1);
  A.row(2) = ub.x() * Pb.row(2) - Pb.row(0);
  A.row(3) = ub.y() * Pb.row(2) - Pb.row(1);
  const Eigen::Vector4d h = Eigen::JacobiSVD<Eigen::Matrix4d>(A, Eigen::ComputeFullV).matrixV().col(3);
  if (std::abs(h.w()) < 1e-12) return false;
  *X = h.head<3>() / h.w();
  return (a.R * *X + a.t).z() > 0 && (b.R * *X + b.t).z() > 0 && X->allFinite();
}

void TriangulateFrames(int i, int j, const std::vector<Pose>& poses, std::vector<SfmFeature>* feats) {
  for (SfmFeature& f : *feats) {
    if (f.triangulated) continue;
    const Eigen::Vector2d* ui = nullptr;
    const Eigen::Vector2d* uj = nullptr;
    for (const auto& [k, u] : f.obs) {
      if (k == i) ui = &u;
      if (k == j) uj = &u;
    }
    if (ui && uj && TriangulatePoint(poses[i], poses[j], *ui, *uj, &f.X)) f.triangulated = true;
  }
}

bool SolvePnp(int frame, const std::vector<SfmFeature>& feats, Pose* pose) {
  std::vector<cv::Point3f> obj;
  std::vector<cv::Point2f> img;
  for (const SfmFeature& f : feats) {
    if (!f.triangulated) continue;
    for (const auto& [k, u] : f.obs)
      if (k == frame) {
        obj.emplace_back(f.X.x(), f.X.y(), f.X.z());
        img.emplace_back(u.x(), u.y());
      }
  }
  if (obj.size() < 15) return false;  // VINS-Mono initial_sfm.cpp requires 15
  cv::Mat R0, rvec, tvec;
  cv::eigen2cv(pose->R, R0);
  cv::Rodrigues(R0, rvec);
  cv::eigen2cv(pose->t, tvec);
  const cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  if (!cv::solvePnP(obj, img, K, cv::Mat(), rvec, tvec, true)) return false;
  cv::Mat Rm;
  cv::Rodrigues(rvec, Rm);
  cv::cv2eigen(Rm, pose->R);
  cv::cv2eigen(tvec, pose->t);
  pose->known = pose->R.allFinite() && pose->t.allFinite();
  return pose->known;
}

struct ReprojError {
  ReprojError(double x, double y) : x_(x), y_(y) {}
  template <typename T>
  bool operator()(const T* q, const T* t, const T* X, T* r) const {
    T p[3];
    const T qwxyz[4] = {q[3], q[0], q[1], q[2]};
    ceres::QuaternionRotatePoint(qwxyz, X, p);
    p[0] += t[0];
    p[1] += t[1];
    p[2] += t[2];
    r[0] = p[0] / p[2] - T(x_);
    r[1] = p[1] / p[2] - T(y_);
    return true;
  }
  double x_, y_;
};

}  // namespace

SfmResult SolveWindowSfm(const FeatureManager& fm, int num_frames, double focal_px,
                         double min_parallax_px, int min_correspondences) {
  SfmResult res;
  const int newest = num_frames - 1;
  // 1. Reference frame: the oldest one with enough correspondences and parallax.
  Eigen::Matrix3d R_rel;
  Eigen::Vector3d t_rel;
  for (int l = 0; l < newest; ++l) {
    const auto corr = fm.Correspondences(l, newest);
    if (static_cast<int>(corr.size()) < min_correspondences) {
      res.best_correspondences = std::max(res.best_correspondences, static_cast<int>(corr.size()));
      continue;
    }
    double sum = 0;
    for (const auto& [a, b] : corr) sum += (a.head<2>() - b.head<2>()).norm();
    const double parallax = sum / corr.size() * focal_px;
    res.best_parallax_px = std::max(res.best_parallax_px, parallax);
    res.best_correspondences = std::max(res.best_correspondences, static_cast<int>(corr.size()));
    if (parallax < min_parallax_px) continue;
    std::vector<cv::Point2d> p1, p2;
    for (const auto& [a, b] : corr) {
      p1.emplace_back(a.x(), a.y());
      p2.emplace_back(b.x(), b.y());
    }
    cv::Mat mask;
    const cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
    // 0.3 px at VINS-Mono's virtual focal length 460 (initial_sfm / solve_5pts).
    const cv::Mat E = cv::findEssentialMat(p1, p2, K, cv::RANSAC, 0.99, 0.3 / focal_px, mask);
    if (E.rows != 3 || E.cols != 3) continue;
    cv::Mat Rm, tm;
    const int inliers = cv::recoverPose(E, p1, p2, K, Rm, tm, mask);
    if (inliers <= 12) continue;  // VINS-Mono solve_5pts threshold
    cv::cv2eigen(Rm, R_rel);
    cv::cv2eigen(tm, t_rel);
    res.reference_frame = l;
    break;
  }
  if (res.reference_frame < 0) {
    char buf[200];
    if (res.best_correspondences < min_correspondences)
      std::snprintf(buf, sizeof(buf), "too few tracks: best %d correspondences to the newest frame < %d",
                    res.best_correspondences, min_correspondences);
    else
      std::snprintf(buf, sizeof(buf), "too little parallax: best %.1f px < %.1f px (or no stable relative pose)",
                    res.best_parallax_px, min_parallax_px);
    res.reason = buf;
    return res;
  }
  const int l = res.reference_frame;
  // 2. Features as SfM tracks.
  std::vector<SfmFeature> feats;
  for (const auto& [id, f] : fm.features()) {
    SfmFeature s;
    for (size_t k = 0; k < f.obs.size(); ++k) {
      const int fr = f.start_frame + static_cast<int>(k);
      if (fr < num_frames) s.obs.emplace_back(fr, f.obs[k].head<2>());
    }
    if (s.obs.size() >= 2) feats.push_back(std::move(s));
  }
  std::vector<Pose> poses(num_frames);
  poses[l].known = true;
  poses[newest].R = R_rel;
  poses[newest].t = t_rel;
  poses[newest].known = true;
  TriangulateFrames(l, newest, poses, &feats);
  for (int i = l + 1; i < newest; ++i) {
    poses[i].R = poses[i - 1].R;
    poses[i].t = poses[i - 1].t;
    if (!SolvePnp(i, feats, &poses[i])) {
      res.reason = "SfM: PnP failed for window frame " + std::to_string(i) + " (too few tracks)";
      res.ok = false;
      return res;
    }
    TriangulateFrames(i, newest, poses, &feats);
  }
  for (int i = l + 1; i < newest; ++i) TriangulateFrames(l, i, poses, &feats);
  for (int i = l - 1; i >= 0; --i) {
    poses[i].R = poses[i + 1].R;
    poses[i].t = poses[i + 1].t;
    if (!SolvePnp(i, feats, &poses[i])) {
      res.reason = "SfM: PnP failed for window frame " + std::to_string(i) + " (too few tracks)";
      return res;
    }
    TriangulateFrames(i, l, poses, &feats);
  }
  for (SfmFeature& f : feats)
    if (!f.triangulated) {
      const int a = f.obs.front().first, b = f.obs.back().first;
      if (TriangulatePoint(poses[a], poses[b], f.obs.front().second, f.obs.back().second, &f.X))
        f.triangulated = true;
    }
  // 3. Bundle adjustment: reference pose fixed, newest translation fixed (scale gauge).
  std::vector<std::array<double, 4>> q(num_frames);
  std::vector<std::array<double, 3>> t(num_frames);
  ceres::Problem::Options popts;
  popts.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(popts);
  ceres::EigenQuaternionManifold qm;
  for (int i = 0; i < num_frames; ++i) {
    const Eigen::Quaterniond qi(poses[i].R);
    q[i] = {qi.x(), qi.y(), qi.z(), qi.w()};
    t[i] = {poses[i].t.x(), poses[i].t.y(), poses[i].t.z()};
    problem.AddParameterBlock(q[i].data(), 4, &qm);
    problem.AddParameterBlock(t[i].data(), 3);
  }
  problem.SetParameterBlockConstant(q[l].data());
  problem.SetParameterBlockConstant(t[l].data());
  problem.SetParameterBlockConstant(t[newest].data());
  int num_res = 0;
  for (SfmFeature& f : feats) {
    if (!f.triangulated) continue;
    for (const auto& [k, u] : f.obs) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<ReprojError, 2, 4, 3, 3>(new ReprojError(u.x(), u.y())),
          nullptr, q[k].data(), t[k].data(), f.X.data());
      ++num_res;
    }
  }
  if (num_res < 2 * min_correspondences) {
    res.reason = "SfM: too few triangulated tracks for bundle adjustment";
    return res;
  }
  ceres::Solver::Options sopts;
  sopts.linear_solver_type = ceres::DENSE_SCHUR;
  // VINS-Mono caps this solve at 0.2 s wall clock; we cap iterations only, so initialization does
  // not depend on machine load.
  sopts.max_num_iterations = 50;
  sopts.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(sopts, &problem, &summary);
  // VINS-Mono accepts convergence or a final cost below 5e-3.
  if (!(summary.termination_type == ceres::CONVERGENCE || summary.final_cost < 5e-3)) {
    char buf[160];
    std::snprintf(buf, sizeof(buf), "SfM: bundle adjustment did not converge (cost %.3g)",
                  summary.final_cost);
    res.reason = buf;
    return res;
  }
  res.R_l_c.resize(num_frames);
  res.p_l_c.resize(num_frames);
  for (int i = 0; i < num_frames; ++i) {
    const Eigen::Matrix3d R_c_l = Eigen::Quaterniond(q[i][3], q[i][0], q[i][1], q[i][2]).normalized().toRotationMatrix();
    const Eigen::Vector3d t_c_l(t[i][0], t[i][1], t[i][2]);
    res.R_l_c[i] = R_c_l.transpose();
    res.p_l_c[i] = -R_c_l.transpose() * t_c_l;
    if (!res.R_l_c[i].allFinite() || !res.p_l_c[i].allFinite()) {
      res.reason = "SfM: non-finite pose after bundle adjustment";
      return res;
    }
  }
  res.ok = true;
  return res;
}

}  // namespace skygvins::vio
