#pragma once
// imu.csv in the EuRoC layout: timestamp [ns], w_x, w_y, w_z [rad/s], a_x, a_y, a_z [m/s^2]
// (body = IMU frame, specific force). Timestamps strictly increasing.
#include <iosfwd>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimator/common/time.h"

namespace skygvins::dataset {

struct ImuSample {
  TimeNs t_ns = 0;
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();
};

bool ParseImuCsv(std::istream& in, const std::string& source, std::vector<ImuSample>* out, std::string* error);
bool ReadImuCsv(const std::string& path, std::vector<ImuSample>* out, std::string* error);
void WriteImuCsvHeader(std::ostream& out);
void WriteImuCsvRow(std::ostream& out, const ImuSample& s);

}  // namespace skygvins::dataset
