#include "estimator/vio/feature_manager.h"

#include <Eigen/SVD>
#include <cmath>

namespace skygvins::vio {

bool FeatureManager::AddFrame(int frame_index,
                              const std::vector<std::pair<uint64_t, Eigen::Vector3d>>& pts,
                              double min_parallax, int min_tracks, double* mean_parallax,
                              int* tracked) {
  int num_tracked = 0;
  for (const auto& [id, pt] : pts) {
    auto it = features_.find(id);
    if (it == features_.end()) {
      FeatureTrack f;
      f.start_frame = frame_index;
      f.obs.push_back(pt);
      features_.emplace(id, std::move(f));
    } else if (it->second.end_frame() == frame_index - 1) {
      it->second.obs.push_back(pt);
      ++num_tracked;
    } else {
      // Lost for a frame and re-appeared under the same id: start a fresh track.
      FeatureTrack f;
      f.start_frame = frame_index;
      f.obs.push_back(pt);
      it->second = std::move(f);
    }
  }
  if (tracked) *tracked = num_tracked;
  if (mean_parallax) *mean_parallax = 0.0;
  if (frame_index < 2 || num_tracked < min_tracks) return true;
  double sum = 0.0;
  int n = 0;
  for (const auto& [id, f] : features_) {
    if (f.start_frame <= frame_index - 2 && f.end_frame() >= frame_index - 1) {
      const Eigen::Vector3d& a = f.obs[frame_index - 2 - f.start_frame];
      const Eigen::Vector3d& b = f.obs[frame_index - 1 - f.start_frame];
      sum += (a.head<2>() - b.head<2>()).norm();
      ++n;
    }
  }
  if (n == 0) return true;
  if (mean_parallax) *mean_parallax = sum / n;
  return sum / n >= min_parallax;
}

std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> FeatureManager::Correspondences(
    int l, int r) const {
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> out;
  for (const auto& [id, f] : features_) {
    if (f.start_frame <= l && f.end_frame() >= r)
      out.emplace_back(f.obs[l - f.start_frame], f.obs[r - f.start_frame]);
  }
  return out;
}

int FeatureManager::NumUsableWithDepth() const {
  int n = 0;
  for (const auto& [id, f] : features_)
    if (Usable(f) && f.depth > 0) ++n;
  return n;
}

std::vector<double> FeatureManager::InverseDepths() const {
  std::vector<double> out;
  for (const auto& [id, f] : features_)
    if (Usable(f)) out.push_back(1.0 / (f.depth > 0 ? f.depth : kInitDepth));
  return out;
}

void FeatureManager::SetInverseDepths(const std::vector<double>& inv) {
  size_t k = 0;
  for (auto& [id, f] : features_) {
    if (!Usable(f)) continue;
    if (k >= inv.size()) break;
    f.depth = 1.0 / inv[k++];
    f.solved = true;
  }
}

void FeatureManager::Triangulate(const std::vector<Eigen::Vector3d>& P_w_b,
                                 const std::vector<Eigen::Matrix3d>& R_w_b,
                                 const Eigen::Matrix3d& R_b_c, const Eigen::Vector3d& p_b_c,
                                 bool only_missing) {
  for (auto& [id, f] : features_) {
    if (!Usable(f) || (only_missing && f.depth > 0)) continue;
    if (f.end_frame() >= static_cast<int>(P_w_b.size())) continue;
    // Linear (DLT) triangulation in the start camera's frame from all observations.
    const int i0 = f.start_frame;
    const Eigen::Matrix3d R0 = R_w_b[i0] * R_b_c;
    const Eigen::Vector3d t0 = P_w_b[i0] + R_w_b[i0] * p_b_c;
    Eigen::MatrixXd A(2 * f.obs.size(), 4);
    for (size_t k = 0; k < f.obs.size(); ++k) {
      const int j = i0 + static_cast<int>(k);
      const Eigen::Matrix3d R1 = R_w_b[j] * R_b_c;
      const Eigen::Vector3d t1 = P_w_b[j] + R_w_b[j] * p_b_c;
      // Pose of start camera in camera j: x_j = R x_0 + t.
      const Eigen::Matrix3d R = R1.transpose() * R0;
      const Eigen::Vector3d t = R1.transpose() * (t0 - t1);
      Eigen::Matrix<double, 3, 4> P;
      P.leftCols<3>() = R;
      P.col(3) = t;
      const Eigen::Vector3d& u = f.obs[k];
      A.row(2 * k) = u.x() * P.row(2) - P.row(0);
      A.row(2 * k + 1) = u.y() * P.row(2) - P.row(1);
    }
    const Eigen::Vector4d X = Eigen::JacobiSVD<Eigen::MatrixXd>(A, Eigen::ComputeThinV).matrixV().col(3);
    const double depth = X.z() / X.w();
    f.depth = (std::isfinite(depth) && depth > 0.1) ? depth : kInitDepth;
  }
}

void FeatureManager::RemoveNegativeDepth() {
  for (auto it = features_.begin(); it != features_.end();) {
    const FeatureTrack& f = it->second;
    if (f.solved && (!std::isfinite(f.depth) || f.depth <= 0.0))
      it = features_.erase(it);
    else
      ++it;
  }
}

void FeatureManager::RemoveOldest(bool shift_depth, const Eigen::Matrix3d& R_w_c_old,
                                  const Eigen::Vector3d& p_w_c_old,
                                  const Eigen::Matrix3d& R_w_c_new,
                                  const Eigen::Vector3d& p_w_c_new) {
  for (auto it = features_.begin(); it != features_.end();) {
    FeatureTrack& f = it->second;
    if (f.start_frame != 0) {
      --f.start_frame;
      ++it;
      continue;
    }
    const Eigen::Vector3d pt0 = f.obs.front();
    f.obs.erase(f.obs.begin());
    if (f.obs.size() < 2) {
      it = features_.erase(it);
      continue;
    }
    if (shift_depth && f.depth > 0) {
      const Eigen::Vector3d p_w = R_w_c_old * (pt0 * f.depth) + p_w_c_old;
      const Eigen::Vector3d p_c = R_w_c_new.transpose() * (p_w - p_w_c_new);
      f.depth = p_c.z() > 0 ? p_c.z() : kInitDepth;
    } else if (!shift_depth) {
      f.depth = -1.0;
      f.solved = false;
    }
    ++it;
  }
}

void FeatureManager::RemoveSecondNewest(int newest) {
  for (auto it = features_.begin(); it != features_.end();) {
    FeatureTrack& f = it->second;
    if (f.start_frame == newest) {
      f.start_frame = newest - 1;
      ++it;
      continue;
    }
    const int j = newest - 1 - f.start_frame;
    if (f.end_frame() >= newest - 1 && j >= 0) {
      f.obs.erase(f.obs.begin() + j);
      if (f.obs.empty()) {
        it = features_.erase(it);
        continue;
      }
    }
    ++it;
  }
}

}  // namespace skygvins::vio
