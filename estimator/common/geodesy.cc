#include "estimator/common/geodesy.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "estimator/common/constants.h"

namespace skygvins {
namespace {
constexpr double kE2 = kWgs84F * (2.0 - kWgs84F);  // first eccentricity squared
}  // namespace

Eigen::Vector3d LlaToEcef(const Lla& lla) {
  const double s = std::sin(lla.lat_rad), c = std::cos(lla.lat_rad);
  const double n = kWgs84A / std::sqrt(1.0 - kE2 * s * s);
  return {(n + lla.height_m) * c * std::cos(lla.lon_rad), (n + lla.height_m) * c * std::sin(lla.lon_rad),
          (n * (1.0 - kE2) + lla.height_m) * s};
}

Lla EcefToLla(const Eigen::Vector3d& p) {
  // Iterative solution on the reduced latitude; converges to < 1e-12 rad in a few steps.
  const double r2 = p.x() * p.x() + p.y() * p.y();
  Lla out;
  if (r2 < 1e-12 && std::abs(p.z()) < 1e-6) return out;  // Earth centre: undefined, return zeros.
  double z = p.z(), zk = 0.0, v = kWgs84A;
  for (int i = 0; i < 20 && std::abs(z - zk) >= 1e-5; ++i) {
    zk = z;
    const double sinp = z / std::sqrt(r2 + z * z);
    v = kWgs84A / std::sqrt(1.0 - kE2 * sinp * sinp);
    z = p.z() + v * kE2 * sinp;
  }
  out.lat_rad = r2 > 1e-12 ? std::atan(z / std::sqrt(r2)) : (p.z() > 0.0 ? kPi / 2.0 : -kPi / 2.0);
  out.lon_rad = r2 > 1e-12 ? std::atan2(p.y(), p.x()) : 0.0;
  out.height_m = std::sqrt(r2 + z * z) - v;
  return out;
}

Eigen::Matrix3d RotEnuFromEcef(double lat, double lon) {
  const double sp = std::sin(lat), cp = std::cos(lat), sl = std::sin(lon), cl = std::cos(lon);
  Eigen::Matrix3d r;
  r << -sl, cl, 0.0, -sp * cl, -sp * sl, cp, cp * cl, cp * sl, sp;
  return r;
}

Eigen::Vector3d EcefToEnu(const Eigen::Vector3d& p_ecef, const Eigen::Vector3d& anchor_ecef) {
  const Lla a = EcefToLla(anchor_ecef);
  return RotEnuFromEcef(a.lat_rad, a.lon_rad) * (p_ecef - anchor_ecef);
}

Eigen::Vector3d EnuToEcef(const Eigen::Vector3d& p_enu, const Eigen::Vector3d& anchor_ecef) {
  const Lla a = EcefToLla(anchor_ecef);
  return anchor_ecef + RotEnuFromEcef(a.lat_rad, a.lon_rad).transpose() * p_enu;
}

AzEl SatelliteAzEl(const Eigen::Vector3d& sat_ecef, const Eigen::Vector3d& rcv_ecef) {
  const Lla r = EcefToLla(rcv_ecef);
  const Eigen::Vector3d e = RotEnuFromEcef(r.lat_rad, r.lon_rad) * (sat_ecef - rcv_ecef).normalized();
  AzEl ae;
  ae.az_rad = std::atan2(e.x(), e.y());
  if (ae.az_rad < 0.0) ae.az_rad += 2.0 * kPi;
  if (ae.az_rad >= 2.0 * kPi) ae.az_rad = 0.0;  // -0 rounding up to 2pi
  ae.el_rad = std::asin(std::clamp(e.z(), -1.0, 1.0));
  return ae;
}

Eigen::Vector3d AzElToEnuUnit(const AzEl& ae) {
  const double ce = std::cos(ae.el_rad);
  return {ce * std::sin(ae.az_rad), ce * std::cos(ae.az_rad), std::sin(ae.el_rad)};
}

}  // namespace skygvins
