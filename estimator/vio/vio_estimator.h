#pragma once
// VINS-Mono-style monocular visual-inertial odometry (the local half of GVINS).
//
// Feed time-ordered input (the fusion facade owns reordering):
//   AddImu(sample)           IMU at any rate
//   AddFeatureFrame(frame)   tracks in pixels (id, u, v), undistorted by the camera model
//   AddImage(t, image)       grayscale image; tracked internally (corners + KLT + F-RANSAC)
// A frame is processed once IMU data reaches its timestamp; frames waiting longer than
// `max_pending_frames` are dropped with a reason. Nothing blocks and nothing throws.
//
// Output: WindowStates(), LatestPose() (IMU-rate propagation with covariance), Health()
// (state + reasons: why initialization has not finished, why a reset happened), and
// per-solve timing. Extra factors: AddFactorProvider (see window_factor_provider.h).
#include <memory>
#include <optional>
#include <vector>

#include "estimator/vio/camera_projection.h"
#include "estimator/vio/vio_options.h"
#include "estimator/vio/vio_types.h"
#include "estimator/vio/window_factor_provider.h"

namespace skygvins::vio {

class VioEstimator {
 public:
  // `camera` maps pixels to bearings; it must outlive nothing (shared ownership).
  // Invalid options: the estimator stays in kWaitingForData and every input is refused;
  // check ValidOptions() / OptionsError().
  VioEstimator(const VioOptions& options, std::shared_ptr<const CameraProjection> camera);
  ~VioEstimator();
  VioEstimator(const VioEstimator&) = delete;
  VioEstimator& operator=(const VioEstimator&) = delete;

  bool ValidOptions() const;
  const std::string& OptionsError() const;

  InputStatus AddImu(const ImuSample& sample);
  InputStatus AddFeatureFrame(const FeatureFrame& frame);
  // The image is tracked immediately (its pixels are not retained).
  InputStatus AddImage(TimeNs t_ns, const GrayImageView& image);

  // Non-owning; providers must outlive the estimator or be removed.
  void AddFactorProvider(WindowFactorProvider* provider);
  void RemoveFactorProvider(WindowFactorProvider* provider);

  VioState State() const;
  VioHealth Health() const;
  // States of the window (oldest first); empty before initialization.
  std::vector<WindowState> WindowStates() const;
  // Newest optimized keyframe/frame state (the window's last); nullopt before init.
  std::optional<WindowState> NewestState() const;
  // Latest IMU-propagated pose; valid=false before init or when propagated too long.
  PoseEstimate LatestPose() const;
  // Timing of every solve so far (bounded: the most recent 100000).
  const std::vector<SolveTiming>& SolveTimings() const;
  // Number of frames processed (tracks or images), keyframes among them.
  int FramesProcessed() const;
  int KeyframesAdded() const;
  // Features of the newest frame from the image front end (id, pixel) for display.
  std::vector<FeatureObservation> LastTrackedFeatures() const;

  // Clears everything and starts initialization again, recording `reason` as a reset.
  void Reset(const std::string& reason);

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace skygvins::vio
