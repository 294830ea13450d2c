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
  };
  // Verdict source for the epoch at t_ns (nullopt attitude: yaw not aligned yet -> no verdicts,
  // with the reason in status). The nearest image is segmented once and cached. The body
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
