#include "estimator/fusion/types.h"

namespace skygvins::fusion {

const char* InputReasonName(InputReason r) {
  switch (r) {
    case InputReason::kAccepted: return "ACCEPTED";
    case InputReason::kNonFinite: return "NON_FINITE";
    case InputReason::kBadTimestamp: return "BAD_TIMESTAMP";
    case InputReason::kLate: return "LATE";
    case InputReason::kDuplicate: return "DUPLICATE";
    case InputReason::kClockJump: return "CLOCK_JUMP";
    case InputReason::kInvalidSize: return "INVALID_SIZE";
    case InputReason::kInvalidValue: return "INVALID_VALUE";
    case InputReason::kIgnoredByMode: return "IGNORED_BY_MODE";
    case InputReason::kBufferFull: return "BUFFER_FULL";
  }
  return "UNKNOWN";
}

const char* SkyVerdictName(SkyVerdict v) {
  switch (v) {
    case SkyVerdict::kUnknown: return "UNKNOWN";
    case SkyVerdict::kLos: return "LOS";
    case SkyVerdict::kNlos: return "NLOS";
  }
  return "UNKNOWN";
}

const char* SatReasonName(SatReason r) {
  switch (r) {
    case SatReason::kUsed: return "USED";
    case SatReason::kNonFinite: return "NON_FINITE";
    case SatReason::kNoEphemeris: return "NO_EPHEMERIS";
    case SatReason::kStaleEphemeris: return "STALE_EPHEMERIS";
    case SatReason::kUnhealthy: return "UNHEALTHY";
    case SatReason::kUnsupportedSystem: return "UNSUPPORTED_SYSTEM";
    case SatReason::kCodeStd: return "CODE_STD";
    case SatReason::kDopplerStd: return "DOPPLER_STD";
    case SatReason::kLockTime: return "LOCK_TIME";
    case SatReason::kLowElevation: return "LOW_ELEVATION";
    case SatReason::kNlos: return "NLOS";
    case SatReason::kFdeExcluded: return "FDE_EXCLUDED";
    case SatReason::kInnovation: return "INNOVATION_EXCLUDED";
    case SatReason::kGeometry: return "GEOMETRY";
    case SatReason::kNotInitialized: return "NOT_INITIALIZED";
    case SatReason::kModeVio: return "MODE_VIO";
  }
  return "UNKNOWN";
}

const char* EstimatorStateName(EstimatorState s) {
  switch (s) {
    case EstimatorState::kInitializing: return "INITIALIZING";
    case EstimatorState::kVio: return "VIO";
    case EstimatorState::kGnssVio: return "GNSS_VIO";
    case EstimatorState::kDegraded: return "DEGRADED";
    case EstimatorState::kLost: return "LOST";
  }
  return "LOST";
}

const char* HealthLevelName(HealthLevel l) {
  switch (l) {
    case HealthLevel::kOk: return "OK";
    case HealthLevel::kWarn: return "WARN";
    case HealthLevel::kError: return "ERROR";
    case HealthLevel::kStale: return "STALE";
  }
  return "ERROR";
}

HealthLevel WorstLevel(HealthLevel a, HealthLevel b) {
  return static_cast<uint8_t>(a) >= static_cast<uint8_t>(b) ? a : b;
}

}  // namespace skygvins::fusion
