#include "estimator/sky/backprojection.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "estimator/common/geodesy.h"

namespace skygvins::sky {
namespace {

Eigen::Matrix3d RotZ(double psi) { return Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

bool QuatFinite(const Eigen::Quaterniond& q) { return q.coeffs().allFinite() && q.norm() > 1e-9; }

}  // namespace

const char* VerdictName(Verdict v) {
  switch (v) {
    case Verdict::kLos: return "LOS";
    case Verdict::kNlos: return "NLOS";
    case Verdict::kOutOfView: return "OUT_OF_VIEW";
    case Verdict::kUnknown: return "UNKNOWN";
  }
  return "UNKNOWN";
}

const char* VerdictReasonName(VerdictReason r) {
  switch (r) {
    case VerdictReason::kSkyPixels: return "SKY_PIXELS";
    case VerdictReason::kNonSkyPixels: return "NON_SKY_PIXELS";
    case VerdictReason::kBeyondLens: return "BEYOND_LENS";
    case VerdictReason::kOutsideImage: return "OUTSIDE_IMAGE";
    case VerdictReason::kOutsideValidRegion: return "OUTSIDE_VALID_REGION";
    case VerdictReason::kMaskInvalid: return "MASK_INVALID";
    case VerdictReason::kNonFinite: return "NON_FINITE";
    case VerdictReason::kMaskMismatch: return "MASK_MISMATCH";
  }
  return "NON_FINITE";
}

std::string DescribeVisibility(const SatelliteVisibility& v) {
  constexpr double kRad2Deg = 180.0 / std::numbers::pi;
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%s az %.1f el %.1f px (%.1f, %.1f) sky %.2f -> %s (%s%s%s)", v.id.ToString().c_str(),
                v.az_rad * kRad2Deg, v.el_rad * kRad2Deg, v.uv.x(), v.uv.y(), v.sky_fraction, VerdictName(v.verdict),
                VerdictReasonName(v.reason), v.reason == VerdictReason::kMaskInvalid ? ": " : "",
                v.reason == VerdictReason::kMaskInvalid ? MaskStatusName(v.mask_status) : "");
  return buf;
}

bool BackProjectionOptions::IsValid(std::string* why) const {
  if (neighbourhood_radius_px < 0 || neighbourhood_radius_px > 64) {
    if (why) *why = "neighbourhood_radius_px must be in [0, 64]";
    return false;
  }
  if (!(los_min_sky_fraction > 0.0 && los_min_sky_fraction <= 1.0)) {
    if (why) *why = "los_min_sky_fraction must be in (0, 1]";
    return false;
  }
  return true;
}

Eigen::Vector3d LocalToEcef(const SkyCameraPose& pose, const Eigen::Vector3d& p_w) {
  const Lla a = EcefToLla(pose.anchor_ecef);
  const Eigen::Matrix3d R_ecef_enu = RotEnuFromEcef(a.lat_rad, a.lon_rad).transpose();
  return pose.anchor_ecef + R_ecef_enu * (RotZ(pose.yaw_offset_rad) * p_w);
}

std::vector<SatelliteVisibility> ClassifySatellites(std::span<const SatelliteInput> sats,
                                                    const Eigen::Vector3d& rcv_ecef, const SkyCameraPose& pose,
                                                    const camera::CameraModel& cam, const SegmentationResult& seg,
                                                    const ValidRegion& region, const BackProjectionOptions& opt_in) {
  BackProjectionOptions opt = opt_in;
  if (!opt.IsValid()) opt = BackProjectionOptions{};
  std::vector<SatelliteVisibility> out(sats.size());
  const bool pose_ok = rcv_ecef.allFinite() && rcv_ecef.norm() > 1.0 && pose.anchor_ecef.allFinite() &&
                       pose.anchor_ecef.norm() > 1.0 && std::isfinite(pose.yaw_offset_rad) && QuatFinite(pose.q_w_b) &&
                       QuatFinite(pose.q_b_c);
  const bool sizes_ok = region.Matches(cam.width(), cam.height()) &&
                        (!seg.ok() || (seg.sky.width == cam.width() && seg.sky.height == cam.height() &&
                                       seg.sky.data.size() == static_cast<size_t>(cam.width()) * cam.height()));
  // Rotations, once per call. Direction vectors only: positions cancel in (sat - rcv).
  Eigen::Matrix3d R_c_ecef = Eigen::Matrix3d::Identity(), R_enu_ecef_rcv = Eigen::Matrix3d::Identity();
  if (pose_ok) {
    const Lla anc = EcefToLla(pose.anchor_ecef);
    const Eigen::Matrix3d R_enu_ecef = RotEnuFromEcef(anc.lat_rad, anc.lon_rad);          // eq. 7 (corrected)
    const Eigen::Matrix3d R_w_enu = RotZ(pose.yaw_offset_rad).transpose();               // eq. 9
    const Eigen::Matrix3d R_w_c = pose.q_w_b.normalized().toRotationMatrix() *
                                  pose.q_b_c.normalized().toRotationMatrix();           // eq. 11
    R_c_ecef = R_w_c.transpose() * R_w_enu * R_enu_ecef;                                 // eqs. 8, 10, 12
    const Lla rcv = EcefToLla(rcv_ecef);
    R_enu_ecef_rcv = RotEnuFromEcef(rcv.lat_rad, rcv.lon_rad);
  }
  const int rad = opt.neighbourhood_radius_px;
  for (size_t i = 0; i < sats.size(); ++i) {
    SatelliteVisibility& v = out[i];
    v.id = sats[i].id;
    v.mask_status = seg.status;
    const Eigen::Vector3d d_ecef = sats[i].p_ecef - rcv_ecef;
    if (!pose_ok || !sats[i].p_ecef.allFinite() || d_ecef.norm() < 1.0) {
      v.verdict = Verdict::kUnknown;
      v.reason = VerdictReason::kNonFinite;
      continue;
    }
    const Eigen::Vector3d e = R_enu_ecef_rcv * d_ecef.normalized();
    v.az_rad = std::atan2(e.x(), e.y());
    if (v.az_rad < 0.0) v.az_rad += 2.0 * std::numbers::pi;
    if (v.az_rad >= 2.0 * std::numbers::pi) v.az_rad = 0.0;  // -0 rounding up to 2 pi
    v.el_rad = std::asin(std::clamp(e.z(), -1.0, 1.0));
    if (!sizes_ok) {
      v.verdict = Verdict::kUnknown;
      v.reason = VerdictReason::kMaskMismatch;
      continue;
    }
    const Eigen::Vector3d d_c = R_c_ecef * d_ecef.normalized();
    Eigen::Vector2d uv;
    if (!cam.Project(d_c, &uv)) {
      v.verdict = Verdict::kOutOfView;
      v.reason = VerdictReason::kBeyondLens;
      continue;
    }
    v.projected = true;
    v.uv = uv;
    const int px = static_cast<int>(std::lround(uv.x())), py = static_cast<int>(std::lround(uv.y()));
    if (!cam.InImage(uv)) {
      v.verdict = Verdict::kOutOfView;
      v.reason = VerdictReason::kOutsideImage;
      continue;
    }
    if (!region.Contains(px, py)) {
      v.verdict = Verdict::kOutOfView;
      v.reason = VerdictReason::kOutsideValidRegion;
      continue;
    }
    v.in_image = true;
    if (!seg.ok()) {
      v.verdict = Verdict::kUnknown;
      v.reason = VerdictReason::kMaskInvalid;
      continue;
    }
    int sky = 0, valid = 0;
    for (int y = std::max(0, py - rad); y <= std::min(cam.height() - 1, py + rad); ++y) {
      const RowSpan s = region.rows[static_cast<size_t>(y)];
      const uint8_t* m = seg.sky.row(y);
      for (int x = std::max(s.begin, px - rad); x <= std::min(s.end - 1, px + rad); ++x) {
        ++valid;
        sky += m[x] != 0;
      }
    }
    v.sky_fraction = valid > 0 ? static_cast<double>(sky) / valid : 0.0;
    const bool los = v.sky_fraction >= opt.los_min_sky_fraction;
    v.verdict = los ? Verdict::kLos : Verdict::kNlos;
    v.reason = los ? VerdictReason::kSkyPixels : VerdictReason::kNonSkyPixels;
  }
  return out;
}

}  // namespace skygvins::sky
