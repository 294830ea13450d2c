#include "server/rig.h"

#include "estimator/fusion/options.h"
#include "tools/dataset/dataset_info.h"

namespace skygvins::server {

namespace {
camera::CameraParams ToCamera(const dataset::CameraIntrinsics& in) {
  camera::CameraParams c;
  c.model = in.model == "kannala_brandt" ? camera::CameraModelType::kKannalaBrandt : camera::CameraModelType::kPinholeRadtan;
  c.width = in.width;
  c.height = in.height;
  c.fx = in.fx;
  c.fy = in.fy;
  c.cx = in.cx;
  c.cy = in.cy;
  c.alpha = in.alpha;
  for (int i = 0; i < 4; ++i) c.dist[i] = in.k[i];
  c.fov_deg = in.fov_deg;
  return c;
}
}  // namespace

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
    opt->forward.camera = ToCamera(info.forward.intrinsics);
    opt->forward.q_b_c = Eigen::Quaterniond(info.forward.T_b_c.rotation());
    opt->forward.p_b_c = info.forward.T_b_c.translation();
  }
  if (info.sky.enabled) {
    opt->sky.camera = ToCamera(info.sky.intrinsics);
    opt->sky.q_b_sky = Eigen::Quaterniond(info.sky.T_b_c.rotation());
  }
  opt->p_b_antenna = info.gnss.p_b_ant;
  return true;
}

}  // namespace skygvins::server
