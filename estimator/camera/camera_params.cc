#include "estimator/camera/camera_params.h"

#include <cmath>
#include <string>

#include "estimator/camera/camera_model.h"

namespace skygvins::camera {

const char* CameraModelTypeName(CameraModelType t) {
  return t == CameraModelType::kKannalaBrandt ? "KANNALA_BRANDT" : "PINHOLE";
}

bool CameraParams::IsValid(std::string* why) const {
  auto fail = [&](const std::string& msg) {
    if (why) *why = msg;
    return false;
  };
  if (width <= 0 || height <= 0) return fail("image_width/image_height must be positive");
  if (width > 65536 || height > 65536) return fail("image_width/image_height larger than 65536");
  const double vals[] = {fx, fy, cx, cy, alpha, fov_deg};
  const char* names[] = {"fx", "fy", "cx", "cy", "alpha", "fov_deg"};
  for (int i = 0; i < 6; ++i)
    if (!std::isfinite(vals[i])) return fail(std::string(names[i]) + " is not finite");
  for (int i = 0; i < 5; ++i)
    if (!std::isfinite(dist[i])) return fail("distortion coefficient " + std::to_string(i) + " is not finite");
  if (!(fx > 0.0) || !(fy > 0.0)) return fail("fx and fy must be positive");
  if (fov_deg < 0.0 || fov_deg > 360.0) return fail("fov_deg must be in [0, 360]");
  if (model == CameraModelType::kKannalaBrandt) {
    if (dist[4] != 0.0) return fail("Kannala-Brandt takes 4 coefficients k1..k4");
    // A stated fov_deg beyond the polynomial's monotonic range is clamped by the model (the real
    // reference lens is sold as 190 deg but its calibrated k1..k4 turn over at ~90.2 deg).
    if (KannalaBrandtMonotonicLimit(dist) < 0.01) return fail("k1..k4 give a non-increasing theta_d from the optical axis");
  } else if (fov_deg >= 180.0) {
    return fail("a pinhole camera cannot have fov_deg >= 180");
  }
  return true;
}

CameraParams ReferenceSkyFisheye() {
  CameraParams p;
  p.model = CameraModelType::kKannalaBrandt;
  p.width = 1280;
  p.height = 1024;
  // ALGORITHMS.md, "A real reference lens (same lab, SJTU-ViSYS/M2DGR)".
  p.fx = 542.993;
  p.fy = 541.388;
  p.cx = 629.003;
  p.cy = 503.718;
  p.dist = {-0.057964, -0.026466, 0.011980, -0.003041, 0.0};
  p.fov_deg = 190.0;
  return p;
}

}  // namespace skygvins::camera
