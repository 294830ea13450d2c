#pragma once
// Single-point positioning (SPP) from one epoch of code pseudoranges, with Doppler velocity.
//
// Model (per satellite s of system k, L1-band code):
//   P = |p_s(t_tx) - p| + Sagnac + c dt_k - c (dts - TGD) + I + T + e
// Weighted least squares over [p_ecef, c dt_G, c dt_R, c dt_E, c dt_C] (a clock only for systems
// with used satellites), Gauss-Newton to |dx| < 1e-4 m (max 10 iterations). Then:
//   - chi-square test of the weighted residuals (alpha = 0.001, dof = n - unknowns),
//   - GDOP limit (30),
//   - leave-one-out fault detection and exclusion when the test fails and >= 6 satellites are
//     used: each satellite is dropped in turn, the lowest residual RMS passing solution is kept
//     (RTKLIB pntpos raim_fde, ALGORITHMS.md), repeated up to max_exclusions times.
// Every satellite in the epoch gets a reason (SatReason); a solution carries a status.
// Velocity and receiver clock drift from Doppler (one drift for all systems: one oscillator).
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimator/gnss/atmosphere.h"
#include "estimator/gnss/ephemeris.h"
#include "estimator/gnss/observation.h"
#include "estimator/gnss/satellite_state.h"

namespace skygvins::gnss {

enum class SatReason : uint8_t {
  kUsed,
  kSystemDisabled,   // system not selected (or QZSS/SBAS, not supported by SPP)
  kNoPseudorange,    // no L1-band code observation
  kNonFinite,        // NaN/Inf in pseudorange, C/N0 or the computed satellite state
  kOutOfRange,       // pseudorange outside 1e7..6e7 m
  kNoEphemeris,
  kStaleEphemeris,   // ephemerides exist but none within the validity window
  kUnhealthy,
  kLowElevation,
  kLowCn0,
  kFdeExcluded,      // removed by leave-one-out fault exclusion
};
const char* SatReasonName(SatReason r);

enum class SppStatus : uint8_t {
  kOk,
  kTooFewSatellites,  // fewer used satellites than unknowns (+1 for redundancy is not required)
  kNotConverged,
  kGdopTooHigh,
  kChiSquareFailed,   // residual test failed and FDE could not repair it
  kInvalidOptions,
};
const char* SppStatusName(SppStatus s);

// Which Klobuchar coefficients were applied (kDefault: none broadcast, DefaultKlobuchar() used).
enum class IonoSource : uint8_t { kOff, kGpsBroadcast, kBeidouBroadcast, kDefault };
const char* IonoSourceName(IonoSource s);

enum class WeightModel : uint8_t {
  kRtklib,        // var = EFACT^2 (0.3^2 + 0.3^2 / sin el) + URA^2 + (0.5 I)^2 + (0.3/(sin el + 0.1))^2 + 0.3^2
  kElevationCn0,  // var = (0.5^2 / sin^2 el) * 10^((45 - C/N0)/10) (C/N0 term only when reported) + model terms
  kPaperEq5,      // paper eq. 5: var = n_si * n_p / sin^2 el, n_si = URA index + 1, n_p = code std / 0.16 m (1 if unknown)
};

struct SppOptions {
  bool use_gps = true, use_glonass = true, use_galileo = true, use_beidou = true;
  double elevation_mask_deg = 10.0;
  bool iono = true;   // Klobuchar (nav header coefficients; DefaultKlobuchar() when absent)
  bool tropo = true;  // Saastamoinen
  TropoMapping tropo_mapping = TropoMapping::kNiell;
  WeightModel weight = WeightModel::kRtklib;
  double max_gdop = 30.0;
  double chi2_alpha = 0.001;
  bool fde = true;
  int fde_min_satellites = 6;
  int max_exclusions = 2;
  int max_iterations = 10;
  double min_cn0_dbhz = 0.0;  // 0 = no C/N0 mask
  bool velocity = true;

  bool Validate(std::string* error) const;
};

struct SatSolution {
  SatId sat;
  SatReason reason = SatReason::kNoPseudorange;
  char band = 0, attr = 0;              // signal used
  double pseudorange_m = kNaN;
  double az_rad = kNaN, el_rad = kNaN;
  double residual_m = kNaN;             // post-fit code residual (also for excluded satellites when computable)
  double sigma_m = kNaN;                // standard deviation used in the weight
  double iono_m = 0.0, tropo_m = 0.0;
  double doppler_residual_mps = kNaN;   // NaN when not used for velocity
  SatState state;                       // at transmission time, not Sagnac-rotated
};

struct SppSolution {
  GnssTime time;
  SppStatus status = SppStatus::kTooFewSatellites;
  bool valid() const { return status == SppStatus::kOk; }
  Eigen::Vector3d p_ecef = Eigen::Vector3d::Zero();
  std::array<double, 4> clock_bias_m{kNaN, kNaN, kNaN, kNaN};  // per system G, R, E, C (c * dt)
  bool velocity_valid = false;
  Eigen::Vector3d v_ecef = Eigen::Vector3d::Zero();
  double clock_drift_mps = kNaN;  // c * d(dt)/dt
  double gdop = kNaN, pdop = kNaN, hdop = kNaN, vdop = kNaN;
  double residual_rms_m = kNaN;
  double chi2 = kNaN, chi2_threshold = kNaN;
  int num_used = 0;
  int iterations = 0;
  IonoSource iono_source = IonoSource::kOff;
  std::vector<SatSolution> sats;  // one per satellite of the epoch, in epoch order

  int CountReason(SatReason r) const;
};

// Solves one epoch. `p_init` (optional) seeds the iteration (e.g. the previous solution).
SppSolution SolveSpp(const ObsEpoch& epoch, const EphemerisStore& nav, const SppOptions& options,
                     const Eigen::Vector3d* p_init = nullptr);

// Chi-square quantile at 1 - alpha for dof degrees of freedom (incomplete-gamma series + bisection).
double ChiSquareQuantile(int dof, double alpha);

// URA (m) of a URA index and the index of an accuracy in m (IS-GPS-200 20.3.3.3.1.3 nominal values).
double UraValueM(int index);
int UraIndex(double accuracy_m);

}  // namespace skygvins::gnss
