#pragma once
// Image front end: Shi-Tomasi corners with a minimum distance, pyramidal Lucas-Kanade
// tracking frame to frame, and outlier rejection by a fundamental-matrix RANSAC on
// undistorted points (VINS-Mono feature_tracker, re-implemented). Options: a reference patch per
// feature (reference_mode) and a long-baseline epipolar test against occlusion-edge corners
// (epipolar_span_frames).
#include <memory>
#include <vector>

#include "estimator/vio/camera_projection.h"
#include "estimator/vio/vio_options.h"
#include "estimator/vio/vio_types.h"

namespace skygvins::vio {

class FeatureTracker {
 public:
  FeatureTracker(const FrontEndOptions& options, std::shared_ptr<const CameraProjection> camera);
  ~FeatureTracker();
  // Tracks into `image` and returns the features (id, distorted pixel) of this frame.
  std::vector<FeatureObservation> Track(const GrayImageView& image);
  void Reset();
  int last_tracked() const { return last_tracked_; }        // kept from previous frame
  int last_ransac_rejected() const { return last_rejected_; }
  int last_reanchored() const { return last_reanchored_; }  // given a new reference patch (reference_mode)
  // Tracks the long-baseline epipolar test (FrontEndOptions::epipolar_span_frames) ended this frame.
  const std::vector<uint64_t>& last_epipolar_rejected() const { return last_epipolar_rejected_; }

 private:
  struct State;
  FrontEndOptions options_;
  std::shared_ptr<const CameraProjection> camera_;
  std::unique_ptr<State> state_;
  int last_tracked_ = 0;
  int last_rejected_ = 0;
  int last_reanchored_ = 0;
  std::vector<uint64_t> last_epipolar_rejected_;
};

}  // namespace skygvins::vio
