#pragma once
// GNSS-VI alignment and the global part of the window: yaw offset psi, anchor (ECEF origin of the
// local world frame) and receiver clocks, estimated from raw pseudoranges and Dopplers against
// the VIO trajectory (pseudorange/Doppler/clock factors of gnss_factors.h; robust loss per gnss.robust_loss).
//
// Initialization (paper section 3.3), gated by GNSS epochs (not frames), so 1 Hz GNSS with 10-30 Hz
// cameras works: (1) coarse anchor from the per-epoch WLS fixes, (2) yaw offset and clock drift
// from Doppler against the fixed VIO velocities, (3) anchor and clock refinement from pseudoranges
// with clock factors. Afterwards every solve runs over a sliding window of recent epochs with the
// previous solution as a weak prior; if GNSS is absent the last alignment keeps mapping VIO into
// ENU/ECEF (DEGRADED), and when it returns the window re-anchors.
#include <deque>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/fusion/gnss_frontend.h"
#include "estimator/fusion/options.h"

namespace ceres {
class LossFunction;
}

namespace skygvins::fusion {

struct LocalState {
  TimeNs t_ns = 0;
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_w_b = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();
};

struct AlignerOptions {
  int init_min_epochs = 8;           // epochs (after decimation) in the window before init
  double init_min_span_s = 4.0;      // and spanning at least this long
  double init_min_speed_mps = 0.3;   // mean horizontal speed (GVINS precondition)
  double window_s = 20.0;            // sliding window of epochs used per solve
  double epoch_spacing_s = 0.45;     // decimation: keep epochs at least this far apart
  double solve_every_s = 0.9;        // solve cadence once aligned
  double huber_whitened = 2.0;       // robust loss scale on whitened GNSS residuals (if gnss.robust_loss)
  double clock_sigma_m = 2.0;        // bias-drift consistency sigma per epoch pair
  double drift_sigma = 0.1;          // GVINS sigma_ddt
  double prior_anchor_sigma_m = 3.0;
  double prior_psi_sigma_rad = 0.05;
};

class GlobalAligner {
 public:
  GlobalAligner(const EstimatorOptions& options, const AlignerOptions& aopt = {});

  // One GNSS epoch (after preselection and the sky gate) with the local state at its time.
  void AddEpoch(const GnssEpochResult& epoch, const LocalState& local);
  void Reset(const std::string& why);

  bool aligned() const { return aligned_; }
  const std::string& wait_reason() const { return wait_reason_; }
  double psi() const { return psi_; }
  const Eigen::Vector3d& anchor_ecef() const { return anchor_; }
  const Eigen::Matrix3d& R_ecef_enu() const { return R_ecef_enu_; }
  TimeNs last_update_t_ns() const { return last_update_t_; }
  double last_solve_ms() const { return last_solve_ms_; }
  int num_solves() const { return num_solves_; }
  // Covariance of [anchor (3), psi] of the latest solve (identity*large before).
  const Eigen::Matrix4d& covariance() const { return cov_; }

  // Local world -> ECEF / ENU-at-anchor mapping with the current alignment.
  Eigen::Vector3d ToEcef(const Eigen::Vector3d& p_w) const;
  Eigen::Matrix3d R_enu_w() const;

  // Residuals of the latest solve per satellite of the newest epoch (for the records).
  struct Residual {
    SatId sat;
    double pr_m = 0.0;
    double rr_mps = 0.0;
  };
  const std::vector<Residual>& newest_residuals() const { return residuals_; }

 private:
  struct Epoch {
    TimeNs t_ns;
    std::vector<GnssMeasurement> meas;
    LocalState local;
    Eigen::Vector3d spp_ecef;
    bool has_spp_velocity;
    Eigen::Vector3d spp_v_ecef;
    double clock_m[4];
    double drift_mps;
  };
  bool TryInitialize();
  // Huber on the GNSS factors when gnss.robust_loss (skygvins); none in gvins, as GVINS' own
  // initializer and window (plain least squares). Owned by the problem.
  ceres::LossFunction* NewLoss() const;
  bool Solve(bool init);

  EstimatorOptions opt_;
  AlignerOptions a_;
  std::deque<Epoch> epochs_;
  bool aligned_ = false;
  std::string wait_reason_ = "no GNSS epoch yet";
  double psi_ = 0.0;
  Eigen::Vector3d anchor_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_ecef_enu_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix4d cov_ = Eigen::Matrix4d::Identity() * 1e6;
  TimeNs last_update_t_ = 0;
  TimeNs last_solve_t_ = 0;
  double last_solve_ms_ = 0.0;
  int num_solves_ = 0;
  std::vector<Residual> residuals_;
};

}  // namespace skygvins::fusion
