#pragma once
// Intrinsic parameters of one camera, in the convention Kalibr and OpenCV use.
//   Kannala-Brandt ("equidistant", cv::fisheye): dist = k1..k4 (dist[4] unused).
//   Pinhole-radtan (cv::projectPoints, Kalibr "radtan"): dist = k1, k2, p1, p2, k3 (OpenCV order).
// Skew alpha enters both as u = fx (x' + alpha y') + cx (paper eq. 16, cv::fisheye).
#include <array>
#include <string>

namespace skygvins::camera {

enum class CameraModelType { kKannalaBrandt, kPinholeRadtan };

// "KANNALA_BRANDT" / "PINHOLE" (the names written by WriteCameraYaml).
const char* CameraModelTypeName(CameraModelType t);

struct CameraParams {
  CameraModelType model = CameraModelType::kKannalaBrandt;
  int width = 0;   // pixels
  int height = 0;  // pixels
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  double alpha = 0.0;               // skew
  std::array<double, 5> dist{};     // see the header comment
  // Full field of view in degrees; 0 = not stated. The model accepts incidence angles up to
  // min(fov_deg / 2, the range where its distortion polynomial is monotonic).
  double fov_deg = 0.0;

  // True if the parameters describe a usable camera; otherwise *why names the field.
  bool IsValid(std::string* why = nullptr) const;
};

// The reference lens of ALGORITHMS.md (SJTU-ViSYS/M2DGR sky camera): 1280x1024, 190 deg FOV.
CameraParams ReferenceSkyFisheye();

}  // namespace skygvins::camera
