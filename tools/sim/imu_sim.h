#pragma once
// IMU samples from the trajectory's analytic derivatives: gyro = omega_b, accel = specific force
// R_w_b^T (a_w + g e_z), plus white noise and bias random walk (Kalibr continuous-time model:
// discrete sigma = density * sqrt(rate), bias step sigma = random_walk * sqrt(dt)).
// Earth rotation is not included (below consumer-MEMS noise; VINS-style models ignore it).
#include <cstdint>

#include <Eigen/Core>

#include "tools/dataset/dataset_info.h"
#include "tools/dataset/imu_csv.h"
#include "tools/sim/rng.h"
#include "tools/sim/trajectory.h"

namespace skygvins::sim {

class ImuSim {
 public:
  ImuSim(const dataset::ImuInfo& info, uint64_t seed, bool noiseless);
  // Sample at time t (seconds since start, stamped t_ns); advances the bias random walk by 1/rate.
  dataset::ImuSample Sample(const Trajectory& traj, double t, TimeNs t_ns);
  const Eigen::Vector3d& gyro_bias() const { return bg_; }
  const Eigen::Vector3d& accel_bias() const { return ba_; }

 private:
  dataset::ImuInfo info_;
  Rng rng_;
  bool noiseless_;
  Eigen::Vector3d bg_ = Eigen::Vector3d::Zero(), ba_ = Eigen::Vector3d::Zero();
};

// The noiseless measurement (used by the simulator and by the consistency test).
dataset::ImuSample TrueImu(const TrajectoryState& s, double gravity, TimeNs t_ns);

}  // namespace skygvins::sim
