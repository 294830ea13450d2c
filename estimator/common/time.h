#pragma once
// Sensor time: int64 nanoseconds everywhere (basalt convention). GNSS time systems
// (GPST week/seconds, GST, BDT, GLONASS/UTC) live in estimator/gnss/gnss_time.h.
#include <cstdint>

namespace skygvins {

using TimeNs = int64_t;
inline constexpr TimeNs kNsPerSec = 1'000'000'000;

inline constexpr double NsToSec(TimeNs t) { return static_cast<double>(t) * 1e-9; }
inline constexpr TimeNs SecToNs(double s) { return static_cast<TimeNs>(s * 1e9 + (s >= 0 ? 0.5 : -0.5)); }

}  // namespace skygvins
