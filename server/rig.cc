#include "server/rig.h"

#include "estimator/fusion/options.h"
#include "tools/dataset/camera_params.h"
#include "tools/dataset/dataset_info.h"

namespace skygvins::server {


bool ApplyRigFile(const std::string& path, fusion::EstimatorOptions* opt, std::string* error) {
  dataset::DatasetInfo info;
  if (!dataset::ReadDatasetInfo(path, &info, error)) {
    *error = "estimator.rig_file: " + *error;
    return false;
  }
  opt->imu.rate_hz = info.imu.rate_hz;
  opt->imu.gyro_noise = info.imu.gyroscope_noise_density;
  opt->imu.accel_noise = info.imu.accelerometer_noise_density;
  opt->imu.gyro_walk = info.imu.gyroscope_random_walk;
  opt->imu.accel_walk = info.imu.accelerometer_random_walk;
  opt->imu.gravity_m_s2 = info.imu.gravity_mps2;
  if (info.forward.enabled) {
    if (!dataset::ToCameraParams(info.forward.intrinsics, &opt->forward.camera, error)) {
      *error = path + ": cameras.forward.intrinsics: " + *error;
      return false;
    }
    opt->forward.q_b_c = Eigen::Quaterniond(info.forward.T_b_c.rotation());
    opt->forward.p_b_c = info.forward.T_b_c.translation();
  }
  if (info.sky.enabled) {
    if (!dataset::ToCameraParams(info.sky.intrinsics, &opt->sky.camera, error)) {
      *error = path + ": cameras.sky.intrinsics: " + *error;
      return false;
    }
    opt->sky.q_b_sky = Eigen::Quaterniond(info.sky.T_b_c.rotation());
  }
  opt->p_b_antenna = info.gnss.p_b_ant;
  return true;
}

}  // namespace skygvins::server
