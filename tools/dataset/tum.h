#pragma once
// TUM trajectory files: "t tx ty tz qx qy qz qw" per line (t in seconds; here GPS seconds with 9
// decimals, parsed exactly to ns). Pose T_w_b: body in the ENU frame of the dataset anchor.
#include <iosfwd>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/common/time.h"

namespace skygvins::dataset {

struct StampedPose {
  TimeNs t_ns = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // Hamilton, normalised on read
};

// Timestamps must be strictly increasing; quaternion norm within 1e-3 of 1 (then normalised).
bool ParseTum(std::istream& in, const std::string& source, std::vector<StampedPose>* out, std::string* error);
bool ReadTum(const std::string& path, std::vector<StampedPose>* out, std::string* error);
void WriteTumRow(std::ostream& out, const StampedPose& p);
bool WriteTum(const std::string& path, const std::vector<StampedPose>& poses, std::string* error);

}  // namespace skygvins::dataset
