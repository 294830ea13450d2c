#pragma once
// Forward camera: landmarks on building facades (up to 25 m high) and on the road surface along
// the route; each frame projects the landmarks in range through the pinhole intrinsics, keeps
// those in the image, facing the camera and not occluded (ray cast), and runs a tracker model:
// at most `max_features` tracks, new tracks spawned from untracked visible landmarks, tracks
// lost when the landmark leaves view or at random (mean lifetime ~ 1 / loss_prob frames), a lost
// landmark re-detected later gets a new track id. Observations carry Gaussian pixel noise.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "tools/dataset/dataset_info.h"
#include "tools/dataset/tracks_csv.h"
#include "tools/sim/rng.h"
#include "tools/sim/trajectory.h"
#include "tools/sim/world.h"

namespace skygvins::sim {

struct CameraSimOptions {
  int max_features = 150;
  double max_range_m = 45;
  double min_range_m = 0.8;
  double loss_prob = 0.02;         // per frame per track
  double facade_density = 0.2;     // landmarks per m^2 of facade
  double ground_density = 0.6;     // landmarks per m^2 of road
  bool noiseless = false;
};

// Pinhole projection of a camera-frame point (z forward): false if behind the camera.
bool ProjectPinhole(const dataset::CameraIntrinsics& K, const Eigen::Vector3d& p_c, Eigen::Vector2d* uv);

class ForwardCameraSim {
 public:
  ForwardCameraSim(const World& world, const Trajectory& traj, const dataset::CameraInfo& cam, uint64_t seed,
                   const CameraSimOptions& opt);
  const std::vector<dataset::Landmark>& landmarks() const { return landmarks_; }
  // One frame at body pose T_w_b; appends observations to *obs.
  void Frame(TimeNs t_ns, const Eigen::Isometry3d& T_w_b, std::vector<dataset::FeatureObs>* obs);
  const std::vector<dataset::TrackLandmark>& track_landmarks() const { return track_lm_; }
  // Outward surface normal of landmarks()[k] (facade or road).
  const std::vector<Eigen::Vector3d>& normals() const { return normals_; }
  // Appends the indices (into landmarks()) of the landmarks in the grid cells within r of p
  // (horizontally; a superset of those within r), in a fixed order. Uses no random numbers.
  void LandmarksNear(const Eigen::Vector3d& p, double r, std::vector<int>* out) const;

 private:
  void AddLandmark(const Eigen::Vector3d& p, const Eigen::Vector3d& n);
  const World& world_;
  dataset::CameraInfo cam_;
  CameraSimOptions opt_;
  Rng rng_;
  std::vector<dataset::Landmark> landmarks_;
  std::vector<Eigen::Vector3d> normals_;
  double cell_ = 10, x0_ = 0, y0_ = 0;
  int nx_ = 0, ny_ = 0;
  std::vector<std::vector<int>> grid_;
  std::unordered_map<int, int64_t> active_;  // landmark index -> track id
  int64_t next_track_ = 0;
  std::vector<dataset::TrackLandmark> track_lm_;
};

}  // namespace skygvins::sim
