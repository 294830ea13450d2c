// The Ceres side of VioEstimator: window problem, marginalization, covariance.
#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <unordered_map>
#include <unordered_set>

#include "estimator/vio/vio_estimator_impl.h"
#include "estimator/vio/window_covariance.h"

namespace skygvins::vio {
namespace {

// The problem's parameter blocks in a layout-independent order: by first appearance in the
// residual blocks, which Ceres keeps in the order they were added (Problem::GetParameterBlocks
// is ordered by address). Blocks without residuals, none expected, go last.
std::vector<double*> ProgramOrderBlocks(const ceres::Problem& problem) {
  std::vector<double*> blocks;
  std::vector<ceres::ResidualBlockId> residuals;
  problem.GetResidualBlocks(&residuals);
  std::unordered_set<const double*> seen;
  std::vector<double*> in_residual;
  for (const ceres::ResidualBlockId r : residuals) {
    problem.GetParameterBlocksForResidualBlock(r, &in_residual);
    for (double* b : in_residual)
      if (seen.insert(b).second) blocks.push_back(b);
  }
  std::vector<double*> all;
  problem.GetParameterBlocks(&all);
  for (double* b : all)
    if (seen.insert(b).second) blocks.push_back(b);
  return blocks;
}

double Yaw(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }
constexpr double kGaugeSqrtInfo = 1e3;  // 1 mm / 1 mrad of state 0 per unit residual
double Ms(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

}  // namespace

bool VioEstimator::Impl::GaugeObserved() const {
  for (const WindowFactorProvider* p : providers_)
    if (p->ObservesGauge()) return true;
  return false;
}

void VioEstimator::Impl::StatesToParameters() {
  for (int i = 0; i <= N_; ++i) {
    double* p = pose_par_[i].data();
    p[0] = P_[i].x(); p[1] = P_[i].y(); p[2] = P_[i].z();
    p[3] = Q_[i].x(); p[4] = Q_[i].y(); p[5] = Q_[i].z(); p[6] = Q_[i].w();
    double* s = sb_par_[i].data();
    for (int k = 0; k < 3; ++k) {
      s[k] = V_[i][k];
      s[3 + k] = Ba_[i][k];
      s[6 + k] = Bg_[i][k];
    }
  }
  inv_depth_ = fm_.InverseDepths();
}

void VioEstimator::Impl::ParametersToStates() {
  // VIO alone cannot observe position and yaw: keep those of state 0 where they were
  // (VINS-Mono double2vector), unless a provider makes them observable.
  Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p0_new(pose_par_[0][0], pose_par_[0][1], pose_par_[0][2]);
  Eigen::Vector3d p0_old = p0_new;
  if (!GaugeObserved()) {
    const Eigen::Quaterniond q0(pose_par_[0][6], pose_par_[0][3], pose_par_[0][4], pose_par_[0][5]);
    const double dyaw = Yaw(Q_[0].toRotationMatrix()) - Yaw(q0.normalized().toRotationMatrix());
    rot = Eigen::AngleAxisd(dyaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    p0_old = P_[0];
  }
  for (int i = 0; i <= N_; ++i) {
    const double* p = pose_par_[i].data();
    const double* s = sb_par_[i].data();
    const Eigen::Quaterniond q(p[6], p[3], p[4], p[5]);
    Q_[i] = Eigen::Quaterniond(rot * q.normalized().toRotationMatrix()).normalized();
    P_[i] = rot * (Eigen::Vector3d(p[0], p[1], p[2]) - p0_new) + p0_old;
    V_[i] = rot * Eigen::Vector3d(s[0], s[1], s[2]);
    Ba_[i] = Eigen::Vector3d(s[3], s[4], s[5]);
    Bg_[i] = Eigen::Vector3d(s[6], s[7], s[8]);
  }
  fm_.SetInverseDepths(inv_depth_);
}

bool VioEstimator::Impl::DropStalePrior() {
  if (!prior_) return false;
  std::vector<const double*> live;
  live.reserve(2 * static_cast<size_t>(N_ + 1) + 64);
  for (int i = 0; i <= N_; ++i) {
    live.push_back(pose_par_[i].data());
    live.push_back(sb_par_[i].data());
  }
  for (const WindowFactorProvider* p : providers_) p->AppendLiveBlocks(&live);
  std::sort(live.begin(), live.end());
  for (size_t b = 0; b < prior_blocks_.size(); ++b) {
    if (std::binary_search(live.begin(), live.end(), static_cast<const double*>(prior_blocks_[b]))) continue;
    char msg[160];
    std::snprintf(msg, sizeof(msg),
                  "marginalization prior dropped: its block %zu of %zu is neither a window state nor a live "
                  "provider block",
                  b, prior_blocks_.size());
    health_.reasons.emplace_back(msg);
    health_.last_stale_prior = msg;
    ++health_.stale_priors_dropped;
    prior_.reset();
    prior_blocks_.clear();
    fej_.Clear();
    return true;
  }
  return false;
}

bool VioEstimator::Impl::Optimize(SolveTiming* timing) {
  const auto t0 = std::chrono::steady_clock::now();
  const int k = N_;
  DropStalePrior();
  StatesToParameters();
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::CauchyLoss cauchy(opt_.cauchy_scale);
  for (int i = 0; i <= k; ++i) {
    problem.AddParameterBlock(pose_par_[i].data(), 7, &pose_manifold_);
    problem.AddParameterBlock(sb_par_[i].data(), 9);
  }
  if (prior_) {
    problem.AddResidualBlock(CreateMarginalizationFactor(prior_), nullptr, prior_blocks_);
  } else if (!GaugeObserved()) {
    // Gauge of the first solve: position and yaw of state 0 only. Fixing the whole pose would
    // also fix the alignment's roll/pitch, and the bias would absorb its error.
    problem.AddResidualBlock(CreatePositionYawGaugeFactor(P_[0], Q_[0], kGaugeSqrtInfo), nullptr,
                             pose_par_[0].data());
  }
  if (bias_prior_pending_)
    problem.AddResidualBlock(CreateAccBiasPriorFactor(Eigen::Vector3d::Zero(), opt_.init_acc_bias_sigma),
                             nullptr, sb_par_[0].data());
  for (int i = 0; i < k; ++i) {
    if (!pre_[i + 1] || pre_[i + 1]->sum_dt() > 10.0) continue;  // VINS-Mono skips > 10 s
    const std::vector<double*> blocks = {pose_par_[i].data(), sb_par_[i].data(), pose_par_[i + 1].data(),
                                         sb_par_[i + 1].data()};
    problem.AddResidualBlock(Fej(CreateImuFactor(pre_[i + 1].get()), blocks), nullptr, blocks);
  }
  const double sqrt_info = opt_.focal_for_info / opt_.reprojection_sigma_px;
  int fi = 0;
  for (const auto& [id, f] : fm_.features()) {
    if (!fm_.Usable(f)) continue;
    double* d = &inv_depth_[fi++];
    problem.AddParameterBlock(d, 1);
    const int i = f.start_frame;
    for (size_t o = 1; o < f.obs.size(); ++o) {
      const int j = i + static_cast<int>(o);
      problem.AddResidualBlock(Fej(new ProjectionFactor(f.obs[0], f.obs[o], opt_.q_b_c, p_b_c_, sqrt_info),
                                   {pose_par_[i].data(), pose_par_[j].data(), d}),
                               &cauchy, pose_par_[i].data(), pose_par_[j].data(), d);
    }
  }
  timing->num_features = fi;
  const WindowParameters wp = MakeWindowParameters(k + 1);
  for (WindowFactorProvider* p : providers_) p->AddToProblem(wp, &problem);
  const auto t1 = std::chrono::steady_clock::now();

  const std::vector<double*> blocks = ProgramOrderBlocks(problem);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  if (fi > 0) {
    // Eliminate the inverse depths (and only them): every row that holds an eliminated block is
    // then a 2-row reprojection, so Ceres uses its statically sized Schur kernels. Its own
    // ordering picks an independent set that may include speed/bias blocks (15-row IMU rows)
    // and falls back to the fully dynamic eliminator.
    //
    // Every other block gets a group of its own, numbered in the order it was added to the
    // problem: Ceres keeps a group as a std::set of addresses, so a shared group would order the
    // reduced system's columns (and the rounding of its Cholesky) by heap address, and the
    // result would change with the allocator's layout (session 8 measured 0.61-2.75 m of ATE
    // on one binary and one dataset under different glibc malloc tunables).
    // Problem::GetParameterBlocks is address-ordered too, so the blocks are numbered by their
    // first appearance in the residual blocks (ProgramOrderBlocks).
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    const double* d0 = inv_depth_.data();
    const double* d1 = d0 + inv_depth_.size();
    int next_group = 1;
    for (double* b : blocks) ordering->AddElementToGroup(b, (b >= d0 && b < d1) ? 0 : next_group++);
    so.linear_solver_ordering = ordering;
  }
  so.trust_region_strategy_type = ceres::DOGLEG;  // VINS-Mono / GVINS
  so.max_num_iterations = opt_.max_iterations;
  so.function_tolerance = opt_.function_tolerance;
  if (opt_.max_solver_time_s > 0.0) so.max_solver_time_in_seconds = opt_.max_solver_time_s;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  const double cpu0 = ThreadCpuMs();
  ceres::Solve(so, &problem, &summary);
  timing->solve_cpu_ms = ThreadCpuMs() - cpu0;
  const auto t2 = std::chrono::steady_clock::now();
  timing->build_ms = Ms(t0, t1);
  timing->solve_ms = Ms(t1, t2);
  timing->iterations = static_cast<int>(summary.iterations.size());

  bool usable = summary.IsSolutionUsable() && std::isfinite(summary.final_cost);
  for (int i = 0; i <= k && usable; ++i)
    for (double v : pose_par_[i]) usable = usable && std::isfinite(v);
  for (int i = 0; i <= k && usable; ++i)
    for (double v : sb_par_[i]) usable = usable && std::isfinite(v);
  for (double v : inv_depth_) usable = usable && std::isfinite(v);
  timing->usable = usable;
  if (usable) {
    // Inlier ratio of the vision terms at the solution (whitened residual < 3: 3 sigma).
    int n_in = 0, n_all = 0;
    int fj = 0;
    std::vector<uint64_t> outliers;
    for (const auto& [id, f] : fm_.features()) {
      if (!fm_.Usable(f)) continue;
      const double* d = &inv_depth_[fj++];
      const int i = f.start_frame;
      double sum_px = 0.0;
      int n_f = 0;
      for (size_t o = 1; o < f.obs.size(); ++o) {
        const int j = i + static_cast<int>(o);
        const ProjectionFactor pf(f.obs[0], f.obs[o], opt_.q_b_c, p_b_c_, sqrt_info);
        const double* params[3] = {pose_par_[i].data(), pose_par_[j].data(), d};
        double r[2];
        if (!pf.Evaluate(params, r, nullptr)) continue;
        ++n_all;
        n_in += r[0] * r[0] + r[1] * r[1] < 9.0;
        sum_px += std::hypot(r[0], r[1]) * opt_.reprojection_sigma_px;
        ++n_f;
      }
      if (opt_.outlier_reprojection_px > 0.0 && n_f > 0 && sum_px / n_f > opt_.outlier_reprojection_px)
        outliers.push_back(id);
    }
    timing->visual_inlier_ratio = n_all > 0 ? static_cast<double>(n_in) / n_all : 1.0;
    ParametersToStates();
    for (const uint64_t id : outliers) fm_.mutable_features().erase(id);
    timing->outliers_removed = static_cast<int>(outliers.size());
  }
  if (usable) ProviderCovariance(&problem, blocks, wp);
  for (WindowFactorProvider* p : providers_) p->OnSolved(wp, usable);
  return usable;
}

void VioEstimator::Impl::ProviderCovariance(ceres::Problem* problem, const std::vector<double*>& blocks,
                                            const WindowParameters& wp) {
  std::vector<std::pair<WindowFactorProvider*, std::vector<double*>>> asks;
  for (WindowFactorProvider* p : providers_) {
    std::vector<double*> b = p->CovarianceBlocks();
    if (!b.empty()) asks.emplace_back(p, std::move(b));
  }
  const TimeNs t = wp.t_ns[N_];
  if (asks.empty() || (last_provider_cov_t_ > 0 && t >= last_provider_cov_t_ &&
                       NsToSec(t - last_provider_cov_t_) < opt_.provider_covariance_period_s))
    return;
  // Newest pose (6) and speed-bias (9), then each provider's blocks.
  std::vector<double*> wanted = {pose_par_[N_].data(), sb_par_[N_].data()};
  std::vector<int> start;
  int dim = 15;
  for (const auto& [p, bl] : asks) {
    start.push_back(dim);
    for (double* b : bl) {
      wanted.push_back(b);
      dim += problem->HasParameterBlock(b) ? problem->ParameterBlockTangentSize(b) : 0;
    }
  }
  Eigen::MatrixXd C;
  if (!MarginalCovariance(problem, blocks, inv_depth_.data(), inv_depth_.data() + inv_depth_.size(), wanted, &C))
    return;
  last_provider_cov_t_ = t;
  for (size_t a = 0; a < asks.size(); ++a) {
    // Rows/columns of this provider: the 15 of the newest state, then its own.
    const int s0 = start[a];
    const int s1 = a + 1 < asks.size() ? start[a + 1] : dim;
    std::vector<int> idx;
    for (int i = 0; i < 15; ++i) idx.push_back(i);
    for (int i = s0; i < s1; ++i) idx.push_back(i);
    Eigen::MatrixXd Ca(idx.size(), idx.size());
    for (size_t i = 0; i < idx.size(); ++i)
      for (size_t j = 0; j < idx.size(); ++j) Ca(i, j) = C(idx[i], idx[j]);
    asks[a].first->OnCovariance(wp, Ca);
  }
}

bool MarginalCovariance(ceres::Problem* problem, const std::vector<double*>& blocks, const double* eliminate_begin,
                        const double* eliminate_end, const std::vector<double*>& wanted, Eigen::MatrixXd* cov) {
  for (double* b : wanted)
    if (!problem->HasParameterBlock(b) || (b >= eliminate_begin && b < eliminate_end)) return false;
  // Full Jacobian at the current values, columns in tangent space, blocks in the given order.
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  eo.apply_loss_function = true;
  eo.num_threads = 1;
  ceres::CRSMatrix crs;
  double cost = 0.0;
  if (!problem->Evaluate(eo, &cost, nullptr, nullptr, &crs)) return false;
  std::vector<int> col_kind(crs.num_cols, 0);  // >= 0: dense index; -1 - k: eliminated block k
  std::unordered_map<const double*, int> dense_off;
  int nd = 0, nr = 0;
  for (double* b : blocks) {
    const int ts = problem->ParameterBlockTangentSize(b);
    const int c0 = nd + nr;
    if (nd + nr + ts > crs.num_cols) return false;
    if (b >= eliminate_begin && b < eliminate_end) {
      if (ts != 1) return false;
      col_kind[c0] = -1 - nd;
      ++nd;
    } else {
      dense_off[b] = nr;
      for (int c = 0; c < ts; ++c) col_kind[c0 + c] = nr + c;
      nr += ts;
    }
  }
  if (nd + nr != crs.num_cols) return false;
  // H = J^T J per row: dense block Hrr, eliminated diagonal hdd, their coupling hdr.
  Eigen::MatrixXd Hrr = Eigen::MatrixXd::Zero(nr, nr);
  std::vector<double> hdd(nd, 0.0);
  std::vector<std::vector<std::pair<int, double>>> hdr(nd);
  std::vector<std::pair<int, double>> row_dense;
  for (int r = 0; r < crs.num_rows; ++r) {
    row_dense.clear();
    int elim = -1;
    double je = 0.0;
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) {
      const int kind = col_kind[crs.cols[k]];
      const double v = crs.values[k];
      if (kind >= 0) {
        row_dense.emplace_back(kind, v);
      } else if (elim < 0 || -1 - kind == elim) {
        elim = -1 - kind;
        je += v;
      } else {
        return false;  // two eliminated blocks in one residual
      }
    }
    for (const auto& [a, va] : row_dense)
      for (const auto& [b, vb] : row_dense) Hrr(a, b) += va * vb;
    if (elim >= 0) {
      hdd[elim] += je * je;
      for (const auto& [a, va] : row_dense) hdr[elim].emplace_back(a, je * va);
    }
  }
  std::vector<std::pair<int, double>> h;
  for (int d = 0; d < nd; ++d) {
    if (!(hdd[d] > 0.0)) continue;  // unconstrained: contributes nothing
    std::sort(hdr[d].begin(), hdr[d].end());
    h.clear();
    for (const auto& e : hdr[d]) {
      if (!h.empty() && h.back().first == e.first) h.back().second += e.second;
      else h.push_back(e);
    }
    for (const auto& [a, va] : h)
      for (const auto& [b, vb] : h) Hrr(a, b) -= va * vb / hdd[d];
  }
  std::vector<int> sel;
  for (double* b : wanted) {
    const int off = dense_off.at(b);
    for (int c = 0; c < problem->ParameterBlockTangentSize(b); ++c) sel.push_back(off + c);
  }
  // A gauge left weakly fixed only stretches gauge directions; a relative floor keeps the
  // factorization defined (1e-12 of each diagonal entry, of the largest one where it is 0).
  const double empty_floor = 1e-12 * std::max(1.0, Hrr.diagonal().maxCoeff());
  for (int i = 0; i < nr; ++i) Hrr(i, i) += Hrr(i, i) > 0.0 ? 1e-12 * Hrr(i, i) : empty_floor;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(Hrr);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return false;
  const int m = static_cast<int>(sel.size());
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(nr, m);
  for (int i = 0; i < m; ++i) E(sel[i], i) = 1.0;
  const Eigen::MatrixXd X = ldlt.solve(E);
  Eigen::MatrixXd C(m, m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) C(i, j) = 0.5 * (X(sel[i], j) + X(sel[j], i));
  if (!C.allFinite()) return false;
  *cov = C;
  return true;
}

void VioEstimator::Impl::Marginalize(MarginalizationKind kind) {
  StatesToParameters();
  DropStalePrior();
  const WindowParameters wp = MakeWindowParameters(N_ + 1);
  auto info = std::make_shared<MarginalizationInfo>();
  std::unordered_map<const double*, double*> shift;
  if (kind == MarginalizationKind::kOldest) {
    if (prior_) {
      std::vector<const double*> leaving = {pose_par_[0].data(), sb_par_[0].data()};
      for (WindowFactorProvider* p : providers_) p->AppendMarginalizedBlocks(wp, kind, 0, &leaving);
      std::vector<int> drop;
      for (size_t b = 0; b < prior_blocks_.size(); ++b)
        if (std::find(leaving.begin(), leaving.end(), prior_blocks_[b]) != leaving.end())
          drop.push_back(static_cast<int>(b));
      info->AddResidualBlock(CreateMarginalizationFactor(prior_), nullptr, prior_blocks_, drop);
    }
    if (bias_prior_pending_) {
      info->AddResidualBlock(CreateAccBiasPriorFactor(Eigen::Vector3d::Zero(), opt_.init_acc_bias_sigma),
                             nullptr, {sb_par_[0].data()}, {0});
      bias_prior_pending_ = false;
    }
    if (pre_[1] && pre_[1]->sum_dt() < 10.0)
      info->AddResidualBlock(Fej(CreateImuFactor(pre_[1].get()),
                                 {pose_par_[0].data(), sb_par_[0].data(), pose_par_[1].data(), sb_par_[1].data()}),
                             nullptr,
                             {pose_par_[0].data(), sb_par_[0].data(), pose_par_[1].data(), sb_par_[1].data()},
                             {0, 1});
    const double sqrt_info = opt_.focal_for_info / opt_.reprojection_sigma_px;
    int fi = 0;
    for (const auto& [id, f] : fm_.features()) {
      if (!fm_.Usable(f)) continue;
      double* d = &inv_depth_[fi++];
      if (f.start_frame != 0) continue;
      for (size_t o = 1; o < f.obs.size(); ++o)
        info->AddResidualBlock(Fej(new ProjectionFactor(f.obs[0], f.obs[o], opt_.q_b_c, p_b_c_, sqrt_info),
                                   {pose_par_[0].data(), pose_par_[o].data(), d}),
                               new ceres::CauchyLoss(opt_.cauchy_scale),
                               {pose_par_[0].data(), pose_par_[o].data(), d}, {0, 2});
    }
    for (WindowFactorProvider* p : providers_) p->AddMarginalizationTerms(wp, kind, 0, info.get());
    for (int i = 1; i <= N_; ++i) {
      shift[pose_par_[i].data()] = pose_par_[i - 1].data();
      shift[sb_par_[i].data()] = sb_par_[i - 1].data();
    }
    for (WindowFactorProvider* p : providers_) p->AppendAddressShift(kind, 0, &shift);
  } else {
    const int leave = N_ - 1;
    bool touches = false;
    std::vector<int> drop;
    for (size_t b = 0; b < prior_blocks_.size(); ++b)
      if (prior_blocks_[b] == pose_par_[leave].data() || prior_blocks_[b] == sb_par_[leave].data()) {
        drop.push_back(static_cast<int>(b));
        touches = true;
      }
    for (WindowFactorProvider* p : providers_) p->AddMarginalizationTerms(wp, kind, leave, info.get());
    const bool provider_terms = info->num_terms() > 0;
    if (!touches && !provider_terms) return;  // prior stays as it is
    if (prior_) info->AddResidualBlock(CreateMarginalizationFactor(prior_), nullptr, prior_blocks_, drop);
    shift[pose_par_[N_].data()] = pose_par_[leave].data();
    shift[sb_par_[N_].data()] = sb_par_[leave].data();
    for (WindowFactorProvider* p : providers_) p->AppendAddressShift(kind, leave, &shift);
  }
  std::string why;
  if (!info->Marginalize(&why)) {
    health_.reasons.push_back("marginalization failed, prior dropped: " + why);
    prior_.reset();
    prior_blocks_.clear();
    fej_.Clear();
    return;
  }
  prior_blocks_ = info->KeptBlocks(shift);
  prior_ = info;
  std::vector<const double*> gone = kind == MarginalizationKind::kOldest
                                       ? std::vector<const double*>{pose_par_[0].data(), sb_par_[0].data()}
                                       : std::vector<const double*>{pose_par_[N_ - 1].data(), sb_par_[N_ - 1].data()};
  // Provider blocks eliminated now (their memory may be reused by new blocks): forget them too.
  const int leave = kind == MarginalizationKind::kOldest ? 0 : N_ - 1;
  for (WindowFactorProvider* p : providers_) p->AppendMarginalizedBlocks(wp, kind, leave, &gone);
  RecordFirstEstimates(gone, shift);
  if (!GaugeObserved()) health_.prior_gauge_leak = PriorGaugeLeak(*prior_);
}

double VioEstimator::Impl::PriorGaugeLeak(const MarginalizationInfo& info) const {
  // Gauge directions at the prior's linearization point (as in the gauge test): translations,
  // and yaw ε about world z through state 0: δp = ε z × (p - c), δθ = ε R^T z, δv = ε z × v.
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d c = P_[0];
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(info.tangent_dim(), 4);
  int off = 0;
  for (size_t b = 0; b < info.kept_sizes().size(); ++b) {
    const Eigen::VectorXd& x0 = info.kept_values()[b];
    if (info.kept_sizes()[b] == 7) {
      const Eigen::Quaterniond q(x0[6], x0[3], x0[4], x0[5]);
      N.block<3, 3>(off, 0).setIdentity();
      N.block<3, 1>(off, 3) = z.cross(Eigen::Vector3d(x0.head<3>()) - c);
      N.block<3, 1>(off + 3, 3) = q.conjugate() * z;
    } else if (info.kept_sizes()[b] == 9) {
      N.block<3, 1>(off, 3) = z.cross(Eigen::Vector3d(x0.head<3>()));
    } else {
      return -1.0;  // a block this module does not know
    }
    off += info.kept_tangent_sizes()[b];
  }
  const Eigen::MatrixXd U = Eigen::HouseholderQR<Eigen::MatrixXd>(N).householderQ() *
                            Eigen::MatrixXd::Identity(N.rows(), N.cols());
  const Eigen::MatrixXd& H = info.Hessian();
  const double h = H.norm();
  return h > 0 ? (H * U).norm() / h : 0.0;
}

void VioEstimator::Impl::ComputeNewestCovariance() {
  // Information of the window states (15 per state: δp, δθ, δv, δba, δbg) from the IMU
  // factors, the prior (its blocks on window states) and the reprojection factors with
  // every inverse depth eliminated (Schur, per feature). Position and yaw of state 0 are
  // pinned (VIO gauge), so the result is relative to the oldest state. Provider blocks are
  // treated as known (conditioning), which makes this slightly optimistic under fusion.
  const int n = N_;  // distinct states 0..N-1 after the slide
  const int dim = 15 * n;
  StatesToParameters();
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(dim, dim);
  auto block_index = [&](const double* p, int* off, bool* pose) {
    for (int i = 0; i < n; ++i) {
      if (p == pose_par_[i].data()) { *off = 15 * i; *pose = true; return true; }
      if (p == sb_par_[i].data()) { *off = 15 * i + 6; *pose = false; return true; }
    }
    return false;
  };
  auto accumulate = [&](ceres::CostFunction* cost, const std::vector<double*>& blocks) {
    const int nr = cost->num_residuals();
    const auto& sizes = cost->parameter_block_sizes();
    std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(blocks.size());
    std::vector<double*> jp(blocks.size());
    for (size_t b = 0; b < blocks.size(); ++b) {
      J[b].resize(nr, sizes[b]);
      jp[b] = J[b].data();
    }
    Eigen::VectorXd r(nr);
    if (!cost->Evaluate(blocks.data(), r.data(), jp.data())) return;
    std::vector<Eigen::MatrixXd> Jt(blocks.size());
    std::vector<int> off(blocks.size(), -1);
    for (size_t b = 0; b < blocks.size(); ++b) {
      bool pose = false;
      if (!block_index(blocks[b], &off[b], &pose)) continue;
      Jt[b] = pose ? Eigen::MatrixXd(J[b] * PosePlusJacobian(blocks[b])) : Eigen::MatrixXd(J[b]);
    }
    for (size_t a = 0; a < blocks.size(); ++a) {
      if (off[a] < 0 || !Jt[a].allFinite()) continue;
      for (size_t b = 0; b < blocks.size(); ++b) {
        if (off[b] < 0 || !Jt[b].allFinite()) continue;
        H.block(off[a], off[b], Jt[a].cols(), Jt[b].cols()) += Jt[a].transpose() * Jt[b];
      }
    }
  };
  if (prior_) {
    // The prior's information J^T J in its tangent at x0 (cached by Marginalize). At the
    // current states the tangent differs from x0's by the rotation moved since, O(1e-3 rad).
    const Eigen::MatrixXd& Hp = prior_->Hessian();
    const auto& ts = prior_->kept_tangent_sizes();
    std::vector<int> poff(ts.size()), woff(ts.size(), -1);
    for (size_t b = 0, o = 0; b < ts.size(); o += ts[b], ++b) {
      poff[b] = static_cast<int>(o);
      bool pose = false;
      if (!block_index(prior_blocks_[b], &woff[b], &pose)) woff[b] = -1;
    }
    for (size_t a = 0; a < ts.size(); ++a) {
      if (woff[a] < 0) continue;
      for (size_t b = 0; b < ts.size(); ++b)
        if (woff[b] >= 0) H.block(woff[a], woff[b], ts[a], ts[b]) += Hp.block(poff[a], poff[b], ts[a], ts[b]);
    }
  }
  for (int i = 0; i + 1 < n; ++i) {
    if (!pre_[i + 1]) continue;
    const std::vector<double*> blocks = {pose_par_[i].data(), sb_par_[i].data(), pose_par_[i + 1].data(),
                                         sb_par_[i + 1].data()};
    std::unique_ptr<ceres::CostFunction> c(Fej(CreateImuFactor(pre_[i + 1].get()), blocks));
    accumulate(c.get(), blocks);
  }
  const double sqrt_info = opt_.focal_for_info / opt_.reprojection_sigma_px;
  ceres::CauchyLoss cauchy(opt_.cauchy_scale);
  std::vector<Eigen::Matrix<double, 1, 6>> hpd;
  std::vector<char> touched(n, 0);
  int fi = 0;
  for (const auto& [id, f] : fm_.features()) {
    if (!fm_.Usable(f)) continue;
    double* d = &inv_depth_[fi++];
    if (f.end_frame() >= n) continue;
    // Per feature: H_pp += Σ J_p^T J_p - H_pd H_dd^-1 H_dp, with H_pd summed per state first
    // (a feature touches each state once, however many of its residuals involve it).
    hpd.assign(n, Eigen::Matrix<double, 1, 6>::Zero());
    std::fill(touched.begin(), touched.end(), 0);
    double hdd = 0.0;
    for (size_t o = 1; o < f.obs.size(); ++o) {
      const int i = f.start_frame, j = i + static_cast<int>(o);
      ProjectionFactor pf(f.obs[0], f.obs[o], opt_.q_b_c, p_b_c_, sqrt_info);
      const double* params[3] = {FejPoint(pose_par_[i].data()), FejPoint(pose_par_[j].data()), d};
      Eigen::Matrix<double, 2, 7, Eigen::RowMajor> Ji, Jj;
      Eigen::Vector2d Jd, r;
      double* jac[3] = {Ji.data(), Jj.data(), Jd.data()};
      if (!pf.Evaluate(params, r.data(), jac)) continue;
      double rho[3];
      cauchy.Evaluate(r.squaredNorm(), rho);
      const double w = std::sqrt(std::max(rho[1], 0.0));
      const Eigen::Matrix<double, 2, 6> Ai = w * Ji * PosePlusJacobian(params[0]);
      const Eigen::Matrix<double, 2, 6> Aj = w * Jj * PosePlusJacobian(params[1]);
      const Eigen::Vector2d Ad = w * Jd;
      if (!Ai.allFinite() || !Aj.allFinite() || !Ad.allFinite()) continue;
      H.block<6, 6>(15 * i, 15 * i) += Ai.transpose() * Ai;
      H.block<6, 6>(15 * j, 15 * j) += Aj.transpose() * Aj;
      H.block<6, 6>(15 * i, 15 * j) += Ai.transpose() * Aj;
      H.block<6, 6>(15 * j, 15 * i) += Aj.transpose() * Ai;
      hdd += Ad.squaredNorm();
      hpd[i] += Ad.transpose() * Ai;
      hpd[j] += Ad.transpose() * Aj;
      touched[i] = touched[j] = 1;
    }
    if (hdd <= 1e-12) continue;
    for (int a = 0; a < n; ++a) {
      if (!touched[a]) continue;
      for (int b = 0; b < n; ++b)
        if (touched[b]) H.block<6, 6>(15 * a, 15 * b) -= hpd[a].transpose() * hpd[b] / hdd;
    }
  }
  // Gauge: pin position and yaw (about world z, expressed in body tangent) of state 0.
  constexpr double kPin = 1e10;
  H.block<3, 3>(0, 0) += kPin * Eigen::Matrix3d::Identity();
  const Eigen::Vector3d yaw_b = Q_[0].conjugate() * Eigen::Vector3d::UnitZ();
  H.block<3, 3>(3, 3) += kPin * yaw_b * yaw_b.transpose();
  H = 0.5 * (H + H.transpose());
  Eigen::LDLT<Eigen::MatrixXd> ldlt(H);
  if (ldlt.info() != Eigen::Success) return;
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(dim, 6);
  E.block<6, 6>(15 * (n - 1), 0).setIdentity();
  const Eigen::MatrixXd C = ldlt.solve(E);
  const Eigen::Matrix<double, 6, 6> cov = C.block<6, 6>(15 * (n - 1), 0);
  if (cov.allFinite() && cov.diagonal().minCoeff() > 0) newest_cov_ = 0.5 * (cov + cov.transpose());
}

}  // namespace skygvins::vio
