#pragma once
// First-estimate Jacobians (FEJ; Huang, Mourikis & Roumeliotis, "A First-Estimates Jacobian EKF
// for improving SLAM consistency", 2008, and its use in sliding-window VIO, e.g. Li & Mourikis
// 2013). Once a parameter block has entered the marginalization prior, the prior's Jacobian on
// it is frozen at the value it had then. Factors relinearized at later values would add
// information the measurements do not carry, along directions the prior leaves free or weak
// (yaw and position exactly; roll/pitch vs. accelerometer bias and scale while driving
// straight). So every factor touching such a block gets its Jacobians at the block's first
// estimate; its residual is still evaluated at the current values.
//
// Blocks are identified by address; the window slides by an address map, as the prior does.
// 7-double blocks are poses (PoseManifold), all others Euclidean, as in marginalization.h.
#include <unordered_map>
#include <vector>

namespace ceres {
class CostFunction;
}  // namespace ceres

namespace skygvins::vio {

class FirstEstimates {
 public:
  // The block's recorded first estimate, or nullptr.
  const double* Find(const double* block) const;
  // Records `value` (`size` doubles) as the first estimate of `block` unless it has one.
  void Record(const double* block, const double* value, int size);
  // After a slide: blocks in `leaving` are forgotten, the others move through `shift`
  // (addresses not in it stay), as MarginalizationInfo::KeptBlocks.
  void Slide(const std::vector<const double*>& leaving,
             const std::unordered_map<const double*, double*>& shift);
  // Replaces the first estimate of `block` by `value` when they differ by more than
  // `max_rotation_rad` (pose blocks: the angle between the quaternions) or `max_velocity`
  // (speed-bias blocks: |v - v0|); a limit <= 0 never replaces. Returns true if replaced.
  bool RelinearizeIfFar(const double* block, const double* value, int size, double max_rotation_rad,
                        double max_velocity);
  void Clear() { values_.clear(); }
  int size() const { return static_cast<int>(values_.size()); }

  // Takes ownership of `cost` and returns a cost function that evaluates residuals at the
  // current parameters and Jacobians at the first estimates of `blocks` (copied now), or
  // `cost` itself when none of `blocks` has one.
  ceres::CostFunction* Wrap(ceres::CostFunction* cost, const std::vector<double*>& blocks) const;

 private:
  std::unordered_map<const double*, std::vector<double>> values_;
};

}  // namespace skygvins::vio
