#pragma once
// Marginalization by Schur complement (Sibley et al.; as used by OKVIS / VINS-Mono).
// Residual blocks touching the leaving states are linearized at the current values; the
// dropped blocks are eliminated and the rest becomes a linear prior
//   r(x) = r0 + J (x ⊟ x0)
// on the kept blocks, added to the next window problem by CreateMarginalizationFactor.
// 7-double blocks are poses (PoseManifold tangent, x ⊟ x0 = [p - p0, 2 vec(q0^-1 q)]);
// all other blocks are Euclidean.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

namespace ceres {
class CostFunction;
class LossFunction;
}  // namespace ceres

namespace skygvins::vio {

class MarginalizationInfo {
 public:
  MarginalizationInfo();
  ~MarginalizationInfo();
  MarginalizationInfo(const MarginalizationInfo&) = delete;
  MarginalizationInfo& operator=(const MarginalizationInfo&) = delete;

  // Takes ownership of `cost` and `loss` (loss may be null). `drop` lists indices into
  // `blocks` of the parameter blocks to eliminate. Blocks are read (not kept) in Marginalize.
  void AddResidualBlock(ceres::CostFunction* cost, ceres::LossFunction* loss,
                        const std::vector<double*>& blocks, const std::vector<int>& drop);

  // Linearizes every residual block at the current parameter values and eliminates the
  // dropped blocks. Returns false (with `why`) if a block evaluates non-finite or nothing
  // would be kept. Cost functions are released afterwards.
  bool Marginalize(std::string* why);

  // Kept blocks after the window slides: every address is mapped through `shift`
  // (addresses not in it are kept as they are). Order matches the prior's columns.
  std::vector<double*> KeptBlocks(const std::unordered_map<const double*, double*>& shift) const;
  bool Keeps(const double* block) const;
  int num_terms() const { return static_cast<int>(terms_.size()); }

  // The prior, valid after Marginalize().
  const Eigen::MatrixXd& jacobian() const { return jacobian_; }   // rows = cols = tangent dim
  const Eigen::VectorXd& residual() const { return residual_; }
  const Eigen::MatrixXd& Hessian() const { return hessian_; }  // J^T J, computed once
  const std::vector<int>& kept_sizes() const { return kept_sizes_; }         // ambient
  const std::vector<int>& kept_tangent_sizes() const { return kept_tangent_; }
  const std::vector<const double*>& kept_addresses() const { return kept_addr_; }
  const std::vector<Eigen::VectorXd>& kept_values() const { return kept_x0_; }
  int tangent_dim() const { return static_cast<int>(residual_.size()); }
  int num_dropped_tangent() const { return dropped_dim_; }

 private:
  struct Term;
  std::vector<std::unique_ptr<Term>> terms_;
  std::vector<const double*> kept_addr_;
  std::vector<int> kept_sizes_, kept_tangent_;
  std::vector<Eigen::VectorXd> kept_x0_;
  Eigen::MatrixXd jacobian_;
  Eigen::VectorXd residual_;
  Eigen::MatrixXd hessian_;
  int dropped_dim_ = 0;
};

// The prior as a Ceres cost function over info->KeptBlocks(shift) (same order).
ceres::CostFunction* CreateMarginalizationFactor(std::shared_ptr<const MarginalizationInfo> info);

// The prior's factorization of the Schur complement A (symmetric positive semi-definite) and its
// gradient g: J (n x n; the rows past the rank are zero) and r0 with J^T J = A and J^T r0 = g on
// the range of A. Returns the rank. Used by Marginalize; exposed for tests.
int FactorPrior(const Eigen::MatrixXd& A, const Eigen::VectorXd& g, Eigen::MatrixXd* J, Eigen::VectorXd* r0);

}  // namespace skygvins::vio
