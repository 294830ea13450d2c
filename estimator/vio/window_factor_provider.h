#pragma once
// Extension point for the fusion module: extra factors and parameter blocks in the SAME
// Ceres problem and the SAME marginalization as the VIO window.
//
// How it is used (once per solve of VioEstimator):
//   1. VIO fills its parameter blocks (WindowParameters) and adds IMU, reprojection and
//      prior factors to a fresh ceres::Problem.
//   2. Every registered provider's AddToProblem() adds its own parameter blocks (clock
//      biases, drift, yaw offset, anchor, ...) and residual blocks (pseudorange, Doppler,
//      clock) to that problem; it may reference window->pose[i] / speed_bias[i].
//   3. ceres::Solve; VIO reads back its states; providers read back theirs (the blocks are
//      their own memory) in OnSolved(), after OnCovariance() if they asked for a covariance.
//   4. When the window is full, one state leaves (kind, leaving_index). VIO adds its terms
//      that touch the leaving state to a MarginalizationInfo, then every provider's
//      AddMarginalizationTerms() adds its terms (new cost function objects, owned by the
//      info) with the indices of the blocks to drop. The Schur complement keeps everything
//      else as a prior for the next solve.
//   5. AppendAddressShift() tells where each surviving block of the provider lives after the
//      slide (blocks not listed keep their address); then OnWindowSlid().
// Pose blocks are 7 doubles [p_w_b (3), q_w_b (x, y, z, w)] with a right-perturbation
// manifold (tangent 6); speed-bias blocks are 9 doubles [v_w, b_a, b_g]. In a
// MarginalizationInfo every 7-double block is treated as a pose, every other one as Euclidean.
#include <functional>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "estimator/common/time.h"

namespace ceres {
class CostFunction;
class Problem;
}  // namespace ceres

namespace skygvins::vio {

class MarginalizationInfo;

// The window's parameter blocks during one solve. Index 0 is the oldest state.
struct WindowParameters {
  int num_states = 0;
  std::vector<TimeNs> t_ns;
  std::vector<double*> pose;        // 7 doubles each
  std::vector<double*> speed_bias;  // 9 doubles each
  bool is_full = false;             // window_size + 1 states
  // Wraps a factor (taking ownership) so that its Jacobians are taken at the first estimates of
  // those of its blocks that are in the marginalization prior (first_estimates.h): providers'
  // factors must use it too, or they add information along the prior's frozen directions.
  // Empty when first-estimate Jacobians are off.
  std::function<ceres::CostFunction*(ceres::CostFunction*, const std::vector<double*>&)> first_estimates;
};

enum class MarginalizationKind {
  kOldest,        // state 0 leaves (the second newest frame was a keyframe)
  kSecondNewest,  // state num_states - 2 leaves (it was not a keyframe)
};

class WindowFactorProvider {
 public:
  virtual ~WindowFactorProvider() = default;
  // Step 2: add own parameter blocks and residual blocks.
  virtual void AddToProblem(const WindowParameters& window, ceres::Problem* problem) = 0;
  // Step 3: the solve finished (usable=false: it failed and VIO restored its previous states).
  virtual void OnSolved(const WindowParameters& /*window*/, bool /*usable*/) {}
  // Step 3b: own blocks whose joint marginal covariance with the newest state the provider
  // wants after a usable solve (e.g. anchor and yaw offset); empty = none. At most once per
  // VioOptions::provider_covariance_period_s of data.
  virtual std::vector<double*> CovarianceBlocks() { return {}; }
  // The joint covariance, in tangent space, of [newest pose (6: δp_w, δθ), newest speed-bias
  // (9), CovarianceBlocks()...] at the solution, from the whole window's information (every
  // residual with its robust weight, the prior, inverse depths eliminated).
  virtual void OnCovariance(const WindowParameters& /*window*/, const Eigen::MatrixXd& /*cov*/) {}
  // Step 4: add terms touching the leaving state (and own blocks to drop with it).
  virtual void AddMarginalizationTerms(const WindowParameters& window, MarginalizationKind kind,
                                       int leaving_index, MarginalizationInfo* info) = 0;
  // Step 4b: own blocks that leave with the state (e.g. the clocks of a GNSS epoch that leaves
  // with the oldest state), to eliminate where the existing prior references them. VIO asks
  // before step 4 (to drop them from the old prior) and after it: the answer must not depend on
  // whether AddMarginalizationTerms ran. A block the old prior references and no drop lists
  // stays in the new prior, so a provider that frees its memory afterwards leaves the prior
  // pointing at freed memory. Blocks not in the prior are ignored.
  virtual void AppendMarginalizedBlocks(const WindowParameters& /*window*/, MarginalizationKind /*kind*/,
                                        int /*leaving_index*/, std::vector<const double*>* /*blocks*/) {}
  // Every own block alive now (every block the provider may have put into the prior). VIO checks
  // the prior against the window's states and these before it reads the prior's blocks: a block
  // in neither was freed, and the prior is dropped (reported) instead of read.
  virtual void AppendLiveBlocks(std::vector<const double*>* /*blocks*/) const {}
  // Step 5: old address -> new address of own blocks that move when the window slides.
  virtual void AppendAddressShift(MarginalizationKind /*kind*/, int /*leaving_index*/,
                                  std::unordered_map<const double*, double*>* /*shift*/) {}
  virtual void OnWindowSlid(MarginalizationKind /*kind*/, int /*leaving_index*/) {}
  // Called when VIO resets (failure) or re-initializes: drop state tied to the window.
  virtual void OnReset() {}
  // True if this provider's factors make global position and yaw observable; VIO then stops
  // re-anchoring position and yaw of the oldest state after each solve.
  virtual bool ObservesGauge() const { return false; }
};

}  // namespace skygvins::vio
