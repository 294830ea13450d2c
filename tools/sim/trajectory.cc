#include "tools/sim/trajectory.h"

#include <algorithm>
#include <cmath>

#include "tools/sim/rng.h"

namespace skygvins::sim {
namespace {

// Dense resampling of the rounded route with cumulative arc length.
struct Path {
  std::vector<Eigen::Vector3d> pts;
  std::vector<double> s;
  Eigen::Vector3d At(double sq) const {
    if (sq <= 0) {  // extrapolate straight back along the first segment
      const Eigen::Vector3d d = (pts[1] - pts[0]).normalized();
      return pts[0] + d * sq;
    }
    if (sq >= s.back()) {
      const Eigen::Vector3d d = (pts.back() - pts[pts.size() - 2]).normalized();
      return pts.back() + d * (sq - s.back());
    }
    const size_t k = std::upper_bound(s.begin(), s.end(), sq) - s.begin();
    const double f = (sq - s[k - 1]) / (s[k] - s[k - 1]);
    return pts[k - 1] + f * (pts[k] - pts[k - 1]);
  }
};

Path RoundCorners(const std::vector<Eigen::Vector3d>& w, double corner) {
  Path path;
  auto add = [&](const Eigen::Vector3d& p) {
    if (!path.pts.empty() && (p - path.pts.back()).norm() < 1e-6) return;
    path.s.push_back(path.pts.empty() ? 0.0 : path.s.back() + (p - path.pts.back()).norm());
    path.pts.push_back(p);
  };
  add(w[0]);
  for (size_t k = 1; k + 1 < w.size(); ++k) {
    const Eigen::Vector3d a = w[k - 1], b = w[k], c = w[k + 1];
    const double lab = (b - a).norm(), lbc = (c - b).norm();
    const double d = std::min({corner, 0.45 * lab, 0.45 * lbc});
    const Eigen::Vector3d p0 = b + (a - b) / lab * d, p2 = b + (c - b) / lbc * d;
    add(p0);
    for (int i = 1; i <= 20; ++i) {  // quadratic Bezier p0 -> b -> p2
      const double u = i / 20.0;
      add((1 - u) * (1 - u) * p0 + 2 * u * (1 - u) * b + u * u * p2);
    }
  }
  add(w.back());
  return path;
}

}  // namespace

Trajectory::Trajectory(const Route& route, double duration_s, const TrajectoryOptions& opt)
    : dt_(opt.knot_dt_s), duration_(duration_s) {
  const Path path = RoundCorners(route.waypoints, opt.corner_m);
  Rng rng(opt.seed, static_cast<uint64_t>(RngStream::kMotion));
  const double two_pi = 2.0 * M_PI, deg = M_PI / 180.0;
  auto wave = [&](double amp, double period_lo, double period_hi) {
    Wave w;
    w.amp = amp;
    w.omega = two_pi / rng.Uniform(period_lo, period_hi);
    w.phase = rng.Uniform(0.0, two_pi);
    return w;
  };
  const Wave speed_slow = wave(opt.speed_var_slow, 25.0, 40.0), speed_fast = wave(opt.speed_var_fast, 6.0, 10.0);
  roll_[0] = wave(opt.sway_slow_deg * deg, 1.0, 2.0);
  roll_[1] = wave(opt.sway_fast_deg * deg, 1.0 / 3.0, 1.0 / 1.5);
  pitch_[0] = wave(opt.sway_slow_deg * deg, 1.0, 2.0);
  pitch_[1] = wave(opt.sway_fast_deg * deg, 1.0 / 3.0, 1.0 / 1.5);
  // Speed: v(t) = [v0 + (v1 - v0) smoothstep(t / ramp)] * (1 + slow(t) + fast(t)), the variation
  // faded in over the ramp so the start stays gentle; arc length by Simpson integration.
  auto speed = [&](double t) {
    const double v0 = opt.start_speed_mps, v1 = opt.speed_mps, T = opt.ramp_s;
    const double x = std::clamp(t / T, 0.0, 1.0), ss = x * x * (3 - 2 * x);
    const double var = speed_slow.amp * std::sin(speed_slow.omega * t + speed_slow.phase) +
                       speed_fast.amp * std::sin(speed_fast.omega * t + speed_fast.phase);
    return (v0 + (v1 - v0) * ss) * (1.0 + ss * var);
  };
  const int n = static_cast<int>(std::ceil(duration_s / dt_)) + 4;
  ctrl_.resize(n);
  // Control point k sits at time (k - 1) * dt, see At(); point 0 (t = -dt) extrapolates back at v0.
  constexpr int kSub = 16;  // Simpson panels per knot interval
  double s_acc = 0.0;
  ctrl_[0] = path.At(-opt.start_speed_mps * dt_);
  ctrl_[1] = path.At(0.0);
  for (int k = 2; k < n; ++k) {
    const double ta = (k - 2) * dt_, h = dt_ / kSub;
    for (int q = 0; q < kSub; ++q) {
      const double a = ta + q * h;
      s_acc += h / 6.0 * (speed(a) + 4.0 * speed(a + 0.5 * h) + speed(a + h));
    }
    ctrl_[k] = path.At(s_acc);
    if ((k - 1) * dt_ <= duration_s) length_m_ = s_acc;
  }
}

TrajectoryState Trajectory::At(double t) const {
  t = std::clamp(t, 0.0, duration_);
  int i = static_cast<int>(std::floor(t / dt_));
  i = std::clamp(i, 0, static_cast<int>(ctrl_.size()) - 4);
  const double u = t / dt_ - i;
  const Eigen::Vector3d& c0 = ctrl_[i];
  const Eigen::Vector3d& c1 = ctrl_[i + 1];
  const Eigen::Vector3d& c2 = ctrl_[i + 2];
  const Eigen::Vector3d& c3 = ctrl_[i + 3];
  // Uniform cubic B-spline basis and its derivatives.
  const double u2 = u * u, u3 = u2 * u;
  const double b0 = (1 - u) * (1 - u) * (1 - u) / 6, b1 = (3 * u3 - 6 * u2 + 4) / 6;
  const double b2 = (-3 * u3 + 3 * u2 + 3 * u + 1) / 6, b3 = u3 / 6;
  const double d0 = -(1 - u) * (1 - u) / 2, d1 = (3 * u2 - 4 * u) / 2, d2 = (-3 * u2 + 2 * u + 1) / 2, d3 = u2 / 2;
  const double e0 = 1 - u, e1 = 3 * u - 2, e2 = -3 * u + 1, e3 = u;
  TrajectoryState s;
  s.p_w = b0 * c0 + b1 * c1 + b2 * c2 + b3 * c3;
  s.v_w = (d0 * c0 + d1 * c1 + d2 * c2 + d3 * c3) / dt_;
  s.a_w = (e0 * c0 + e1 * c1 + e2 * c2 + e3 * c3) / (dt_ * dt_);
  const Eigen::Vector3d& v = s.v_w;
  const Eigen::Vector3d& a = s.a_w;
  const double h2 = v.x() * v.x() + v.y() * v.y(), h = std::sqrt(h2);
  const double yaw = std::atan2(v.y(), v.x());
  const double pitch = std::atan2(v.z(), h);
  const double yaw_rate = (v.x() * a.y() - v.y() * a.x()) / h2;
  const double h_dot = (v.x() * a.x() + v.y() * a.y()) / h;
  const double pitch_rate = (h * a.z() - v.z() * h_dot) / (h2 + v.z() * v.z());
  // R_w_b = Rz(yaw) * Ry(-pitch) * Ry(-sway_pitch) * Rx(sway_roll): nose-up pitch rotates
  // forward x towards +z; the sway is a small body rotation on top of the path attitude.
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d R_path = Rz * Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d omega_w = yaw_rate * Eigen::Vector3d::UnitZ() - pitch_rate * (Rz * Eigen::Vector3d::UnitY());
  double sp = 0, sp_dot = 0, sr = 0, sr_dot = 0;
  for (const Wave& w : pitch_) {
    sp += w.amp * std::sin(w.omega * t + w.phase);
    sp_dot += w.amp * w.omega * std::cos(w.omega * t + w.phase);
  }
  for (const Wave& w : roll_) {
    sr += w.amp * std::sin(w.omega * t + w.phase);
    sr_dot += w.amp * w.omega * std::cos(w.omega * t + w.phase);
  }
  const Eigen::Matrix3d Rp = Eigen::AngleAxisd(-sp, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d Rr = Eigen::AngleAxisd(sr, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d R_sway = Rp * Rr;
  const Eigen::Matrix3d R = R_path * R_sway;
  s.q_w_b = Eigen::Quaterniond(R);
  // Body rate: path rate seen through the sway, plus the sway's own rate (Rp then Rr).
  const Eigen::Vector3d omega_sway = Rr.transpose() * (-sp_dot * Eigen::Vector3d::UnitY()) + sr_dot * Eigen::Vector3d::UnitX();
  s.omega_b = R_sway.transpose() * (R_path.transpose() * omega_w) + omega_sway;
  return s;
}

}  // namespace skygvins::sim
