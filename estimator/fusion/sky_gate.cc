#include "estimator/fusion/sky_gate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "estimator/camera/camera_model.h"
#include "estimator/common/constants.h"
#include "estimator/common/geodesy.h"
#include "estimator/sky/backprojection.h"
#include "estimator/sky/segmentation.h"
#include "estimator/sky/valid_region.h"

namespace skygvins::fusion {

bool CopyImage(const ImageView& v, OwnedImage* out) {
  const int ch = v.channels();
  if (!v.data || v.width <= 0 || v.height <= 0 || v.width > 8192 || v.height > 8192 || v.stride_bytes < v.width * ch)
    return false;
  out->t_ns = v.t_ns;
  out->width = v.width;
  out->height = v.height;
  out->channels = ch;
  out->data.resize(static_cast<size_t>(v.width) * v.height * ch);
  for (int y = 0; y < v.height; ++y) {
    const uint8_t* src = v.data + static_cast<size_t>(y) * v.stride_bytes;
    uint8_t* dst = out->data.data() + static_cast<size_t>(y) * v.width * ch;
    if (v.format == PixelFormat::kRgb8) {
      for (int x = 0; x < v.width; ++x) {
        dst[3 * x + 0] = src[3 * x + 2];
        dst[3 * x + 1] = src[3 * x + 1];
        dst[3 * x + 2] = src[3 * x + 0];
      }
    } else {
      std::memcpy(dst, src, static_cast<size_t>(v.width) * ch);
    }
  }
  return true;
}

struct SkyGate::Impl {
  std::unique_ptr<camera::CameraModel> cam;
  std::string cam_error;
  sky::ValidRegion region;
  sky::SegmentationOptions seg_opt;
  sky::FrameHistory history;
  sky::SegmentationWorkspace ws;
  sky::SegmentationResult seg;
  sky::BackProjectionOptions bp;
  bool method_ok = false;
};

SkyGate::SkyGate(const EstimatorOptions& options) : impl_(std::make_unique<Impl>()), opt_(options) {
  if (options.mode != EstimatorMode::kSkyGvins) return;
  impl_->bp.neighbourhood_radius_px = options.sky.neighbourhood_radius_px;
  impl_->bp.los_min_sky_fraction = options.sky.los_min_sky_fraction;
  const double margin_rad = options.sky.margin_sigmas * options.sky.attitude_sigma_deg * kDegToRad;
  if (margin_rad > 0.0) {
    // LOS only if the whole neighbourhood within the attitude margin is sky (options.h).
    const double f = std::max(options.sky.camera.fx, options.sky.camera.fy);
    impl_->bp.neighbourhood_radius_px = std::max(1, static_cast<int>(std::ceil(margin_rad * f)));
    impl_->bp.los_min_sky_fraction = 1.0;
  }
  impl_->cam = camera::MakeCameraModel(options.sky.camera, &impl_->cam_error);
  if (impl_->cam) impl_->region = sky::ValidRegion::FromCamera(*impl_->cam);
  // Command-level names: otsu (the paper), local (Table 2 "Local"), ours (the sky module's best).
  const std::string name = options.sky.method == "ours" ? "best" : options.sky.method;
  if (auto m = sky::ParseSegmentationMethod(name)) {
    impl_->seg_opt.method = *m;
    impl_->method_ok = true;
  }
}
SkyGate::~SkyGate() = default;

double SkyGate::PixelSigma(const camera::CameraModel& cam, const Eigen::Vector3d& d_c, const Eigen::Matrix3d& cov_rot_c) {
  Eigen::Vector2d uv;
  Eigen::Matrix<double, 2, 3> J;
  if (!cam.Project(d_c, &uv, &J)) return -1.0;
  Eigen::Matrix3d skew;
  skew << 0.0, -d_c.z(), d_c.y(), d_c.z(), 0.0, -d_c.x(), -d_c.y(), d_c.x(), 0.0;
  const Eigen::Matrix<double, 2, 3> Jr = J * skew;
  const Eigen::Matrix2d P = Jr * cov_rot_c * Jr.transpose();
  // Largest eigenvalue of the symmetric 2x2 pixel covariance.
  const double m = 0.5 * (P(0, 0) + P(1, 1)), d = 0.5 * (P(0, 0) - P(1, 1));
  return std::sqrt(std::max(0.0, m + std::sqrt(d * d + P(0, 1) * P(1, 0))));
}

void SkyGate::AddImage(OwnedImage image, std::optional<BodyAttitude> at_image) {
  images_.push_back(Stored{std::move(image), at_image});
  while (images_.size() > 4) images_.pop_front();
}

void SkyGate::Reset() {
  images_.clear();
  mask_ = Mask{};
  segmented_t_ = -1;
  impl_->history = sky::FrameHistory{};
}

SkyQuery SkyGate::Query(TimeNs t_ns, const std::optional<Attitude>& att) {
  SkyQuery q;
  if (!impl_->cam) {
    q.status = "sky camera model unusable (" + impl_->cam_error + "): elevation mask";
    return q;
  }
  if (!impl_->method_ok) {
    q.status = "sky method '" + opt_.sky.method + "' unknown to the sky module: elevation mask";
    return q;
  }
  const Stored* best_stored = nullptr;
  TimeNs best_dt = 0;
  for (const Stored& st : images_) {
    const TimeNs dt = std::llabs(st.image.t_ns - t_ns);
    if (!best_stored || dt < best_dt) {
      best_stored = &st;
      best_dt = dt;
    }
  }
  const OwnedImage* best = best_stored ? &best_stored->image : nullptr;
  std::ostringstream os;
  bool reused = false;
  if (!best || NsToSec(best_dt) > opt_.sky.max_image_offset_s) {
    // Sky cameras run slower than GNSS (sim: 1 Hz vs 10 Hz). The latest image not newer than the
    // epoch is reused for up to max_mask_reuse_s, back-projected with the attitude at the IMAGE's
    // time (the mask is in that camera frame; the vehicle may turn 10-20 deg/s at a corner). What
    // is left is the translation since the image (the buildings' outline moves little: ~1-2 m of
    // travel in a second).
    const Stored* latest = nullptr;
    for (const Stored& st : images_)
      if (st.image.t_ns <= t_ns && (!latest || st.image.t_ns > latest->image.t_ns)) latest = &st;
    if (latest && NsToSec(t_ns - latest->image.t_ns) <= opt_.sky.max_mask_reuse_s) {
      best_stored = latest;
      best = &latest->image;
      best_dt = t_ns - latest->image.t_ns;
      reused = true;
    } else {
      os << "no sky image within " << opt_.sky.max_image_offset_s << " s (nor one to reuse within "
         << opt_.sky.max_mask_reuse_s << " s before): elevation mask";
      q.status = os.str();
      return q;
    }
  }
  if (!att) {
    q.status = "sky camera attitude in ENU not known yet (yaw offset not aligned): elevation mask";
    return q;
  }
  if (best->width != impl_->cam->width() || best->height != impl_->cam->height()) {
    os << "sky image " << best->width << "x" << best->height << " does not match the sky camera "
       << impl_->cam->width() << "x" << impl_->cam->height() << ": elevation mask";
    q.status = os.str();
    return q;
  }
  if (segmented_t_ != best->t_ns) {
    sky::ImageView v;
    v.width = best->width;
    v.height = best->height;
    v.format = best->channels == 1 ? sky::PixelFormat::kGray8 : sky::PixelFormat::kBgr8;
    v.stride = static_cast<size_t>(best->width) * best->channels;
    v.data = best->data.data();
    sky::Segment(v, impl_->region, impl_->seg_opt, &impl_->history, &impl_->ws, &impl_->seg);
    segmented_t_ = best->t_ns;
    mask_.t_ns = best->t_ns;
    mask_.valid = impl_->seg.ok();
    mask_.reason = impl_->seg.ok() ? "" : std::string(sky::MaskStatusName(impl_->seg.status)) + ": " + impl_->seg.reason;
    mask_.width = impl_->seg.sky.width;
    mask_.height = impl_->seg.sky.height;
    mask_.data = impl_->seg.sky.data;
  }
  const bool image_attitude = best_stored->at_image && best_stored->at_image->frame == att->frame;
  os << "mask " << (impl_->seg.ok() ? "ok" : mask_.reason) << " from " << NsToSec(best_dt) << " s away"
     << (reused ? ", reused" : "") << (image_attitude ? ", attitude at the image time (" : ", attitude at the epoch (")
     << sky::SegmentationMethodName(impl_->seg_opt.method) << ")";
  q.status = os.str();
  sky::SkyCameraPose pose;
  pose.anchor_ecef = att->anchor_ecef;
  pose.yaw_offset_rad = att->psi;
  pose.q_w_b = image_attitude ? best_stored->at_image->q_w_b : att->q_w_b;
  pose.q_b_c = opt_.sky.q_b_sky;
  // Rotation error of the sky camera (camera tangent): body tilt/yaw error rotated into the camera,
  // plus the yaw offset's about the world vertical (R_enu_w = Rz(psi) perturbs d_w by [d_w]x e_z dpsi).
  const Eigen::Matrix3d cov_rot_b = image_attitude ? best_stored->at_image->cov_rot_b : att->cov_rot_b;
  const Eigen::Matrix3d R_b_c = pose.q_b_c.normalized().toRotationMatrix();
  const Eigen::Matrix3d R_w_c = pose.q_w_b.normalized().toRotationMatrix() * R_b_c;
  const Eigen::Vector3d z_c = R_w_c.transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Matrix3d cov_rot_c =
      R_b_c.transpose() * cov_rot_b * R_b_c + std::max(0.0, att->psi_var) * z_c * z_c.transpose();
  const Lla anc = EcefToLla(pose.anchor_ecef);
  const Eigen::Matrix3d R_c_ecef = R_w_c.transpose() *
                                   Eigen::AngleAxisd(pose.yaw_offset_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix().transpose() *
                                   RotEnuFromEcef(anc.lat_rad, anc.lon_rad);
  const double max_sigma_px = opt_.sky.max_attitude_sigma_px;
  Impl* impl = impl_.get();
  q.classify = [impl, pose, cov_rot_c, R_c_ecef, max_sigma_px](const Eigen::Vector3d& sat_ecef,
                                                               const Eigen::Vector3d& rcv_ecef, Eigen::Vector2d* px,
                                                               bool* has_px, std::string* why) {
    const sky::SatelliteInput in{SatId{}, sat_ecef};
    const std::vector<sky::SatelliteVisibility> v = sky::ClassifySatellites(
        std::span<const sky::SatelliteInput>(&in, 1), rcv_ecef, pose, *impl->cam, impl->seg, impl->region, impl->bp);
    if (v.empty()) {
      *why = "not classified";
      return SkyVerdict::kUnknown;
    }
    *has_px = v[0].projected;
    if (v[0].projected) *px = v[0].uv;
    *why = std::string(sky::VerdictName(v[0].verdict)) + " (" + sky::VerdictReasonName(v[0].reason) + ")";
    if (v[0].verdict != sky::Verdict::kLos && v[0].verdict != sky::Verdict::kNlos) return SkyVerdict::kUnknown;
    const double sigma_px = PixelSigma(*impl->cam, R_c_ecef * (sat_ecef - rcv_ecef).normalized(), cov_rot_c);
    char buf[96];
    if (max_sigma_px > 0.0 && sigma_px > max_sigma_px) {
      std::snprintf(buf, sizeof(buf), "UNKNOWN (attitude sigma %.1f px > %.1f px; mask said %s)", sigma_px, max_sigma_px,
                    sky::VerdictName(v[0].verdict));
      *why = buf;
      return SkyVerdict::kUnknown;
    }
    std::snprintf(buf, sizeof(buf), ", attitude sigma %.1f px", sigma_px);
    *why += buf;
    return v[0].verdict == sky::Verdict::kLos ? SkyVerdict::kLos : SkyVerdict::kNlos;
  };
  return q;
}

}  // namespace skygvins::fusion
