#pragma once
// Sky gate: keeps the most recent sky images (copied, bounded), picks the one nearest to a GNSS
// epoch within options.sky.max_image_offset_s, segments it with the configured method and
// classifies satellite lines of sight by back-projection into the fisheye image.
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/camera/camera_model.h"
#include "estimator/fusion/gnss_frontend.h"
#include "estimator/fusion/options.h"
#include "estimator/fusion/types.h"

namespace skygvins::fusion {

struct OwnedImage {
  TimeNs t_ns = 0;
  int width = 0;
  int height = 0;
  int channels = 1;          // 1 grey, 3 BGR (RGB input is converted on copy)
  std::vector<uint8_t> data; // tightly packed
};

// Copies a view into a packed image (RGB -> BGR). Returns false for an unusable view.
bool CopyImage(const ImageView& view, OwnedImage* out);

class SkyGate {
 public:
  explicit SkyGate(const EstimatorOptions& options);
  ~SkyGate();

  // Body attitude in a local world frame at one instant; frame names that world frame (e.g. the
  // VIO's, numbered by its resets, or the IMU-only attitude's): attitudes compare only within one.
  struct BodyAttitude {
    Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();
    int frame = 0;
    // Covariance of the rotation error in the body tangent (q_w_b * Exp(dtheta)), rad^2; zero
    // when the source has none (the IMU-only attitude).
    Eigen::Matrix3d cov_rot_b = Eigen::Matrix3d::Zero();
  };
  // at_image: the body attitude when the image was taken, if known. The mask lives in the camera
  // frame of that instant, so satellites are back-projected with it (not with the attitude of a
  // later GNSS epoch: the vehicle may have turned since).
  void AddImage(OwnedImage image, std::optional<BodyAttitude> at_image = std::nullopt);
  void Reset();

  // Attitude of the sky camera: local world -> ENU by psi, body attitude, extrinsic.
  struct Attitude {
    Eigen::Vector3d anchor_ecef = Eigen::Vector3d::Zero();
    double psi = 0.0;
    Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();  // at the GNSS epoch
    int frame = 0;                                              // world frame of q_w_b (BodyAttitude)
    Eigen::Matrix3d cov_rot_b = Eigen::Matrix3d::Zero();        // of q_w_b, as BodyAttitude
    double psi_var = 0.0;                                       // of psi, rad^2
  };
  // 1-sigma pixel error (largest axis) of the projection of direction d_c (sky camera frame) for a
  // camera rotation error with covariance cov_rot_c (camera tangent, rad^2); negative if d_c does
  // not project. First order: d_c moves by [d_c]x dtheta_c, the pixel by J_proj of that.
  static double PixelSigma(const camera::CameraModel& cam, const Eigen::Vector3d& d_c, const Eigen::Matrix3d& cov_rot_c);
  // Verdict source for the epoch at t_ns (nullopt attitude: yaw not aligned yet -> no verdicts,
  // with the reason in status). A satellite whose projection is uncertain by more than
  // sky.max_attitude_sigma_px (attitude covariance) gets UNKNOWN: the elevation mask decides. The nearest image is segmented once and cached. The body
  // attitude at the image's time replaces attitude.q_w_b when it was recorded in the same frame.
  SkyQuery Query(TimeNs t_ns, const std::optional<Attitude>& attitude);

  struct Mask {
    TimeNs t_ns = 0;
    int width = 0, height = 0;
    std::vector<uint8_t> data;
    bool valid = false;
    std::string reason;
  };
  const Mask& last_mask() const { return mask_; }
  TimeNs last_image_t_ns() const { return images_.empty() ? 0 : images_.back().image.t_ns; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  struct Stored {
    OwnedImage image;
    std::optional<BodyAttitude> at_image;
  };
  std::deque<Stored> images_;
  TimeNs segmented_t_ = -1;
  Mask mask_;
  EstimatorOptions opt_;
};

}  // namespace skygvins::fusion
