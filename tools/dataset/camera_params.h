#pragma once
// dataset.yaml camera intrinsics -> the estimator's camera parameters (one conversion for the
// server's rig file, `skygvins run`, the benches and the tests).
#include <string>

#include "estimator/camera/camera_params.h"
#include "tools/dataset/dataset_info.h"

namespace skygvins::dataset {

// False with *why if the model name is unknown or the parameters are invalid.
bool ToCameraParams(const CameraIntrinsics& in, camera::CameraParams* out, std::string* why);

}  // namespace skygvins::dataset
