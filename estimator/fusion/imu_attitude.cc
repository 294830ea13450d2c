#include "estimator/fusion/imu_attitude.h"

#include <cmath>

namespace skygvins::fusion {
namespace {
Eigen::Quaterniond ExpQuat(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, w / a));
}
}  // namespace

ImuAttitude::ImuAttitude(double gravity_m_s2, double max_gap_s, int init_samples)
    : gravity_(gravity_m_s2), max_gap_ns_(SecToNs(max_gap_s)), init_samples_(init_samples) {}

void ImuAttitude::Reset() {
  ready_ = false;
  have_last_ = false;
  n_init_ = 0;
  acc_sum_.setZero();
  q_w_b_.setIdentity();
}

bool ImuAttitude::Add(const ImuSample& s) {
  bool no_gap = true;
  if (have_last_) {
    const TimeNs dt_ns = s.t_ns - t_ns_;
    if (dt_ns <= 0) return true;  // the facade already rejects these
    if (dt_ns > max_gap_ns_) {
      ++gaps_;
      no_gap = false;
    } else if (ready_) {
      const double dt = NsToSec(dt_ns);
      q_w_b_ = (q_w_b_ * ExpQuat(0.5 * (gyro_ + s.gyro_rad_s) * dt)).normalized();
    }
  }
  if (!ready_) {
    acc_sum_ += s.accel_m_s2;
    if (++n_init_ >= init_samples_) {
      const Eigen::Vector3d mean = acc_sum_ / n_init_;
      // Accept the tilt only when the mean specific force is close to gravity (near-static or
      // constant velocity); otherwise start again.
      if (std::abs(mean.norm() - gravity_) < 0.5) {
        q_w_b_ = Eigen::Quaterniond::FromTwoVectors(mean, Eigen::Vector3d::UnitZ());
        ready_ = true;
      } else {
        n_init_ = 0;
        acc_sum_.setZero();
      }
    }
  }
  gyro_ = s.gyro_rad_s;
  accel_ = s.accel_m_s2;
  t_ns_ = s.t_ns;
  have_last_ = true;
  return no_gap;
}

}  // namespace skygvins::fusion
