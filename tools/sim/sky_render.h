#pragma once
// Up-looking fisheye sky images rendered through the Kannala-Brandt model (estimator/camera) from
// the true pose, with the ground-truth sky mask. Per frame, every object near the camera is binned
// by the azimuth interval it covers, so each pixel tests only the few objects in its azimuth.
// Look: sky brightness gradient (horizon brighter and whiter), sun disc with glow, procedural
// clouds (sky in the mask), darker window-textured facades shaded by the sun, dark-green textured
// tree crowns, concrete structures, vignetting and sensor noise. Outside the lens circle: black / 0.
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "tools/dataset/dataset_info.h"
#include "tools/sim/world.h"

namespace cv {
class Mat;
}

namespace skygvins::sim {

struct SkyLook {
  double sun_az_rad = 2.4, sun_el_rad = 0.9;
  double cloud_cover = 0.35;  // fraction of the sky under clouds, 0..1
  double noise_dn = 2.0;      // sensor noise sigma, digital numbers
};

class SkyRenderer {
 public:
  // false with *error if the intrinsics are unusable (message names the field).
  static std::unique_ptr<SkyRenderer> Create(const World& world, const dataset::CameraIntrinsics& K,
                                             const SkyLook& look, std::string* error);
  // Renders the image (CV_8UC3 BGR) and mask (CV_8UC1: 255 sky, 0 not) for camera pose T_w_c.
  void Render(const Eigen::Isometry3d& T_w_c, uint64_t frame_seed, cv::Mat* bgr, cv::Mat* mask) const;
  int width() const { return w_; }
  int height() const { return h_; }

 private:
  SkyRenderer(const World& world, const SkyLook& look) : world_(world), look_(look) {}
  const World& world_;
  SkyLook look_;
  int w_ = 0, h_ = 0;
  std::vector<Eigen::Vector3f> rays_c_;  // unit ray per pixel (camera frame); zero outside the lens
  std::vector<float> vignette_;
  // Sky dome colour cache over the stereographic disk (x, y) / (1 + z) of upward directions.
  static constexpr int kDome = 1536;
  std::vector<uint8_t> dome_;  // kDome x kDome x 3 (BGR)
};

// Sky dome colour for a world direction (no objects), BGR 0..255; exposed for tests.
Eigen::Vector3f SkyColour(const Eigen::Vector3f& d_w, const SkyLook& look);

}  // namespace skygvins::sim
