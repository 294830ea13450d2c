#pragma once
// Physical constants (IS-GPS-200, WGS-84, CGCS2000, PZ-90.11, Galileo OS SIS ICD).

namespace skygvins {

inline constexpr double kSpeedOfLight = 299792458.0;        // m/s
inline constexpr double kOmegaEarth = 7.2921151467e-5;      // rad/s, WGS-84 / IS-GPS-200
inline constexpr double kWgs84A = 6378137.0;                // m, semi-major axis
inline constexpr double kWgs84F = 1.0 / 298.257223563;      // flattening
inline constexpr double kPi = 3.1415926535897932;           // IS-GPS-200 uses this value
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;

}  // namespace skygvins
