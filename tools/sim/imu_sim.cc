#include "tools/sim/imu_sim.h"

#include <cmath>

namespace skygvins::sim {

dataset::ImuSample TrueImu(const TrajectoryState& s, double gravity, TimeNs t_ns) {
  dataset::ImuSample m;
  m.t_ns = t_ns;
  m.gyro_rad_s = s.omega_b;
  m.accel_mps2 = s.q_w_b.conjugate() * (s.a_w + Eigen::Vector3d(0, 0, gravity));
  return m;
}

ImuSim::ImuSim(const dataset::ImuInfo& info, uint64_t seed, bool noiseless)
    : info_(info), rng_(seed, static_cast<uint64_t>(RngStream::kImu)), noiseless_(noiseless) {
  if (!noiseless_) {
    // Turn-on biases of a consumer MEMS IMU (ICM-20689-class datasheets: gyro offset ~ +-1 deg/s
    // before calibration, accel ~ +-50 mg; we draw a calibrated residual of 0.1 deg/s and 20 mg).
    for (int i = 0; i < 3; ++i) bg_[i] = rng_.Normal(0.1 * 3.14159265358979 / 180.0);
    for (int i = 0; i < 3; ++i) ba_[i] = rng_.Normal(0.02 * 9.80665);
  }
}

dataset::ImuSample ImuSim::Sample(const Trajectory& traj, double t, TimeNs t_ns) {
  dataset::ImuSample m = TrueImu(traj.At(t), info_.gravity_mps2, t_ns);
  if (noiseless_) return m;
  const double rate = info_.rate_hz, dt = 1.0 / rate;
  const double sg = info_.gyroscope_noise_density * std::sqrt(rate);
  const double sa = info_.accelerometer_noise_density * std::sqrt(rate);
  for (int i = 0; i < 3; ++i) {
    m.gyro_rad_s[i] += bg_[i] + rng_.Normal(sg);
    m.accel_mps2[i] += ba_[i] + rng_.Normal(sa);
  }
  const double swg = info_.gyroscope_random_walk * std::sqrt(dt);
  const double swa = info_.accelerometer_random_walk * std::sqrt(dt);
  for (int i = 0; i < 3; ++i) {
    bg_[i] += rng_.Normal(swg);
    ba_[i] += rng_.Normal(swa);
  }
  return m;
}

}  // namespace skygvins::sim
