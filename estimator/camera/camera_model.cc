#include "estimator/camera/camera_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/LU>

namespace skygvins::camera {
namespace {

constexpr double kPi = std::numbers::pi;

// d theta_d / d theta of the KB polynomial.
double KbDerivative(const std::array<double, 5>& k, double t) {
  const double t2 = t * t;
  return 1.0 + t2 * (3.0 * k[0] + t2 * (5.0 * k[1] + t2 * (7.0 * k[2] + t2 * 9.0 * k[3])));
}

// Radial factor of radtan and its derivative in r^2.
double RadtanRadialLimit(const std::array<double, 5>& d) {
  // r_d(r) = r (1 + k1 r^2 + k2 r^4 + k3 r^6); derivative 1 + 3k1 r^2 + 5k2 r^4 + 7k3 r^6 > 0.
  const double k1 = d[0], k2 = d[1], k3 = d[4];
  constexpr double kStep = 1e-3, kMaxR = 10.0;  // r = 10 is 84.3 deg of incidence
  for (double r = kStep; r <= kMaxR; r += kStep) {
    const double r2 = r * r;
    if (1.0 + r2 * (3.0 * k1 + r2 * (5.0 * k2 + r2 * 7.0 * k3)) <= 0.0) return r - kStep;
  }
  return kMaxR;
}

}  // namespace

bool CameraModel::InImage(const Eigen::Vector2d& uv) const {
  return uv.x() >= -0.5 && uv.y() >= -0.5 && uv.x() < params_.width - 0.5 && uv.y() < params_.height - 0.5;
}

double KannalaBrandtMonotonicLimit(const std::array<double, 5>& dist) {
  // Stop where d theta_d / d theta falls to 0.01: beyond that the inverse loses digits (at the
  // stationary point itself an unprojection error of 1 ulp in theta_d becomes ~1e-8 rad in theta).
  constexpr double kMinSlope = 0.01;
  constexpr int kSteps = 20000;
  double prev = 0.0;
  for (int i = 1; i <= kSteps; ++i) {
    const double t = kPi * i / kSteps;
    if (!(KbDerivative(dist, t) > kMinSlope)) {
      double lo = prev, hi = t;  // slope > kMinSlope at lo, not at hi
      for (int j = 0; j < 60; ++j) {
        const double mid = 0.5 * (lo + hi);
        (KbDerivative(dist, mid) > kMinSlope ? lo : hi) = mid;
      }
      return lo;
    }
    prev = t;
  }
  return kPi;
}

// ---------------------------------------------------------------- Kannala-Brandt
KannalaBrandtCamera::KannalaBrandtCamera(const CameraParams& p) : CameraModel(p) {
  theta_max_ = std::min(KannalaBrandtMonotonicLimit(p.dist), kPi);
  if (p.fov_deg > 0.0) theta_max_ = std::min(theta_max_, 0.5 * p.fov_deg * kPi / 180.0);
  theta_d_max_ = DistortTheta(theta_max_);
}

double KannalaBrandtCamera::DistortTheta(double t) const {
  const auto& k = params_.dist;
  const double t2 = t * t;
  return t * (1.0 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
}

bool KannalaBrandtCamera::UndistortTheta(double theta_d, double* theta) const {
  if (!std::isfinite(theta_d) || theta_d < 0.0) return false;
  if (theta_d > theta_d_max_ * (1.0 + 1e-12)) return false;
  if (theta_d >= theta_d_max_) {
    *theta = theta_max_;
    return true;
  }
  // Safeguarded Newton on the strictly increasing polynomial over [0, theta_max].
  double lo = 0.0, hi = theta_max_, t = std::min(theta_d, theta_max_);
  for (int i = 0; i < 100; ++i) {
    const double f = DistortTheta(t) - theta_d;
    if (f > 0.0) hi = t; else lo = t;
    double next = t - f / KbDerivative(params_.dist, t);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - t) < 1e-15) { t = next; break; }
    t = next;
  }
  *theta = t;
  return true;
}

bool KannalaBrandtCamera::Project(const Eigen::Vector3d& p, Eigen::Vector2d* uv, Eigen::Matrix<double, 2, 3>* J) const {
  if (!p.allFinite()) return false;
  const double x = p.x(), y = p.y(), z = p.z();
  const double r2 = x * x + y * y, r = std::sqrt(r2);
  const double rho2 = r2 + z * z;
  if (rho2 <= 0.0) return false;
  const double theta = std::atan2(r, z);
  if (theta > theta_max_ + 1e-12) return false;
  const auto& k = params_.dist;
  Eigen::Vector2d xd;
  Eigen::Matrix<double, 2, 3> dxd = Eigen::Matrix<double, 2, 3>::Zero();  // d(x', y') / d p
  if (r < 1e-9 * std::sqrt(rho2)) {
    // On the axis: theta_d / r -> 1 / z (z > 0 here since theta <= theta_max < pi).
    if (z <= 0.0) return false;
    xd << x / z, y / z;
    dxd << 1.0 / z, 0.0, -x / (z * z), 0.0, 1.0 / z, -y / (z * z);
  } else {
    const double td = DistortTheta(theta);
    const double s = td / r;
    xd << s * x, s * y;
    if (J) {
      const double dtd = KbDerivative(k, theta);
      // d theta / d(x, y, z) = (z x / (r rho2), z y / (r rho2), -r / rho2)
      const Eigen::Vector3d dtheta(z * x / (r * rho2), z * y / (r * rho2), -r / rho2);
      const Eigen::Vector3d dr(x / r, y / r, 0.0);
      const Eigen::Vector3d ds = dtd * dtheta / r - td / r2 * dr;
      dxd.row(0) = x * ds.transpose();
      dxd.row(1) = y * ds.transpose();
      dxd(0, 0) += s;
      dxd(1, 1) += s;
    }
  }
  const auto& c = params_;
  *uv << c.fx * (xd.x() + c.alpha * xd.y()) + c.cx, c.fy * xd.y() + c.cy;
  if (J) {
    Eigen::Matrix2d K;
    K << c.fx, c.fx * c.alpha, 0.0, c.fy;
    *J = K * dxd;
  }
  return true;
}

bool KannalaBrandtCamera::Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* ray) const {
  if (!uv.allFinite()) return false;
  const auto& c = params_;
  const double yd = (uv.y() - c.cy) / c.fy;
  const double xd = (uv.x() - c.cx) / c.fx - c.alpha * yd;
  const double td = std::hypot(xd, yd);
  double theta = 0.0;
  if (!UndistortTheta(td, &theta)) return false;
  if (td < 1e-300) {
    *ray << 0.0, 0.0, 1.0;
    return true;
  }
  const double s = std::sin(theta) / td;
  *ray << s * xd, s * yd, std::cos(theta);
  return true;
}

// ---------------------------------------------------------------- Pinhole-radtan
PinholeRadtanCamera::PinholeRadtanCamera(const CameraParams& p) : CameraModel(p) {
  theta_max_ = std::atan(RadtanRadialLimit(p.dist));
  if (p.fov_deg > 0.0) theta_max_ = std::min(theta_max_, 0.5 * p.fov_deg * kPi / 180.0);
}

Eigen::Vector2d PinholeRadtanCamera::Distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* J) const {
  const double k1 = params_.dist[0], k2 = params_.dist[1], p1 = params_.dist[2], p2 = params_.dist[3],
               k3 = params_.dist[4];
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const Eigen::Vector2d out(x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
                            y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y);
  if (J) {
    const double drad = k1 + r2 * (2.0 * k2 + r2 * 3.0 * k3);  // d radial / d r2
    (*J)(0, 0) = radial + 2.0 * x * x * drad + 2.0 * p1 * y + 6.0 * p2 * x;
    (*J)(0, 1) = 2.0 * x * y * drad + 2.0 * p1 * x + 2.0 * p2 * y;
    (*J)(1, 0) = 2.0 * x * y * drad + 2.0 * p1 * x + 2.0 * p2 * y;
    (*J)(1, 1) = radial + 2.0 * y * y * drad + 6.0 * p1 * y + 2.0 * p2 * x;
  }
  return out;
}

bool PinholeRadtanCamera::Project(const Eigen::Vector3d& p, Eigen::Vector2d* uv, Eigen::Matrix<double, 2, 3>* J) const {
  if (!p.allFinite() || !(p.z() > 0.0)) return false;
  if (std::atan2(std::hypot(p.x(), p.y()), p.z()) > theta_max_ + 1e-12) return false;
  const double iz = 1.0 / p.z();
  const Eigen::Vector2d xy(p.x() * iz, p.y() * iz);
  Eigen::Matrix2d dd;
  const Eigen::Vector2d xd = Distort(xy, J ? &dd : nullptr);
  const auto& c = params_;
  *uv << c.fx * (xd.x() + c.alpha * xd.y()) + c.cx, c.fy * xd.y() + c.cy;
  if (J) {
    Eigen::Matrix2d K;
    K << c.fx, c.fx * c.alpha, 0.0, c.fy;
    Eigen::Matrix<double, 2, 3> dxy;
    dxy << iz, 0.0, -xy.x() * iz, 0.0, iz, -xy.y() * iz;
    *J = K * dd * dxy;
  }
  return true;
}

bool PinholeRadtanCamera::Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* ray) const {
  if (!uv.allFinite()) return false;
  const auto& c = params_;
  const double yd = (uv.y() - c.cy) / c.fy;
  const Eigen::Vector2d target((uv.x() - c.cx) / c.fx - c.alpha * yd, yd);
  // Gauss-Newton on Distort(xy) = target, starting from the distorted point.
  Eigen::Vector2d xy = target;
  bool converged = false;
  for (int i = 0; i < 50; ++i) {
    Eigen::Matrix2d Jd;
    const Eigen::Vector2d res = Distort(xy, &Jd) - target;
    if (res.norm() < 1e-15 * std::max(1.0, target.norm())) { converged = true; break; }
    const Eigen::Vector2d step = Jd.partialPivLu().solve(res);
    if (!step.allFinite()) return false;
    xy -= step;
    if (step.norm() < 1e-16) { converged = true; break; }
  }
  if (!converged && (Distort(xy) - target).norm() > 1e-10) return false;
  if (std::atan(xy.norm()) > theta_max_ + 1e-9) return false;
  *ray = Eigen::Vector3d(xy.x(), xy.y(), 1.0).normalized();
  return true;
}

std::unique_ptr<CameraModel> MakeCameraModel(const CameraParams& p, std::string* error) {
  std::string why;
  if (!p.IsValid(&why)) {
    if (error) *error = why;
    return nullptr;
  }
  if (p.model == CameraModelType::kKannalaBrandt) return std::make_unique<KannalaBrandtCamera>(p);
  return std::make_unique<PinholeRadtanCamera>(p);
}

}  // namespace skygvins::camera
