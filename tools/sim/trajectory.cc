#include "tools/sim/trajectory.h"

#include <algorithm>
#include <cmath>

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
  // Arc length driven by time t: v(t) = v0 + (v1 - v0) * smoothstep(t / ramp), integrated exactly.
  auto s_of_t = [&](double t) {
    const double v0 = opt.start_speed_mps, v1 = opt.speed_mps, T = opt.ramp_s;
    if (t <= 0) return v0 * t;
    if (t >= T) return v0 * T + (v1 - v0) * T * 0.5 + v1 * (t - T);
    const double x = t / T;  // integral of 3x^2 - 2x^3 is x^3 - x^4/2
    return v0 * t + (v1 - v0) * T * (x * x * x - 0.5 * x * x * x * x);
  };
  const int n = static_cast<int>(std::ceil(duration_s / dt_)) + 4;
  ctrl_.resize(n);
  // Control point k sits at time (k - 1) * dt, see At().
  for (int k = 0; k < n; ++k) ctrl_[k] = path.At(s_of_t((k - 1) * dt_));
  length_m_ = s_of_t(duration_s);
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
  // R_w_b = Rz(yaw) * Ry(-pitch): nose-up pitch rotates forward x towards +z.
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d R = Rz * Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
  s.q_w_b = Eigen::Quaterniond(R);
  const Eigen::Vector3d omega_w = yaw_rate * Eigen::Vector3d::UnitZ() - pitch_rate * (Rz * Eigen::Vector3d::UnitY());
  s.omega_b = R.transpose() * omega_w;
  return s;
}

}  // namespace skygvins::sim
