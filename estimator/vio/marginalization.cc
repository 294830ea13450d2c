#include "estimator/vio/marginalization.h"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "estimator/vio/factors.h"

namespace skygvins::vio {
namespace {

constexpr double kEigenEps = 1e-8;  // VINS-Mono marginalization_factor.cc threshold

int TangentOf(int size) { return size == 7 ? 6 : size; }

// x ⊟ x0 for one block (tangent) and its Jacobian with respect to the ambient x.
void BlockMinus(int size, const double* x, const Eigen::VectorXd& x0, double* dx,
                Eigen::MatrixXd* dJ) {
  if (size != 7) {
    for (int k = 0; k < size; ++k) dx[k] = x[k] - x0[k];
    if (dJ) *dJ = Eigen::MatrixXd::Identity(size, size);
    return;
  }
  for (int k = 0; k < 3; ++k) dx[k] = x[k] - x0[k];
  const Eigen::Quaterniond q0(x0[6], x0[3], x0[4], x0[5]);
  const Eigen::Quaterniond q(x[6], x[3], x[4], x[5]);
  const Eigen::Quaterniond a = q0.conjugate();
  const Eigen::Quaterniond e = a * q;
  const double sign = e.w() < 0 ? -1.0 : 1.0;
  for (int k = 0; k < 3; ++k) dx[3 + k] = 2.0 * sign * e.vec()[k];
  if (dJ) {
    dJ->setZero(6, 7);
    dJ->block<3, 3>(0, 0).setIdentity();
    // vec(a ⊗ q) = (a_w I + [a_v]x) q_v + a_v q_w  (linear in q).
    dJ->block<3, 3>(3, 3) = 2.0 * sign * (a.w() * Eigen::Matrix3d::Identity() + Skew(a.vec()));
    dJ->block<3, 1>(3, 6) = 2.0 * sign * a.vec();
  }
}

class MarginalizationFactor final : public ceres::CostFunction {
 public:
  explicit MarginalizationFactor(std::shared_ptr<const MarginalizationInfo> info)
      : info_(std::move(info)) {
    for (int s : info_->kept_sizes()) mutable_parameter_block_sizes()->push_back(s);
    set_num_residuals(info_->tangent_dim());
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int n = info_->tangent_dim();
    Eigen::VectorXd dx(n);
    const auto& sizes = info_->kept_sizes();
    const auto& tsizes = info_->kept_tangent_sizes();
    std::vector<Eigen::MatrixXd> dJ(sizes.size());
    int off = 0;
    for (size_t b = 0; b < sizes.size(); ++b) {
      BlockMinus(sizes[b], parameters[b], info_->kept_values()[b], dx.data() + off,
                 jacobians ? &dJ[b] : nullptr);
      off += tsizes[b];
    }
    Eigen::Map<Eigen::VectorXd> r(residuals, n);
    r = info_->residual() + info_->jacobian() * dx;
    if (!jacobians) return true;
    off = 0;
    for (size_t b = 0; b < sizes.size(); ++b) {
      if (jacobians[b]) {
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(
            jacobians[b], n, sizes[b]);
        J = info_->jacobian().middleCols(off, tsizes[b]) * dJ[b];
      }
      off += tsizes[b];
    }
    return true;
  }

 private:
  std::shared_ptr<const MarginalizationInfo> info_;
};

}  // namespace

struct MarginalizationInfo::Term {
  std::unique_ptr<ceres::CostFunction> cost;
  std::unique_ptr<ceres::LossFunction> loss;
  std::vector<double*> blocks;
  std::vector<int> drop;
};

MarginalizationInfo::MarginalizationInfo() = default;
MarginalizationInfo::~MarginalizationInfo() = default;

void MarginalizationInfo::AddResidualBlock(ceres::CostFunction* cost, ceres::LossFunction* loss,
                                           const std::vector<double*>& blocks,
                                           const std::vector<int>& drop) {
  auto t = std::make_unique<Term>();
  t->cost.reset(cost);
  t->loss.reset(loss);
  t->blocks = blocks;
  t->drop = drop;
  terms_.push_back(std::move(t));
}

bool MarginalizationInfo::Marginalize(std::string* why) {
  // Collect blocks: dropped first, then kept, in order of first appearance.
  std::map<const double*, bool> dropped;
  std::vector<const double*> order;
  std::map<const double*, int> size_of;
  for (const auto& t : terms_) {
    const auto& sizes = t->cost->parameter_block_sizes();
    for (size_t b = 0; b < t->blocks.size(); ++b) {
      const double* p = t->blocks[b];
      if (!size_of.count(p)) {
        size_of[p] = sizes[b];
        order.push_back(p);
        dropped[p] = false;
      }
      if (std::find(t->drop.begin(), t->drop.end(), static_cast<int>(b)) != t->drop.end())
        dropped[p] = true;
    }
  }
  std::map<const double*, int> offset;
  int m = 0;
  for (const double* p : order)
    if (dropped[p]) { offset[p] = m; m += TangentOf(size_of[p]); }
  int total = m;
  kept_addr_.clear();
  kept_sizes_.clear();
  kept_tangent_.clear();
  kept_x0_.clear();
  for (const double* p : order)
    if (!dropped[p]) {
      offset[p] = total;
      total += TangentOf(size_of[p]);
      kept_addr_.push_back(p);
      kept_sizes_.push_back(size_of[p]);
      kept_tangent_.push_back(TangentOf(size_of[p]));
      kept_x0_.push_back(Eigen::Map<const Eigen::VectorXd>(p, size_of[p]));
    }
  const int n = total - m;
  dropped_dim_ = m;
  if (n == 0) {
    if (why) *why = "marginalization keeps no parameter block";
    terms_.clear();
    return false;
  }
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(total, total);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(total);
  for (const auto& t : terms_) {
    const int nr = t->cost->num_residuals();
    const auto& sizes = t->cost->parameter_block_sizes();
    Eigen::VectorXd r(nr);
    std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> Ja(
        t->blocks.size());
    std::vector<double*> jac_ptrs(t->blocks.size());
    for (size_t b = 0; b < t->blocks.size(); ++b) {
      Ja[b].resize(nr, sizes[b]);
      jac_ptrs[b] = Ja[b].data();
    }
    if (!t->cost->Evaluate(t->blocks.data(), r.data(), jac_ptrs.data()) || !r.allFinite()) {
      if (why) *why = "marginalization: a residual block evaluated non-finite";
      terms_.clear();
      return false;
    }
    std::vector<Eigen::MatrixXd> Jt(t->blocks.size());
    for (size_t b = 0; b < t->blocks.size(); ++b) {
      if (!Ja[b].allFinite()) {
        if (why) *why = "marginalization: a Jacobian evaluated non-finite";
        terms_.clear();
        return false;
      }
      Jt[b] = sizes[b] == 7 ? Eigen::MatrixXd(Ja[b] * PosePlusJacobian(t->blocks[b]))
                            : Eigen::MatrixXd(Ja[b]);
    }
    if (t->loss) {  // Robust loss: scale by sqrt(rho'), as Ceres' corrector with alpha = 0.
      double rho[3];
      t->loss->Evaluate(r.squaredNorm(), rho);
      const double s = std::sqrt(std::max(rho[1], 0.0));
      r *= s;
      for (auto& J : Jt) J *= s;
    }
    for (size_t a = 0; a < t->blocks.size(); ++a) {
      const int oa = offset[t->blocks[a]];
      g.segment(oa, Jt[a].cols()) += Jt[a].transpose() * r;
      for (size_t b = 0; b < t->blocks.size(); ++b) {
        const int ob = offset[t->blocks[b]];
        H.block(oa, ob, Jt[a].cols(), Jt[b].cols()) += Jt[a].transpose() * Jt[b];
      }
    }
  }
  terms_.clear();
  // Dropped 1-D blocks coupled to no other dropped 1-D block (inverse depths: each is tied to
  // poses only) form a diagonal sub-block: eliminate them first in O(k n^2), then the rest
  // (the leaving pose and speed/bias) by eigen-decomposition. Their coupling to the dropped
  // pose is carried by the Schur update of that first step.
  std::vector<int> diag_idx, other_idx;
  {
    std::vector<int> one_d;  // offsets of dropped 1-D blocks
    for (const double* p : order)
      if (dropped[p] && size_of[p] == 1) one_d.push_back(offset[p]);
    std::vector<char> is_diag(m, 0);
    for (const int o : one_d) {
      bool coupled = false;
      for (const int c : one_d) coupled = coupled || (c != o && H(o, c) != 0.0);
      if (!coupled && H(o, o) > kEigenEps) is_diag[o] = 1;
    }
    for (int i = 0; i < m; ++i) (is_diag[i] ? diag_idx : other_idx).push_back(i);
  }
  std::vector<int> rest_idx = other_idx;  // remaining dropped, then kept
  for (int i = m; i < total; ++i) rest_idx.push_back(i);
  const int nd = static_cast<int>(diag_idx.size());
  const int nr = static_cast<int>(rest_idx.size());
  Eigen::MatrixXd Hr(nr, nr);
  Eigen::VectorXd gr2(nr);
  for (int a = 0; a < nr; ++a) {
    gr2(a) = g(rest_idx[a]);
    for (int b = 0; b < nr; ++b) Hr(a, b) = H(rest_idx[a], rest_idx[b]);
  }
  if (nd > 0) {
    Eigen::MatrixXd B(nr, nd);  // H[rest, diag] D^-1/2
    Eigen::VectorXd gd(nd);
    for (int j = 0; j < nd; ++j) {
      const double inv_sqrt = 1.0 / std::sqrt(H(diag_idx[j], diag_idx[j]));
      gd(j) = g(diag_idx[j]) * inv_sqrt;
      for (int a = 0; a < nr; ++a) B(a, j) = H(rest_idx[a], diag_idx[j]) * inv_sqrt;
    }
    Hr.noalias() -= B * B.transpose();
    gr2.noalias() -= B * gd;
  }
  const int mo = static_cast<int>(other_idx.size());
  Eigen::MatrixXd A = Hr.bottomRightCorner(n, n);
  Eigen::VectorXd gr = gr2.tail(n);
  if (mo > 0) {
    const Eigen::MatrixXd Amm = 0.5 * (Hr.topLeftCorner(mo, mo) + Hr.topLeftCorner(mo, mo).transpose());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Amm);
    const Eigen::VectorXd ev = es.eigenvalues();
    const Eigen::VectorXd inv = (ev.array() > kEigenEps).select(ev.array().inverse(), 0.0);
    const Eigen::MatrixXd Amm_inv = es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
    const Eigen::MatrixXd Arm = Hr.block(mo, 0, n, mo);
    A -= Arm * Amm_inv * Arm.transpose();
    gr -= Arm * Amm_inv * gr2.head(mo);
  }
  A = 0.5 * (A + A.transpose());
  FactorPrior(A, gr, &jacobian_, &residual_);
  if (!jacobian_.allFinite() || !residual_.allFinite()) {
    if (why) *why = "marginalization: prior is non-finite";
    return false;
  }
  hessian_.setZero(n, n);
  hessian_.selfadjointView<Eigen::Lower>().rankUpdate(jacobian_.transpose());
  hessian_ = hessian_.selfadjointView<Eigen::Lower>();
  return true;
}

int FactorPrior(const Eigen::MatrixXd& A, const Eigen::VectorXd& g, Eigen::MatrixXd* J, Eigen::VectorXd* r0) {
  // A = P^T L L^T P by a rank-revealing pivoted Cholesky (LAPACK dpstrf's scheme, O(n^3), far
  // cheaper than an eigen-decomposition at n = 150): J = L^T P and r0 = L11^-1 (P g)_1..k. It stops
  // once the largest remaining pivot is at the rounding level of A (n eps max diag, or kEigenEps):
  // the rest is A's nullspace (the gauge) and stays free. Eigen's LDLT, used before, went on past
  // such a pivot and divided the rounding noise by it, so the rows after it were garbage
  // (street01 seed 1, gvins, 64.9 s: a new prior of cost 4700 where g^T A^+ g / 2 = 31, which
  // lifted the anchor 4.3 m in one solve; tests/estimator/vio/data/prior_street01_s1_gvins.txt).
  const int n = static_cast<int>(A.rows());
  std::vector<int> perm(n);
  for (int i = 0; i < n; ++i) perm[i] = i;
  Eigen::MatrixXd W = A;  // its lower triangle becomes L, in pivoted order
  const double max_diag = n > 0 ? A.diagonal().maxCoeff() : 0.0;
  const double tol = std::max(kEigenEps, n * std::numeric_limits<double>::epsilon() * max_diag);
  int rank = 0;
  for (int k = 0; k < n; ++k) {
    int p = k;
    for (int i = k + 1; i < n; ++i)
      if (W(i, i) > W(p, p)) p = i;
    if (!(W(p, p) > tol)) break;
    if (p != k) {  // symmetric swap: the L rows so far and the trailing block
      std::swap(perm[k], perm[p]);
      W.row(k).swap(W.row(p));
      W.col(k).swap(W.col(p));
    }
    const double d = std::sqrt(W(k, k));
    const int rest = n - k - 1;
    W(k, k) = d;
    W.col(k).tail(rest) /= d;
    // The whole trailing block (both triangles), so that later symmetric swaps stay exact.
    W.bottomRightCorner(rest, rest).noalias() -= W.col(k).tail(rest) * W.col(k).tail(rest).transpose();
    rank = k + 1;
  }
  const Eigen::MatrixXd L = W.leftCols(rank).triangularView<Eigen::Lower>();  // n x rank, pivoted rows
  J->setZero(n, n);
  for (int i = 0; i < n; ++i) J->block(0, perm[i], rank, 1) = L.row(i).transpose();
  Eigen::VectorXd Pg(n);
  for (int i = 0; i < n; ++i) Pg(i) = g(perm[i]);
  r0->setZero(n);
  r0->head(rank) = L.topRows(rank).triangularView<Eigen::Lower>().solve(Pg.head(rank));
  return rank;
}

std::vector<double*> MarginalizationInfo::KeptBlocks(
    const std::unordered_map<const double*, double*>& shift) const {
  std::vector<double*> out;
  for (const double* p : kept_addr_) {
    auto it = shift.find(p);
    out.push_back(it != shift.end() ? it->second : const_cast<double*>(p));
  }
  return out;
}

bool MarginalizationInfo::Keeps(const double* block) const {
  return std::find(kept_addr_.begin(), kept_addr_.end(), block) != kept_addr_.end();
}

ceres::CostFunction* CreateMarginalizationFactor(std::shared_ptr<const MarginalizationInfo> info) {
  return new MarginalizationFactor(std::move(info));
}

}  // namespace skygvins::vio
