#pragma once
// Gravity-aligned attitude from the IMU alone: tilt from the mean specific force of the first
// samples, then gyro integration (midpoint). Yaw is unobservable here (starts at 0). Used by the
// first facade implementation and as the orientation fallback while VIO initializes.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/common/time.h"
#include "estimator/fusion/types.h"

namespace skygvins::fusion {

class ImuAttitude {
 public:
  ImuAttitude(double gravity_m_s2, double max_gap_s, int init_samples = 20);

  // Returns false if the sample came after a gap longer than max_gap_s (the gap is not
  // integrated; attitude is kept).
  bool Add(const ImuSample& s);
  void Reset();

  bool ready() const { return ready_; }
  TimeNs t_ns() const { return t_ns_; }
  const Eigen::Quaterniond& q_w_b() const { return q_w_b_; }
  const Eigen::Vector3d& last_gyro() const { return gyro_; }
  const Eigen::Vector3d& last_accel() const { return accel_; }
  int64_t gaps() const { return gaps_; }

 private:
  double gravity_;
  TimeNs max_gap_ns_;
  int init_samples_;
  bool ready_ = false;
  bool have_last_ = false;
  int n_init_ = 0;
  Eigen::Vector3d acc_sum_ = Eigen::Vector3d::Zero();
  TimeNs t_ns_ = 0;
  Eigen::Quaterniond q_w_b_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d gyro_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_ = Eigen::Vector3d::Zero();
  int64_t gaps_ = 0;
};

}  // namespace skygvins::fusion
