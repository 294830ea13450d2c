#pragma once
// Internal state of VioEstimator (not part of the public API). Split over
// vio_estimator.cc (input, window bookkeeping, initialization) and
// window_solver.cc (Ceres problem, marginalization, covariance).
#include <array>
#include <deque>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "estimator/vio/factors.h"
#include "estimator/vio/feature_manager.h"
#include "estimator/vio/feature_tracker.h"
#include "estimator/vio/first_estimates.h"
#include "estimator/vio/marginalization.h"
#include "estimator/vio/preintegration.h"
#include "estimator/vio/vio_estimator.h"

namespace skygvins::vio {

// Thread CPU time in ms (CLOCK_THREAD_CPUTIME_ID).
double ThreadCpuMs();

class VioEstimator::Impl {
 public:
  Impl(const VioOptions& options, std::shared_ptr<const CameraProjection> camera);

  // Input.
  InputStatus AddImu(const ImuSample& s);
  InputStatus AddPoints(TimeNs t, const std::vector<FeatureObservation>& features);
  InputStatus Reject(InputError e, const std::string& msg, bool imu);
  void TryProcess();
  void Reset(const std::string& reason, bool count_as_failure);

  // Window bookkeeping (vio_estimator.cc).
  struct Frame {
    TimeNs t = 0;
    std::vector<std::pair<uint64_t, Eigen::Vector3d>> pts;
  };
  void ProcessFrame(const Frame& f);
  bool IntegrateTo(TimeNs t);  // false: reset happened
  void NewSlot(int k);
  void Slide(MarginalizationKind kind);
  bool TryInitialize();
  bool DetectFailure(std::string* why) const;
  void UpdateLatest();
  void PropagateLatest(const ImuSample& s);
  void ReintegrateIfBiasMoved();
  WindowParameters MakeWindowParameters(int num_states);
  std::vector<Eigen::Matrix3d> Rotations() const;

  // Solver (window_solver.cc).
  void StatesToParameters();
  void ParametersToStates();
  bool Optimize(SolveTiming* timing);
  // After a usable solve: the joint covariance the providers asked for (window_factor_provider.h).
  void ProviderCovariance(ceres::Problem* problem, const std::vector<double*>& blocks, const WindowParameters& wp);
  void Marginalize(MarginalizationKind kind);
  // Drops the prior (with a reason) if one of its blocks is neither a window state nor a live
  // provider block; true if it did. Called before anything reads the prior's blocks.
  bool DropStalePrior();
  void ComputeNewestCovariance();
  bool GaugeObserved() const;
  double PriorGaugeLeak(const MarginalizationInfo& info) const;
  // `cost` with first-estimate Jacobians on `blocks` when enabled (first_estimates.h).
  ceres::CostFunction* Fej(ceres::CostFunction* cost, const std::vector<double*>& blocks) const;
  // Where a block's Jacobians are evaluated: its first estimate when enabled and recorded, else itself.
  const double* FejPoint(const double* block) const;
  void RecordFirstEstimates(const std::vector<const double*>& leaving,
                            const std::unordered_map<const double*, double*>& shift);

  VioOptions opt_;
  bool options_ok_ = false;
  std::string options_error_;
  std::shared_ptr<const CameraProjection> camera_;
  std::unique_ptr<FeatureTracker> tracker_;
  FeatureManager fm_;
  std::vector<WindowFactorProvider*> providers_;
  PoseManifold pose_manifold_;
  Eigen::Matrix3d R_b_c_;
  Eigen::Vector3d p_b_c_;
  Eigen::Vector3d G_;  // (0, 0, g): gravity reaction in the world frame

  // Window: slots 0..N; slot frame_count_ receives the next frame.
  int N_ = 10;
  int frame_count_ = 0;
  bool have_first_frame_ = false;
  bool initialized_ = false;
  std::vector<TimeNs> t_;
  std::vector<Eigen::Vector3d> P_, V_, Ba_, Bg_;
  std::vector<Eigen::Quaterniond> Q_;
  std::vector<std::unique_ptr<Preintegration>> pre_;  // pre_[k]: slot k-1 -> k
  std::vector<std::array<double, 7>> pose_par_;
  std::vector<std::array<double, 9>> sb_par_;
  std::vector<double> inv_depth_;
  std::shared_ptr<MarginalizationInfo> prior_;
  std::vector<double*> prior_blocks_;
  FirstEstimates fej_;  // first estimates of the prior's blocks (opt_.first_estimate_jacobians)
  TimeNs fej_from_ns_ = 0;  // first estimates are recorded from this frame time on
  int last_tracked_count_ = 0;
  TimeNs last_provider_cov_t_ = 0;  // data time of the last ProviderCovariance
  // The initial accelerometer-bias prior (opt_.init_acc_bias_sigma) is still a separate factor
  // on state 0; it moves into prior_ at the first marginalization of the oldest state.
  bool bias_prior_pending_ = false;
  int low_inlier_solves_ = 0;  // consecutive solves below failure.min_visual_inlier_ratio

  // IMU.
  std::deque<ImuSample> imu_;  // accepted, not yet integrated into the window
  bool have_imu_in_ = false;
  ImuSample last_imu_in_;
  bool have_prev_ = false;
  ImuSample prev_;             // last sample integrated into the window

  // Frames waiting for IMU.
  std::deque<Frame> pending_;
  bool have_frame_in_ = false;
  TimeNs last_frame_in_ = 0;

  // Propagation.
  PoseEstimate latest_;
  Eigen::Vector3d latest_ba_ = Eigen::Vector3d::Zero(), latest_bg_ = Eigen::Vector3d::Zero();
  ImuSample latest_imu_;
  TimeNs latest_solved_t_ = 0;
  std::unique_ptr<Preintegration> prop_pre_;
  Eigen::Matrix<double, 6, 6> newest_cov_ = Eigen::Matrix<double, 6, 6>::Identity();

  // Failure detection reference (newest state after the previous solve).
  bool have_last_ = false;
  Eigen::Vector3d last_P_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond last_Q_ = Eigen::Quaterniond::Identity();

  // Health and statistics.
  VioHealth health_;
  std::vector<SolveTiming> timings_;
  int frames_processed_ = 0;
  int keyframes_ = 0;
  std::vector<FeatureObservation> last_features_;
};

}  // namespace skygvins::vio
