#pragma once
// GNSS front end of the fusion estimator: ephemeris bookkeeping, per-satellite preselection with
// a kept reason, the sky gate (NLOS dropped, UNKNOWN -> elevation mask), a weighted least-squares
// position/velocity/clock fix with chi-square + leave-one-out fault exclusion, and the measurement
// list handed to the factor graph.
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimator/fusion/options.h"
#include "estimator/fusion/types.h"
#include "estimator/gnss/ephemeris.h"
#include "estimator/gnss/observation.h"

namespace skygvins::fusion {

// One satellite measurement ready for a factor: satellite state at transmit time (ECEF, Sagnac
// applied in the factor), corrected pseudorange (sat clock, TGD, iono, tropo already removed except
// the receiver clock), Doppler as range rate, and sigmas from the paper's eqs. 5-6.
// Receiver-reported code / Doppler standard deviation, or, when the receiver reports none (RINEX),
// the one derived from C/N0 (GnssOptions::std_from_cn0), or the configured defaults.
struct ReceiverStd {
  double code_m = 1.0;
  double doppler_hz = 0.2;
  bool code_from_cn0 = false;
  bool doppler_from_cn0 = false;
};
ReceiverStd ReportedOrDerivedStd(const gnss::SignalObs& sig, const GnssOptions& g);

struct GnssMeasurement {
  SatId sat;
  int clock_index = 0;                  // 0 G, 1 R, 2 E, 3 C
  Eigen::Vector3d sat_p_ecef = Eigen::Vector3d::Zero();  // at transmit time, ECEF at transmit time
  Eigen::Vector3d sat_v_ecef = Eigen::Vector3d::Zero();
  double pseudorange_m = 0.0;           // corrected: rho + c*dt_rcv expected
  double pr_sigma_m = 1.0;
  bool has_doppler = false;
  double range_rate_mps = 0.0;          // -lambda * doppler + c * sat clock drift
  double rr_sigma_mps = 1.0;
  // Body angular rate at the epoch (gyro, rad/s; the estimator sets it, zero if unknown): the
  // antenna moves at v + R (omega x lever), 0.2 m x 0.4 rad/s = 8 cm/s in a turn.
  Eigen::Vector3d omega_b = Eigen::Vector3d::Zero();
  double el_rad = 0.0;
  size_t record_index = 0;              // into the epoch's SatelliteRecord list
};

struct GnssEpochResult {
  TimeNs t_ns = 0;
  std::vector<SatelliteRecord> sats;
  std::vector<GnssMeasurement> meas;    // satellites that passed preselection, sky gate and FDE
  bool has_fix = false;
  Eigen::Vector3d p_ecef = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_p_ecef = Eigen::Matrix3d::Identity();
  bool has_velocity = false;
  Eigen::Vector3d v_ecef = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_v_ecef = Eigen::Matrix3d::Identity();
  double clock_bias_m[4] = {0, 0, 0, 0};
  double clock_drift_mps = 0.0;
  double gdop = 0.0;
  std::string why_no_fix;               // empty when has_fix
  bool sky_used = false;                // a sky mask contributed verdicts
  std::string sky_status;               // e.g. "mask from 0.04 s away", "no sky image within 0.25 s"
  int fde_excluded = 0;
  int innovation_excluded = 0;          // by the estimator's window innovation test
  // No fix (too few satellites or GDOP), but the preselected measurements are in meas for tight
  // coupling, which fuses even a single satellite (GVINS; the window holds the position). Their
  // records keep reason GEOMETRY until the estimator fuses them.
  bool meas_without_fix = false;
};

// Answers, for a satellite (ECEF, reception-time frame) seen from a receiver (ECEF), LOS / NLOS /
// UNKNOWN and the pixel. Implemented by the sky gate; empty function = no sky information.
struct SkyQuery {
  std::function<SkyVerdict(const Eigen::Vector3d& sat_ecef, const Eigen::Vector3d& rcv_ecef, Eigen::Vector2d* pixel,
                           bool* has_pixel, std::string* why)>
      classify;
  std::string status;  // reason shown when classify is empty
};

class GnssFrontEnd {
 public:
  explicit GnssFrontEnd(const EstimatorOptions& options);

  // Validation + storage. Non-finite or impossible fields -> status with the field named.
  InputStatus AddEphemeris(const gnss::KeplerEphemeris& eph);
  InputStatus AddEphemeris(const gnss::GlonassEphemeris& eph);
  void SetIonosphere(const gnss::KlobucharParams& k);
  bool has_broadcast_iono() const { return store_.iono_gps.valid; }

  // Processes one epoch. prior_ecef: current receiver estimate (for elevation and the sky gate
  // before the fix; nullopt = use the epoch's own unmasked fix). sky: verdict source (skygvins).
  GnssEpochResult Process(const gnss::ObsEpoch& epoch, TimeNs t_ns, const std::optional<Eigen::Vector3d>& prior_ecef,
                          const SkyQuery& sky);

  const gnss::EphemerisStore& store() const { return store_; }
  void ResetTracking() {
    lock_count_.clear();
    lock_start_.clear();
  }

 private:
  EstimatorOptions opt_;
  gnss::EphemerisStore store_;
  std::map<SatId, int> lock_count_;     // consecutive epochs with a valid pseudorange
  std::map<SatId, double> last_lock_s_;
  std::map<SatId, TimeNs> lock_start_;  // first epoch of the current lock
};

}  // namespace skygvins::fusion
