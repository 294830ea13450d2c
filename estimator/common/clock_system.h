#pragma once
// Receiver-clock slot of a constellation, the one mapping every solver, frontend and simulator
// uses: G 0, R 1, E 2, C 3 (each has its own system time, hence its own receiver clock bias);
// -1 for systems without a clock state of their own (QZSS shares GPS time, SBAS is not used).
#include "estimator/common/sat_id.h"

namespace skygvins {

constexpr int ClockSystemIndex(GnssSystem sys) {
  switch (sys) {
    case GnssSystem::kGps: return 0;
    case GnssSystem::kGlonass: return 1;
    case GnssSystem::kGalileo: return 2;
    case GnssSystem::kBeidou: return 3;
    default: return -1;
  }
}
static_assert(ClockSystemIndex(GnssSystem::kBeidou) == kNumClockSystems - 1);

}  // namespace skygvins
