#pragma once
// Wraps an estimator/camera model (pinhole-radtan or Kannala-Brandt) as the VIO front end's
// CameraProjection: Lift undistorts through the model's Unproject.
#include <memory>

#include "estimator/camera/camera_model.h"
#include "estimator/vio/camera_projection.h"

namespace skygvins::vio {

std::shared_ptr<CameraProjection> MakeCameraProjection(std::shared_ptr<const camera::CameraModel> model);

}  // namespace skygvins::vio
