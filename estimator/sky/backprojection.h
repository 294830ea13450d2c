#pragma once
// Satellite back-projection into the sky camera and LOS/NLOS verdicts (paper eqs. 7-16).
// Chain: satellite and receiver ECEF -> ENU at the anchor (R_enu_ecef, the correct form of eq. 7,
// from estimator/common/geodesy.h) -> local world w by the yaw offset psi (R_enu_w = Rz(psi), the
// GVINS convention) -> body b by the attitude q_w_b -> sky camera c by the extrinsic q_b_c
// (eq. 11: R_w_c = R_w_b R_b_c) -> pixel through the fisheye model (eqs. 13-16).
// As the paper, the antenna and the sky camera are taken to be at the same point.
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/camera/camera_model.h"
#include "estimator/common/sat_id.h"
#include "estimator/sky/segmentation.h"
#include "estimator/sky/valid_region.h"

namespace skygvins::sky {

struct SkyCameraPose {
  Eigen::Vector3d anchor_ecef = Eigen::Vector3d::Zero();  // origin of ENU (n) and of w
  double yaw_offset_rad = 0.0;                            // psi: R_enu_w = Rz(psi)
  Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();  // body attitude in w
  Eigen::Quaterniond q_b_c = Eigen::Quaterniond::Identity();  // sky camera in body (extrinsic)
};

// Receiver ECEF from a position in the local world frame (eqs. 8-10 inverted).
Eigen::Vector3d LocalToEcef(const SkyCameraPose& pose, const Eigen::Vector3d& p_w);

struct SatelliteInput {
  SatId id;
  Eigen::Vector3d p_ecef = Eigen::Vector3d::Zero();  // at signal transmission time
};

enum class Verdict : uint8_t { kLos, kNlos, kOutOfView, kUnknown };
const char* VerdictName(Verdict v);  // "LOS", "NLOS", "OUT_OF_VIEW", "UNKNOWN"

enum class VerdictReason : uint8_t {
  kSkyPixels,          // LOS: neighbourhood sky fraction >= threshold
  kNonSkyPixels,       // NLOS: below it
  kBeyondLens,         // OUT_OF_VIEW: incidence angle beyond the lens' valid range
  kOutsideImage,       // OUT_OF_VIEW: projects outside the image rectangle
  kOutsideValidRegion, // OUT_OF_VIEW: inside the image but outside the lens circle
  kMaskInvalid,        // UNKNOWN: the mask is degenerate (see mask_status)
  kNonFinite,          // UNKNOWN: non-finite satellite/receiver/pose input
  kMaskMismatch,       // UNKNOWN: mask/region size differs from the camera's image size
};
const char* VerdictReasonName(VerdictReason r);  // "SKY_PIXELS", "NON_SKY_PIXELS", ...

struct SatelliteVisibility {
  SatId id;
  double az_rad = 0.0;  // at the receiver, clockwise from north
  double el_rad = 0.0;
  Eigen::Vector2d uv = Eigen::Vector2d::Constant(-1.0);  // pixel; valid when projected
  bool projected = false;   // the direction is inside the lens' valid range
  bool in_image = false;    // projected and inside the image rectangle and the valid region
  double sky_fraction = -1; // sky share of the valid pixels in the neighbourhood; -1 if not computed
  Verdict verdict = Verdict::kUnknown;
  VerdictReason reason = VerdictReason::kNonFinite;
  MaskStatus mask_status = MaskStatus::kOk;  // the mask's status when reason == kMaskInvalid
};

// e.g. "G05 az 123.4 el 45.6 px (640.2, 511.9) sky 0.92 -> LOS (SKY_PIXELS)".
std::string DescribeVisibility(const SatelliteVisibility& v);

struct BackProjectionOptions {
  int neighbourhood_radius_px = 3;     // square (2r+1)^2 window around the pixel
  double los_min_sky_fraction = 0.5;   // LOS if at least this share of the window is sky
  bool IsValid(std::string* why = nullptr) const;
};

// Pure function: one entry per input satellite, in input order. The mask (seg.sky) and region
// must have the camera's image size; a degenerate mask gives UNKNOWN for every satellite (with
// the mask's status) but still reports az/el and pixel, so the caller can fall back (e.g. to an
// elevation mask).
std::vector<SatelliteVisibility> ClassifySatellites(std::span<const SatelliteInput> sats,
                                                    const Eigen::Vector3d& rcv_ecef, const SkyCameraPose& pose,
                                                    const camera::CameraModel& cam, const SegmentationResult& seg,
                                                    const ValidRegion& region, const BackProjectionOptions& opt);

}  // namespace skygvins::sky
