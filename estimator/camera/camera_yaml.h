#pragma once
// Camera YAML reader/writer (std::istream / std::ostream only). Accepted layouts:
//  1. Flat / camodocal-style (VINS-Mono, GVINS):
//       model_type: KANNALA_BRANDT | PINHOLE   image_width: 1280   image_height: 1024
//       fov_deg: 190 (optional)   camera_name: ... (ignored)
//       and k1..k4 (KB) or k1 k2 p1 p2 [k3] (pinhole), fx fy cx cy [alpha], either at top level or
//       under distortion_parameters / projection_parameters. camodocal's KB names
//       (k2 k3 k4 k5 mu mv u0 v0) are accepted too: its k2..k5 are cv::fisheye's k1..k4.
//  2. Kalibr camchain (cam0 is read if present, else the top level):
//       camera_model: pinhole  distortion_model: equidistant | radtan
//       intrinsics: [fx, fy, cx, cy]  distortion_coeffs: [...]  resolution: [w, h]
//       (T_cam_imu, T_cn_cnm1, rostopic, cam_overlaps, timeshift_cam_imu are ignored).
// An OpenCV "%YAML:1.0" first line is accepted. Unknown keys are errors.
#include <iosfwd>
#include <string>

#include "estimator/camera/camera_params.h"

namespace skygvins::camera {

// Returns false with *error = "<source>:<line>: <what is wrong>" on any problem; on success the
// parameters are also validated (CameraParams::IsValid).
bool ParseCameraYaml(std::istream& in, CameraParams* out, std::string* error,
                     const std::string& source = "<camera yaml>");

// Writes layout 1 (flat keys), which ParseCameraYaml reads back exactly.
void WriteCameraYaml(const CameraParams& p, std::ostream& out);

}  // namespace skygvins::camera
