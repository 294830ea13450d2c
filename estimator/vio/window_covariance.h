#pragma once
// Marginal covariance of chosen parameter blocks from a window problem's information at its
// current values: J^T J of every residual block (robust weights applied, a marginalization prior
// being one of them), 1-D blocks in [eliminate_begin, eliminate_end) (inverse depths, each tied
// to poses only) eliminated by their Schur complement, the rest factorized densely.
#include <vector>

#include <Eigen/Core>

namespace ceres {
class Problem;
}  // namespace ceres

namespace skygvins::vio {

// blocks: every parameter block of the problem, in the order the columns should take (the
// result does not depend on it beyond rounding). wanted: blocks of the result, in this order;
// the result is in their tangent spaces. Returns false (cov untouched) when a wanted block is
// missing, a residual ties two eliminated blocks, or the information is not positive definite.
bool MarginalCovariance(ceres::Problem* problem, const std::vector<double*>& blocks, const double* eliminate_begin,
                        const double* eliminate_end, const std::vector<double*>& wanted, Eigen::MatrixXd* cov);

}  // namespace skygvins::vio
