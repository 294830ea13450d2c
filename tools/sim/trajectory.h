#pragma once
// Smooth, driveable trajectory: the route polyline gets its corners rounded (quadratic Bezier
// over `corner_m` each side), is driven at a speed profile (gentle start, cruise), and the result
// is sampled into a uniform cubic B-spline in time (C2: continuous acceleration, so the IMU sees
// no steps). Orientation follows the velocity (yaw = heading, pitch = climb angle) plus a small
// body sway in roll and pitch. Urban driving is never constant-velocity: the cruise speed varies
// slowly and the body rocks on its suspension; both matter because constant-velocity straight
// driving leaves VIO scale and accelerometer bias unobservable (Wu et al., "VINS on wheels",
// ICRA 2017), a condition no real street drive holds for minutes.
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
  // Slow speed variation around the cruise speed: two sinusoids (periods 25-40 s and 6-10 s)
  // with these relative amplitudes; peak acceleration ~0.2 m/s^2 at 2 m/s (gentle traffic).
  double speed_var_slow = 0.15, speed_var_fast = 0.08;
  // Body sway in roll and pitch: 0.5-1 Hz and 1.5-3 Hz components of these amplitudes (deg),
  // peak rates ~2-3 deg/s, as a wheeled platform rocks on pavement.
  double sway_slow_deg = 0.3, sway_fast_deg = 0.15;
  uint64_t seed = 0;             // phases and periods of the variations
};

class Trajectory {
 public:
  Trajectory(const Route& route, double duration_s, const TrajectoryOptions& opt);
  // t in seconds since the start, clamped to [0, duration].
  TrajectoryState At(double t) const;
  double duration() const { return duration_; }
  double length_m() const { return length_m_; }

 private:
  struct Wave {
    double amp = 0, omega = 0, phase = 0;  // amp * sin(omega t + phase)
  };
  std::vector<Eigen::Vector3d> ctrl_;
  Wave roll_[2], pitch_[2];
  double dt_ = 0.5, duration_ = 0, length_m_ = 0;
};

}  // namespace skygvins::sim
