#pragma once
// Optional rendered forward-camera images (skygvins sim --forward-images): the same landmarks the
// track simulator observes, each drawn as a small textured planar square in the plane of its
// surface (facade or road, texture seeded by the landmark id: a central X-junction in a 4x4 grid of
// random grey cells, so every patch has corners), over a low-texture background of real geometry:
// sky gradient and distant skyline, ground plane, the road band along the route, buildings and
// structures (box faces, Lambert-shaded by a fixed sun), tree crowns (cylinders). Everything is
// rasterized through the pinhole intrinsics with a z-buffer (per-pixel ray-plane depth), edges
// are coverage anti-aliased and textures box-filtered by the pixel footprint, then Gaussian-like
// sensor noise is added. Deterministic: output depends only on the pose and frame_seed.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "tools/dataset/dataset_info.h"
#include "tools/sim/camera_sim.h"
#include "tools/sim/trajectory.h"
#include "tools/sim/world.h"

namespace cv {
class Mat;
}

namespace skygvins::sim {

struct ForwardLook {
  double patch_min_m = 0.30, patch_max_m = 0.50;  // side of the square landmark patches
  double patch_range_m = 45;   // landmarks drawn up to this range (the track simulator's max_range_m)
  double scene_range_m = 160;  // buildings / trees drawn up to this range
  double noise_dn = 2.0;       // sensor noise sigma, digital numbers
  Eigen::Vector3d sun_dir_w = Eigen::Vector3d(0.45, -0.35, 0.82).normalized();  // towards the sun (ENU)
};

struct ForwardRenderStats {
  int patches = 0;    // landmark patches rasterized this frame
  int polygons = 0;   // background polygons rasterized
};

class ForwardRenderer {
 public:
  // nullptr with *error (naming the field) unless K is a distortion-free pinhole model.
  static std::unique_ptr<ForwardRenderer> Create(const World& world, const Trajectory& traj,
                                                 const ForwardCameraSim& landmarks,
                                                 const dataset::CameraIntrinsics& K, const ForwardLook& look,
                                                 std::string* error);
  ~ForwardRenderer();
  // gray: CV_8UC1 image at camera pose T_w_c. depth (optional): CV_32FC1 camera z in metres of the
  // surface seen at each pixel centre (+inf for sky). patch_id (optional): CV_32SC1 landmark id whose
  // patch covers the pixel centre, -1 elsewhere.
  void Render(const Eigen::Isometry3d& T_w_c, uint64_t frame_seed, cv::Mat* gray, cv::Mat* depth = nullptr,
              cv::Mat* patch_id = nullptr, ForwardRenderStats* stats = nullptr) const;
  int width() const;
  int height() const;

 private:
  struct Impl;
  explicit ForwardRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace skygvins::sim
