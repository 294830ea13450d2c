// Integrating the noiseless imu.csv written by the simulator reproduces groundtruth.tum.
#include <gtest/gtest.h>

#include <filesystem>

#include "tools/dataset/dataset.h"
#include "tools/sim/simulator.h"

namespace skygvins::sim {
namespace {

Eigen::Matrix3d Exp(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

TEST(ImuConsistency, NoiselessImuIntegratesToGroundTruth) {
  for (const std::string scenario : {"street01", "bridge01"}) {
    const std::string dir = std::string(SKYGVINS_BINARY_DIR) + "/tests/tools/imu_consistency_" + scenario;
    SimOptions o;
    o.scenario = scenario;
    o.seed = 5;
    o.duration_s = 60;
    o.out_dir = dir;
    o.noiseless = true;
    o.write_gnss = o.write_sky = false;
    std::string err;
    ASSERT_TRUE(RunSimulation(o, &err)) << err;
    dataset::Dataset d;
    ASSERT_TRUE(dataset::LoadDataset(dir, &d, &err)) << err;
    ASSERT_EQ(d.imu.size(), d.groundtruth.size());
    ASSERT_EQ(d.imu.size(), 60u * 200u + 1u);
    const double g = d.info.imu.gravity_mps2;
    // Initial velocity from the ground truth (central difference), then pure IMU integration
    // with the trapezoidal rule in rotation and in world acceleration.
    const double dt = 0.005;
    Eigen::Matrix3d R = d.groundtruth[0].q.toRotationMatrix();
    Eigen::Vector3d p = d.groundtruth[0].p;
    Eigen::Vector3d v = (d.groundtruth[1].p - d.groundtruth[0].p) / dt;
    // One-sided difference is O(dt) off; refine with the accelerometer.
    v -= 0.5 * dt * (R * d.imu[0].accel_mps2 - Eigen::Vector3d(0, 0, g));
    double max_p_err = 0, max_r_err = 0;
    for (size_t k = 0; k + 1 < d.imu.size(); ++k) {
      const auto& m0 = d.imu[k];
      const auto& m1 = d.imu[k + 1];
      const Eigen::Matrix3d R1 = R * Exp(0.5 * (m0.gyro_rad_s + m1.gyro_rad_s) * dt);
      const Eigen::Vector3d a0 = R * m0.accel_mps2 - Eigen::Vector3d(0, 0, g);
      const Eigen::Vector3d a1 = R1 * m1.accel_mps2 - Eigen::Vector3d(0, 0, g);
      p += v * dt + (a0 / 3 + a1 / 6) * dt * dt;
      v += 0.5 * (a0 + a1) * dt;
      R = R1;
      const auto& gt = d.groundtruth[k + 1];
      max_p_err = std::max(max_p_err, (p - gt.p).norm());
      max_r_err = std::max(max_r_err, Eigen::AngleAxisd(gt.q.toRotationMatrix().transpose() * R).angle());
    }
    // After 60 s of dead reckoning (~120 m driven with turns), only discretisation error remains.
    EXPECT_LT(max_p_err, 0.05) << scenario;
    EXPECT_LT(max_r_err * 180 / M_PI, 0.01) << scenario;
    std::filesystem::remove_all(dir);
  }
}

}  // namespace
}  // namespace skygvins::sim
