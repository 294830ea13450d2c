#pragma once
// Feature tracks inside the sliding window: observations per window state, the inverse
// depth in the first observing state, keyframe selection by parallax, triangulation and
// the bookkeeping when a state leaves the window.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

namespace skygvins::vio {

struct FeatureTrack {
  int start_frame = 0;                    // window index of the first observation
  std::vector<Eigen::Vector3d> obs;       // normalized bearings (z = 1), one per state
  double depth = -1.0;                    // z in the start camera; <= 0: unknown
  bool solved = false;                    // depth came out of an optimization
  int end_frame() const { return start_frame + static_cast<int>(obs.size()) - 1; }
};

class FeatureManager {
 public:
  explicit FeatureManager(int window_size) : window_size_(window_size) {}

  // Adds the observations of the frame in window slot `frame_index`. Returns true if the
  // second newest frame is a keyframe (enough parallax between the two previous frames, or
  // too few tracks). Parallax is in normalized units.
  bool AddFrame(int frame_index, const std::vector<std::pair<uint64_t, Eigen::Vector3d>>& pts,
                double min_parallax, int min_tracks, double* mean_parallax, int* tracked);

  // Normalized correspondences between window slots l and r.
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> Correspondences(int l, int r) const;

  // Usable in the optimization: at least 2 observations and starts early enough.
  bool Usable(const FeatureTrack& f) const {
    return f.obs.size() >= 2 && f.start_frame < window_size_ - 2;
  }
  int NumUsableWithDepth() const;
  // Inverse depths of usable features in map order (the solver's parameter layout).
  std::vector<double> InverseDepths() const;
  void SetInverseDepths(const std::vector<double>& inv);

  // Triangulates usable features without depth; poses are body in world, camera extrinsics.
  void Triangulate(const std::vector<Eigen::Vector3d>& P_w_b,
                   const std::vector<Eigen::Matrix3d>& R_w_b, const Eigen::Matrix3d& R_b_c,
                   const Eigen::Vector3d& p_b_c, bool only_missing = true);
  void RemoveNegativeDepth();
  // State 0 leaves: depths are moved to the new first observer (poses of the camera of
  // the leaving state and of the new state 0). `shift_depth=false` before initialization.
  void RemoveOldest(bool shift_depth, const Eigen::Matrix3d& R_w_c_old,
                    const Eigen::Vector3d& p_w_c_old, const Eigen::Matrix3d& R_w_c_new,
                    const Eigen::Vector3d& p_w_c_new);
  // State `newest - 1` leaves; the newest takes its slot.
  void RemoveSecondNewest(int newest);
  void Clear() { features_.clear(); }

  const std::map<uint64_t, FeatureTrack>& features() const { return features_; }
  std::map<uint64_t, FeatureTrack>& mutable_features() { return features_; }

 private:
  int window_size_;
  std::map<uint64_t, FeatureTrack> features_;
};

// Default depth for features that cannot be triangulated (VINS-Mono INIT_DEPTH).
inline constexpr double kInitDepth = 5.0;

}  // namespace skygvins::vio
