#include "estimator/vio/first_estimates.h"

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <memory>

#include "estimator/vio/factors.h"

namespace skygvins::vio {
namespace {

class FirstEstimateCost final : public ceres::CostFunction {
 public:
  // fej[b]: first estimate of block b (empty: evaluate at the current value).
  FirstEstimateCost(ceres::CostFunction* inner, std::vector<std::vector<double>> fej)
      : inner_(inner), fej_(std::move(fej)) {
    *mutable_parameter_block_sizes() = inner_->parameter_block_sizes();
    set_num_residuals(inner_->num_residuals());
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    if (!inner_->Evaluate(parameters, residuals, nullptr)) return false;
    if (!jacobians) return true;
    const auto& sizes = parameter_block_sizes();
    const size_t nb = sizes.size();
    const int nr = num_residuals();
    // Stack buffers for the window's factors (at most 4 blocks, 15 residuals); this runs once
    // per factor and iteration.
    constexpr size_t kMaxBlocks = 8;
    constexpr int kMaxResiduals = 32;
    std::array<const double*, kMaxBlocks> at_small;
    std::vector<const double*> at_large;
    const double** at = at_small.data();
    if (nb > kMaxBlocks) {
      at_large.resize(nb);
      at = at_large.data();
    }
    for (size_t b = 0; b < nb; ++b) at[b] = fej_[b].empty() ? parameters[b] : fej_[b].data();
    std::array<double, kMaxResiduals> scratch_small;
    std::vector<double> scratch_large;
    double* scratch = scratch_small.data();
    if (nr > kMaxResiduals) {
      scratch_large.resize(nr);
      scratch = scratch_large.data();
    }
    if (!inner_->Evaluate(at, scratch, jacobians)) return false;
    // A pose Jacobian came out in the ambient coordinates of the first estimate x0; Ceres
    // multiplies it by the plus-Jacobian at the current x. Hand it J(x0) Plus(x0) Plus(x)^+,
    // so that the tangent Jacobian Ceres sees is the one at x0.
    for (size_t b = 0; b < nb; ++b) {
      if (!jacobians[b] || fej_[b].empty() || sizes[b] != 7) continue;
      const Eigen::Matrix<double, 7, 7> M = PosePlusJacobian(fej_[b].data()) * PosePlusJacobianPinv(parameters[b]);
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>> J(jacobians[b], nr, 7);
      J = (J * M).eval();
    }
    return true;
  }

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  std::vector<std::vector<double>> fej_;
};

}  // namespace

const double* FirstEstimates::Find(const double* block) const {
  auto it = values_.find(block);
  return it == values_.end() ? nullptr : it->second.data();
}

void FirstEstimates::Record(const double* block, const double* value, int size) {
  if (!values_.count(block)) values_[block] = std::vector<double>(value, value + size);
}

bool FirstEstimates::RelinearizeIfFar(const double* block, const double* value, int size,
                                      double max_rotation_rad, double max_velocity) {
  auto it = values_.find(block);
  if (it == values_.end() || static_cast<int>(it->second.size()) != size) return false;
  const std::vector<double>& x0 = it->second;
  bool far = false;
  if (size == 7 && max_rotation_rad > 0) {
    const Eigen::Quaterniond q0(x0[6], x0[3], x0[4], x0[5]), q(value[6], value[3], value[4], value[5]);
    far = q0.angularDistance(q) > max_rotation_rad;
  } else if (size == 9 && max_velocity > 0) {
    far = (Eigen::Vector3d(value[0], value[1], value[2]) - Eigen::Vector3d(x0[0], x0[1], x0[2])).norm() > max_velocity;
  }
  if (far) it->second.assign(value, value + size);
  return far;
}

void FirstEstimates::Slide(const std::vector<const double*>& leaving,
                           const std::unordered_map<const double*, double*>& shift) {
  std::unordered_map<const double*, std::vector<double>> moved;
  for (auto& [block, value] : values_) {
    if (std::find(leaving.begin(), leaving.end(), block) != leaving.end()) continue;
    auto it = shift.find(block);
    moved[it != shift.end() ? it->second : block] = std::move(value);
  }
  values_ = std::move(moved);
}

ceres::CostFunction* FirstEstimates::Wrap(ceres::CostFunction* cost,
                                          const std::vector<double*>& blocks) const {
  std::vector<std::vector<double>> fej(blocks.size());
  bool any = false;
  for (size_t b = 0; b < blocks.size(); ++b) {
    auto it = values_.find(blocks[b]);
    if (it == values_.end()) continue;
    fej[b] = it->second;
    any = true;
  }
  if (!any) return cost;
  return new FirstEstimateCost(cost, std::move(fej));
}

}  // namespace skygvins::vio
