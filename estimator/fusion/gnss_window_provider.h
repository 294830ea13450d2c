#pragma once
// Tight GNSS coupling (GVINS formulation): puts the global blocks (yaw offset psi, anchor in ECEF)
// and per-epoch receiver clocks (bias per constellation, one drift) with pseudorange and Doppler
// factors into the VIO window's Ceres problem and marginalization (vio::WindowFactorProvider).
//
// Each GNSS epoch is attached to the two keyframes that bracket it (time ratio tau), so 1 Hz GNSS
// with 10-30 Hz cameras and 10 Hz GNSS with 10 Hz cameras both work: an epoch newer than the
// newest state waits; an epoch between states is re-bracketed every solve (a non-keyframe that
// leaves just widens the bracket). When the oldest keyframe leaves, every epoch it brackets is
// marginalized with it (its clocks dropped, clock factors to the next epoch kept in the prior).
// A system's clock stays in every later epoch once measured (chain_all_clocks, as GVINS), so a
// constellation that loses its satellites for a while keeps its tie to the past.
//
// Only the measurements the front end passed reach a factor (preselection, sky gate, FDE): a
// satellite with verdict NLOS never contributes a residual.
//
// Robust loss: Huber on whitened residuals in the skygvins modes; none in gvins mode (GVINS puts
// no robust loss on its GNSS factors, reproduced on purpose).
#include <deque>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "estimator/fusion/gnss_frontend.h"
#include "estimator/vio/window_factor_provider.h"

namespace ceres {
class LossFunction;
}

namespace skygvins::fusion {

struct GnssWindowOptions {
  bool robust = true;               // Huber on whitened GNSS residuals (false: GVINS behaviour)
  double huber_whitened = 2.0;      // Huber threshold in sigmas
  // Bias-drift consistency per epoch pair, m per sqrt(s) of gap: 0.02 m at 10 Hz as GVINS
  // (DtDdtFactor information 50 per pair). Tying each system's clock to the shared drift keeps the
  // inter-system biases constant across the window, so in a canyon every satellite informs the
  // position instead of being absorbed by its system's clock. A TCXO with the simulator's drift
  // random walk (2e-10 s/s/sqrt(s)) departs from the drift-integrated bias by mm over 0.1 s.
  double clock_sigma_m = 0.063;
  double drift_sigma = 0.1;         // GVINS sigma_ddt, m/s/sqrt(s)
  double max_epoch_gap_s = 2.0;     // no clock factor across a larger gap between epochs
  // Keep a system's receiver clock in every epoch once it has been measured, chained by the
  // bias-drift factor also through epochs without a measurement of that system (GVINS keeps all
  // four clock biases in every state and chains them all: estimator.cpp, DtDdtFactor per system
  // between every pair of frames). false: a system's clock exists only in epochs that measure it,
  // so its chain (and its tie to the marginalized past) breaks whenever it has no satellite.
  // Across a gap above max_epoch_gap_s every chain restarts from the next measurement.
  bool chain_all_clocks = true;
  int min_satellites = 1;           // epochs with fewer measurements add no factors (GVINS: any)
  Eigen::Vector3d lever_arm_b = Eigen::Vector3d::Zero();
};

class GnssWindowProvider final : public vio::WindowFactorProvider {
 public:
  explicit GnssWindowProvider(const GnssWindowOptions& options);
  ~GnssWindowProvider() override;

  // Starts fusing with the alignment from the three-step initialization. R_ecef_enu is evaluated
  // at the reference point (coarse anchor) and kept.
  void Initialize(double psi, const Eigen::Vector3d& anchor_ecef, const Eigen::Matrix3d& R_ecef_enu);
  bool initialized() const { return initialized_; }
  // Drops every epoch and the alignment. Only together with a VIO reset (its prior may reference
  // the clock blocks): OnReset does it.
  void Deactivate();

  // One epoch after preselection / sky gate / FDE (only r.meas is used).
  void AddEpoch(const GnssEpochResult& r);

  double psi() const { return psi_; }
  Eigen::Vector3d anchor_ecef() const { return Eigen::Vector3d(anchor_[0], anchor_[1], anchor_[2]); }
  const Eigen::Matrix3d& R_ecef_enu() const { return R_ecef_enu_; }
  Eigen::Vector3d ToEcef(const Eigen::Vector3d& p_w) const;
  // Time of the newest epoch whose factors were in a usable solve (0: none yet).
  TimeNs last_fused_t_ns() const { return last_fused_t_; }
  int num_epochs() const { return static_cast<int>(epochs_.size()); }
  int factors_in_last_solve() const { return factors_last_; }

  // Receiver clock bias per system (m) predicted at t from the newest epoch fused in a usable
  // solve (its clock plus drift times the gap); false if there is none within max_age_s of t.
  // has[s]: the epoch holds a clock of system s.
  bool PredictClocks(TimeNs t, double max_age_s, double clk[4], bool has[4]) const;

  // Residuals (unwhitened, metres and m/s) of the newest fused epoch after the last solve.
  struct Residual {
    SatId sat;
    double pr_m = 0.0;
    double rr_mps = 0.0;
  };
  TimeNs residual_epoch_t_ns() const { return residual_t_; }
  const std::vector<Residual>& residuals() const { return residuals_; }

  // Marginal covariance (ECEF, m^2) of the newest window state's body position in ECEF and of
  // its velocity in ENU (m^2/s^2), from the whole window (OnCovariance), and the data time of
  // that state; 0: none yet (or since the last reset).
  TimeNs covariance_t_ns() const { return cov_t_; }
  const Eigen::Matrix3d& cov_p_ecef() const { return cov_p_ecef_; }
  const Eigen::Matrix3d& cov_v_enu() const { return cov_v_enu_; }

  // vio::WindowFactorProvider
  std::vector<double*> CovarianceBlocks() override;
  void OnCovariance(const vio::WindowParameters& window, const Eigen::MatrixXd& cov) override;
  void AddToProblem(const vio::WindowParameters& window, ceres::Problem* problem) override;
  void OnSolved(const vio::WindowParameters& window, bool usable) override;
  void AddMarginalizationTerms(const vio::WindowParameters& window, vio::MarginalizationKind kind, int leaving_index,
                               vio::MarginalizationInfo* info) override;
  void AppendMarginalizedBlocks(const vio::WindowParameters& window, vio::MarginalizationKind kind, int leaving_index,
                                std::vector<const double*>* blocks) override;
  void AppendLiveBlocks(std::vector<const double*>* blocks) const override;
  void OnWindowSlid(vio::MarginalizationKind kind, int leaving_index) override;
  void OnReset() override;
  // Global position and yaw are observed once GNSS factors are in the window or in its prior.
  bool ObservesGauge() const override {
    return initialized_ && (in_prior_ || factors_last_ > 0 || !epochs_.empty());
  }

 private:
  struct Epoch {
    TimeNs t_ns = 0;
    std::vector<GnssMeasurement> meas;
    double clk[4] = {0, 0, 0, 0};
    bool has_clk[4] = {false, false, false, false};
    double drift = 0.0;
    bool clocks_initialized = false;
    bool leaving = false;  // marked in AddMarginalizationTerms, erased in OnWindowSlid
  };
  // Bracketing states of t (i, tau) in the window; false outside [t_0, t_last].
  static bool Bracket(const vio::WindowParameters& w, TimeNs t, int* i, double* tau);
  // Flags the epochs that leave with state 0: those it brackets and those older than the window
  // (idempotent; AppendMarginalizedBlocks and AddMarginalizationTerms both start with it).
  void MarkLeaving(const vio::WindowParameters& w);
  Eigen::Vector3d AntennaEcef(const vio::WindowParameters& w, int i, double tau) const;
  // prev: the epoch before e in the window (nullptr: none); unmeasured systems continue its clocks.
  void InitClocks(const vio::WindowParameters& w, int i, double tau, const Epoch* prev, Epoch* e) const;
  // Adds the epoch's factors (to the problem, or to the marginalization info with drops).
  int AddEpochFactors(const vio::WindowParameters& w, Epoch* e, int i, double tau, ceres::Problem* problem,
                      vio::MarginalizationInfo* info);
  ceres::LossFunction* NewLoss() const;

  GnssWindowOptions opt_;
  bool initialized_ = false;
  bool in_prior_ = false;  // GNSS terms were marginalized into the VIO prior
  double psi_ = 0.0;
  double anchor_[3] = {0, 0, 0};
  Eigen::Matrix3d R_ecef_enu_ = Eigen::Matrix3d::Identity();
  std::deque<std::unique_ptr<Epoch>> epochs_;  // time order; stable addresses (blocks)
  std::unique_ptr<ceres::LossFunction> loss_;  // shared by the problem's residual blocks
  TimeNs last_fused_t_ = 0;
  TimeNs newest_in_problem_t_ = 0;
  int factors_last_ = 0;
  TimeNs residual_t_ = 0;
  std::vector<Residual> residuals_;
  TimeNs cov_t_ = 0;
  Eigen::Matrix3d cov_p_ecef_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d cov_v_enu_ = Eigen::Matrix3d::Identity();
};

}  // namespace skygvins::fusion
