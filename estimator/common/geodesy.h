#pragma once
// ECEF / geodetic (WGS-84) / local ENU conversions and azimuth/elevation.
// Angles in radians unless the name says deg.
#include <Eigen/Core>

namespace skygvins {

struct Lla {
  double lat_rad = 0.0;
  double lon_rad = 0.0;
  double height_m = 0.0;  // ellipsoidal
};

Eigen::Vector3d LlaToEcef(const Lla& lla);
Lla EcefToLla(const Eigen::Vector3d& p_ecef);

// Rotation taking ECEF vectors into ENU at (lat, lon):
// rows [-sin lon, cos lon, 0], [-sin lat cos lon, -sin lat sin lon, cos lat], [cos lat cos lon, cos lat sin lon, sin lat].
Eigen::Matrix3d RotEnuFromEcef(double lat_rad, double lon_rad);

// Local ENU of a point relative to an anchor, and back.
Eigen::Vector3d EcefToEnu(const Eigen::Vector3d& p_ecef, const Eigen::Vector3d& anchor_ecef);
Eigen::Vector3d EnuToEcef(const Eigen::Vector3d& p_enu, const Eigen::Vector3d& anchor_ecef);

struct AzEl {
  double az_rad = 0.0;  // clockwise from north, [0, 2pi)
  double el_rad = 0.0;  // above the horizon, [-pi/2, pi/2]
};

// Azimuth/elevation of a satellite seen from a receiver (both ECEF).
AzEl SatelliteAzEl(const Eigen::Vector3d& sat_ecef, const Eigen::Vector3d& rcv_ecef);
// Unit line-of-sight in ENU: [cos el sin az, cos el cos az, sin el].
Eigen::Vector3d AzElToEnuUnit(const AzEl& ae);

}  // namespace skygvins
