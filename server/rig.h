#pragma once
// The robot's sensor rig for the estimator, read from a dataset.yaml-format file (proto/dataset.md:
// IMU noise and rate, forward and sky camera intrinsics and extrinsics, antenna lever arm).
#include <string>

namespace skygvins::fusion {
struct EstimatorOptions;
}

namespace skygvins::server {

// Fills the rig-dependent fields of *opt; false and *error ("<file>: <key>: ...") on failure.
bool ApplyRigFile(const std::string& path, fusion::EstimatorOptions* opt, std::string* error);

}  // namespace skygvins::server
