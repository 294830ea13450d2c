#include "tools/sim/camera_sim.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace skygvins::sim {

bool ProjectPinhole(const dataset::CameraIntrinsics& K, const Eigen::Vector3d& p_c, Eigen::Vector2d* uv) {
  if (p_c.z() <= 1e-6) return false;
  const double x = p_c.x() / p_c.z(), y = p_c.y() / p_c.z();
  *uv = Eigen::Vector2d(K.fx * (x + K.alpha * y) + K.cx, K.fy * y + K.cy);
  return true;
}

void ForwardCameraSim::AddLandmark(const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  landmarks_.push_back({static_cast<int64_t>(landmarks_.size()), p});
  normals_.push_back(n);
}

ForwardCameraSim::ForwardCameraSim(const World& world, const Trajectory& traj, const dataset::CameraInfo& cam,
                                   uint64_t seed, const CameraSimOptions& opt)
    : world_(world), cam_(cam), opt_(opt), rng_(seed, static_cast<uint64_t>(RngStream::kCamera)) {
  // Facade landmarks: every vertical face of every box, up to 25 m.
  for (const auto& b : world.boxes()) {
    for (int axis = 0; axis < 2; ++axis) {
      const int other = 1 - axis;
      for (int s : {-1, 1}) {
        const double coord = s < 0 ? b.lo[axis] : b.hi[axis];
        const double w = b.hi[other] - b.lo[other];
        const double z0 = std::max(b.lo.z(), 0.3), z1 = std::min(b.hi.z(), 25.0);
        if (z1 <= z0) continue;
        const double area = w * (z1 - z0);
        // Structures (railings, kiosks, pylons) are small and feature-rich: 5x denser.
        const int n = static_cast<int>(area * opt.facade_density * (b.kind == ObjectKind::kStructure ? 5.0 : 1.0));
        for (int k = 0; k < n; ++k) {
          Eigen::Vector3d p;
          p[axis] = coord + s * 0.01;  // a hair in front of the wall (ray casting margin)
          p[other] = rng_.Uniform(b.lo[other], b.hi[other]);
          p.z() = rng_.Uniform(z0, z1);
          Eigen::Vector3d nrm = Eigen::Vector3d::Zero();
          nrm[axis] = s;
          AddLandmark(p, nrm);
        }
      }
    }
  }
  // Road-surface landmarks in a 16 m wide band along the driven path (0.5 m below the body).
  const double step = 1.0;
  Eigen::Vector3d prev = traj.At(0).p_w;
  double carry = 0;
  // The road goes on past the end of the run: continue the band straight ahead for the camera's
  // range, or the last seconds would look at a road with no texture.
  const TrajectoryState s_end = traj.At(traj.duration());
  const double t_end = traj.duration() + opt.max_range_m / std::max(0.5, s_end.v_w.norm());
  for (double t = 0; t <= t_end; t += 0.05) {
    TrajectoryState s = traj.At(t);
    if (t > traj.duration()) s.p_w = s_end.p_w + s_end.v_w.normalized() * std::max(0.5, s_end.v_w.norm()) * (t - traj.duration());
    carry += (s.p_w - prev).norm();
    prev = s.p_w;
    if (carry < step) continue;
    carry = 0;
    const Eigen::Vector3d fwd = s.v_w.normalized();
    const Eigen::Vector3d left = Eigen::Vector3d::UnitZ().cross(fwd).normalized();
    // Road-surface normal: perpendicular to the slope (on a ramp a vertical normal would make
    // the road ahead face away from a camera climbing it).
    const Eigen::Vector3d up = fwd.cross(left).normalized();
    const int n = static_cast<int>(std::round(16.0 * step * opt.ground_density));
    for (int k = 0; k < n; ++k) {
      Eigen::Vector3d p = s.p_w + left * rng_.Uniform(-8, 8) + fwd * rng_.Uniform(-0.5, 0.5);
      p.z() -= 0.5;
      AddLandmark(p, up);
    }
  }
  // 2-D grid over the landmarks.
  double xmin = 1e18, ymin = 1e18, xmax = -1e18, ymax = -1e18;
  for (const auto& l : landmarks_) {
    xmin = std::min(xmin, l.p_w.x());
    ymin = std::min(ymin, l.p_w.y());
    xmax = std::max(xmax, l.p_w.x());
    ymax = std::max(ymax, l.p_w.y());
  }
  if (landmarks_.empty()) xmin = ymin = xmax = ymax = 0;
  x0_ = xmin - cell_;
  y0_ = ymin - cell_;
  nx_ = static_cast<int>((xmax - x0_) / cell_) + 2;
  ny_ = static_cast<int>((ymax - y0_) / cell_) + 2;
  grid_.assign(static_cast<size_t>(nx_) * ny_, {});
  for (size_t k = 0; k < landmarks_.size(); ++k) {
    const int i = static_cast<int>((landmarks_[k].p_w.x() - x0_) / cell_);
    const int j = static_cast<int>((landmarks_[k].p_w.y() - y0_) / cell_);
    grid_[static_cast<size_t>(j) * nx_ + i].push_back(static_cast<int>(k));
  }
}

void ForwardCameraSim::LandmarksNear(const Eigen::Vector3d& p, double r, std::vector<int>* out) const {
  const int i0 = std::max(0, static_cast<int>((p.x() - r - x0_) / cell_));
  const int i1 = std::min(nx_ - 1, static_cast<int>((p.x() + r - x0_) / cell_));
  const int j0 = std::max(0, static_cast<int>((p.y() - r - y0_) / cell_));
  const int j1 = std::min(ny_ - 1, static_cast<int>((p.y() + r - y0_) / cell_));
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const auto& cell = grid_[static_cast<size_t>(j) * nx_ + i];
      out->insert(out->end(), cell.begin(), cell.end());
    }
}

void ForwardCameraSim::Frame(TimeNs t_ns, const Eigen::Isometry3d& T_w_b, std::vector<dataset::FeatureObs>* obs) {
  const Eigen::Isometry3d T_w_c = T_w_b * cam_.T_b_c;
  const Eigen::Isometry3d T_c_w = T_w_c.inverse();
  const Eigen::Vector3d cam_pos = T_w_c.translation();
  const auto& K = cam_.intrinsics;
  // Visible landmarks in index order (deterministic).
  std::map<int, Eigen::Vector2d> visible;
  const double R = opt_.max_range_m;
  const int i0 = std::max(0, static_cast<int>((cam_pos.x() - R - x0_) / cell_));
  const int i1 = std::min(nx_ - 1, static_cast<int>((cam_pos.x() + R - x0_) / cell_));
  const int j0 = std::max(0, static_cast<int>((cam_pos.y() - R - y0_) / cell_));
  const int j1 = std::min(ny_ - 1, static_cast<int>((cam_pos.y() + R - y0_) / cell_));
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      for (int k : grid_[static_cast<size_t>(j) * nx_ + i]) {
        const Eigen::Vector3d& p = landmarks_[k].p_w;
        const Eigen::Vector3d d = p - cam_pos;
        const double dist = d.norm();
        if (dist > R || dist < opt_.min_range_m) continue;
        if (normals_[k].dot(d) >= -0.05 * dist) continue;  // back-facing or grazing
        Eigen::Vector2d uv;
        if (!ProjectPinhole(K, T_c_w * p, &uv)) continue;
        if (uv.x() < 0 || uv.y() < 0 || uv.x() > K.width - 1 || uv.y() > K.height - 1) continue;
        if (world_.Occluded(cam_pos, d / dist, dist - 0.05)) continue;
        visible.emplace(k, uv);
      }
    }
  }
  // Continue or lose existing tracks.
  std::map<int, int64_t> keep;
  for (const auto& [lm, tid] : active_) {
    if (visible.count(lm) && !rng_.Bernoulli(opt_.loss_prob)) keep.emplace(lm, tid);
  }
  // Deterministic order for random draws: iterate std::map (sorted by landmark index).
  active_.clear();
  for (const auto& kv : keep) active_.insert(kv);
  // Spawn new tracks among visible untracked landmarks, chosen at random.
  std::vector<int> candidates;
  for (const auto& [lm, uv] : visible)
    if (!active_.count(lm)) candidates.push_back(lm);
  for (size_t k = candidates.size(); k > 1; --k)
    std::swap(candidates[k - 1], candidates[static_cast<size_t>(rng_.Uniform() * k)]);
  for (int lm : candidates) {
    if (static_cast<int>(active_.size()) >= opt_.max_features) break;
    const int64_t tid = next_track_++;
    active_.emplace(lm, tid);
    track_lm_.push_back({tid, landmarks_[lm].id});
  }
  std::vector<std::pair<int64_t, int>> rows;
  for (const auto& [lm, tid] : active_) rows.push_back({tid, lm});
  std::sort(rows.begin(), rows.end());
  for (const auto& [tid, lm] : rows) {
    Eigen::Vector2d uv = visible.at(lm);
    if (!opt_.noiseless) uv += Eigen::Vector2d(rng_.Normal(cam_.pixel_noise_px), rng_.Normal(cam_.pixel_noise_px));
    obs->push_back({t_ns, tid, uv.x(), uv.y()});
  }
}

}  // namespace skygvins::sim
