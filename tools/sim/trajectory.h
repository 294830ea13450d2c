#pragma once
// Smooth, driveable trajectory: the route polyline gets its corners rounded (quadratic Bezier
// over `corner_m` each side), is driven at a speed profile (gentle start, cruise), and the result
// is sampled into a uniform cubic B-spline in time (C2: continuous acceleration, so the IMU sees
// no steps). Orientation follows the velocity: yaw = heading, pitch = climb angle, roll = 0.
// Body frame FLU (x forward, y left, z up); world ENU at the anchor.
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "tools/sim/scenario.h"

namespace skygvins::sim {

struct TrajectoryState {
  Eigen::Vector3d p_w, v_w, a_w;      // position, velocity, acceleration in the world
  Eigen::Quaterniond q_w_b;           // body orientation
  Eigen::Vector3d omega_b;            // angular velocity in the body frame
};

struct TrajectoryOptions {
  double speed_mps = 2.0;
  double start_speed_mps = 0.5;  // robot is already rolling at t = 0 (heading defined)
  double ramp_s = 6.0;           // time to reach cruise speed
  double corner_m = 7.0;         // corner rounding distance each side of a turn
  double knot_dt_s = 0.5;        // B-spline knot spacing
};

class Trajectory {
 public:
  Trajectory(const Route& route, double duration_s, const TrajectoryOptions& opt);
  // t in seconds since the start, clamped to [0, duration].
  TrajectoryState At(double t) const;
  double duration() const { return duration_; }
  double length_m() const { return length_m_; }

 private:
  std::vector<Eigen::Vector3d> ctrl_;
  double dt_ = 0.5, duration_ = 0, length_m_ = 0;
};

}  // namespace skygvins::sim
