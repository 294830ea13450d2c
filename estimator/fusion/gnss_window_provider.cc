#include "estimator/fusion/gnss_window_provider.h"

#include <cmath>

#include <ceres/ceres.h>

#include "estimator/fusion/gnss_factors.h"
#include "estimator/vio/marginalization.h"

namespace skygvins::fusion {
namespace {

Eigen::Matrix3d RotZ(double psi) { return Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

// The factor with first-estimate Jacobians where the window asks for them.
ceres::CostFunction* Fej(const vio::WindowParameters& w, ceres::CostFunction* c, const std::vector<double*>& blocks) {
  return w.first_estimates ? w.first_estimates(c, blocks) : c;
}

Eigen::Vector3d PoseP(const double* pose) { return Eigen::Vector3d(pose[0], pose[1], pose[2]); }
Eigen::Quaterniond PoseQ(const double* pose) {
  return Eigen::Quaterniond(pose[6], pose[3], pose[4], pose[5]).normalized();
}

}  // namespace

GnssWindowProvider::GnssWindowProvider(const GnssWindowOptions& options) : opt_(options) {
  if (opt_.robust) loss_ = std::make_unique<ceres::HuberLoss>(opt_.huber_whitened);
}

GnssWindowProvider::~GnssWindowProvider() = default;

ceres::LossFunction* GnssWindowProvider::NewLoss() const {
  return opt_.robust ? new ceres::HuberLoss(opt_.huber_whitened) : nullptr;  // owned by the info
}

void GnssWindowProvider::Initialize(double psi, const Eigen::Vector3d& anchor_ecef, const Eigen::Matrix3d& R_ecef_enu) {
  initialized_ = true;
  psi_ = psi;
  for (int k = 0; k < 3; ++k) anchor_[k] = anchor_ecef[k];
  R_ecef_enu_ = R_ecef_enu;
}

void GnssWindowProvider::Deactivate() {
  initialized_ = false;
  in_prior_ = false;
  epochs_.clear();
  residuals_.clear();
  cov_t_ = 0;
  last_fused_t_ = 0;
  newest_in_problem_t_ = 0;
  factors_last_ = 0;
}

void GnssWindowProvider::OnReset() { Deactivate(); }

Eigen::Vector3d GnssWindowProvider::ToEcef(const Eigen::Vector3d& p_w) const {
  return Eigen::Vector3d(anchor_[0], anchor_[1], anchor_[2]) + R_ecef_enu_ * RotZ(psi_) * p_w;
}

void GnssWindowProvider::AddEpoch(const GnssEpochResult& r) {
  if (!initialized_) return;
  if (!(r.has_fix || r.meas_without_fix) || r.meas.size() < static_cast<size_t>(opt_.min_satellites)) return;
  if (!epochs_.empty() && r.t_ns <= epochs_.back()->t_ns) return;
  auto e = std::make_unique<Epoch>();
  e->t_ns = r.t_ns;
  e->meas = r.meas;
  // Without a fix there is no Doppler velocity solution: start from the previous epoch's drift.
  e->drift = r.has_fix || epochs_.empty() ? r.clock_drift_mps : epochs_.back()->drift;
  epochs_.push_back(std::move(e));
}

bool GnssWindowProvider::Bracket(const vio::WindowParameters& w, TimeNs t, int* i, double* tau) {
  const int n = w.num_states;
  if (n < 2 || t < w.t_ns[0] || t > w.t_ns[n - 1]) return false;
  int k = 0;
  while (k + 2 < n && t >= w.t_ns[k + 1]) ++k;  // t_k <= t < t_{k+1}; the newest closes [t_{n-2}, t_{n-1}]
  const double span = static_cast<double>(w.t_ns[k + 1] - w.t_ns[k]);
  if (!(span > 0)) return false;
  *i = k;
  *tau = static_cast<double>(t - w.t_ns[k]) / span;
  return true;
}

Eigen::Vector3d GnssWindowProvider::AntennaEcef(const vio::WindowParameters& w, int i, double tau) const {
  const double* a = w.pose[i];
  const double* b = w.pose[i + 1];
  const Eigen::Vector3d p = (1.0 - tau) * (PoseP(a) + PoseQ(a) * opt_.lever_arm_b) +
                            tau * (PoseP(b) + PoseQ(b) * opt_.lever_arm_b);
  return ToEcef(p);
}

void GnssWindowProvider::InitClocks(const vio::WindowParameters& w, int i, double tau, const Epoch* prev,
                                    Epoch* e) const {
  // Clock bias per system: mean of (pseudorange - range) at the current position estimate.
  const Eigen::Vector3d p = AntennaEcef(w, i, tau);
  double sum[4] = {0, 0, 0, 0};
  int cnt[4] = {0, 0, 0, 0};
  for (const GnssMeasurement& m : e->meas) {
    sum[m.clock_index] += m.pseudorange_m - (m.sat_p_ecef - p).norm();
    cnt[m.clock_index]++;
  }
  // A system without a measurement here continues the previous epoch's clock by the drift.
  const double dt = prev ? NsToSec(e->t_ns - prev->t_ns) : 0.0;
  const bool chain = opt_.chain_all_clocks && prev && prev->clocks_initialized && dt <= opt_.max_epoch_gap_s;
  for (int s = 0; s < 4; ++s) {
    if (cnt[s] > 0) {
      e->has_clk[s] = true;
      e->clk[s] = sum[s] / cnt[s];
    } else if (chain && prev->has_clk[s]) {
      e->has_clk[s] = true;
      e->clk[s] = prev->clk[s] + 0.5 * (prev->drift + e->drift) * dt;
    } else {
      e->has_clk[s] = false;
      e->clk[s] = 0.0;
    }
  }
  e->clocks_initialized = true;
}

int GnssWindowProvider::AddEpochFactors(const vio::WindowParameters& w, Epoch* e, int i, double tau,
                                        ceres::Problem* problem, vio::MarginalizationInfo* info) {
  int added = 0;
  double* pi = w.pose[i];
  double* pj = w.pose[i + 1];
  double* si = w.speed_bias[i];
  double* sj = w.speed_bias[i + 1];
  for (const GnssMeasurement& m : e->meas) {
    if (!e->has_clk[m.clock_index]) continue;
    double* clk = &e->clk[m.clock_index];
    const std::vector<double*> pr_blocks = {pi, pj, &psi_, anchor_, clk};
    if (problem) {
      problem->AddResidualBlock(Fej(w, new PseudorangeFactor(m, tau, opt_.lever_arm_b, R_ecef_enu_), pr_blocks),
                                loss_.get(), pr_blocks);
    } else {
      // Blocks: pose_i (the leaving state, i == 0), pose_j, psi, anchor, clock -> drop pose_i, clock.
      info->AddResidualBlock(Fej(w, new PseudorangeFactor(m, tau, opt_.lever_arm_b, R_ecef_enu_), pr_blocks),
                             NewLoss(), pr_blocks, {0, 4});
    }
    ++added;
    if (!m.has_doppler) continue;
    const std::vector<double*> dop_blocks = {pi, si, pj, sj, &psi_, anchor_, &e->drift};
    if (problem) {
      problem->AddResidualBlock(Fej(w, new DopplerFactor(m, tau, opt_.lever_arm_b, R_ecef_enu_), dop_blocks),
                                loss_.get(), dop_blocks);
    } else {
      info->AddResidualBlock(Fej(w, new DopplerFactor(m, tau, opt_.lever_arm_b, R_ecef_enu_), dop_blocks), NewLoss(),
                             dop_blocks, {0, 1, 6});
    }
    ++added;
  }
  return added;
}

void GnssWindowProvider::AddToProblem(const vio::WindowParameters& w, ceres::Problem* problem) {
  factors_last_ = 0;
  newest_in_problem_t_ = 0;
  if (!initialized_) return;
  // Epochs older than the window (e.g. received before the window reached them) carry no prior
  // information yet: drop them. Epochs referenced by the prior are always inside the window.
  // (An initialized epoch left behind would mean a skipped marginalization, i.e. the prior was
  // dropped: after 5 s it cannot be referenced any more.)
  while (!epochs_.empty() && epochs_.front()->t_ns < w.t_ns[0] &&
         (!epochs_.front()->clocks_initialized || w.t_ns[0] - epochs_.front()->t_ns > 5 * kNsPerSec))
    epochs_.pop_front();
  problem->AddParameterBlock(&psi_, 1);
  problem->AddParameterBlock(anchor_, 3);
  Epoch* prev = nullptr;
  for (auto& ep : epochs_) {
    Epoch* e = ep.get();
    int i = 0;
    double tau = 0.0;
    if (!Bracket(w, e->t_ns, &i, &tau)) continue;
    if (!e->clocks_initialized) InitClocks(w, i, tau, prev, e);
    for (int s = 0; s < 4; ++s)
      if (e->has_clk[s]) problem->AddParameterBlock(&e->clk[s], 1);
    problem->AddParameterBlock(&e->drift, 1);
    factors_last_ += AddEpochFactors(w, e, i, tau, problem, nullptr);
    newest_in_problem_t_ = e->t_ns;
    if (prev) {
      const double dt = NsToSec(e->t_ns - prev->t_ns);
      if (dt <= opt_.max_epoch_gap_s) {
        problem->AddResidualBlock(new ClockDriftSmoothnessFactor(dt, opt_.drift_sigma), nullptr, &prev->drift,
                                  &e->drift);
        for (int s = 0; s < 4; ++s)
          if (e->has_clk[s] && prev->has_clk[s])
            problem->AddResidualBlock(new ClockBiasDriftFactor(dt, opt_.clock_sigma_m * std::sqrt(dt)), nullptr,
                                      &prev->clk[s], &e->clk[s], &prev->drift, &e->drift);
      }
    }
    prev = e;
  }
}

void GnssWindowProvider::OnSolved(const vio::WindowParameters& w, bool usable) {
  if (!initialized_ || !usable || factors_last_ == 0) return;
  last_fused_t_ = newest_in_problem_t_;
  psi_ = std::remainder(psi_, 2.0 * M_PI);
  // Residuals of the newest fused epoch.
  for (auto it = epochs_.rbegin(); it != epochs_.rend(); ++it) {
    Epoch* e = it->get();
    if (e->t_ns != newest_in_problem_t_) continue;
    int i = 0;
    double tau = 0.0;
    if (!Bracket(w, e->t_ns, &i, &tau)) break;
    residuals_.clear();
    residual_t_ = e->t_ns;
    for (const GnssMeasurement& m : e->meas) {
      if (!e->has_clk[m.clock_index]) continue;
      Residual r;
      r.sat = m.sat;
      double res = 0.0;
      PseudorangeFactor pf(m, tau, opt_.lever_arm_b, R_ecef_enu_);
      const double* xp[5] = {w.pose[i], w.pose[i + 1], &psi_, anchor_, &e->clk[m.clock_index]};
      if (pf.Evaluate(xp, &res, nullptr)) r.pr_m = res * m.pr_sigma_m;
      if (m.has_doppler) {
        DopplerFactor df(m, tau, opt_.lever_arm_b, R_ecef_enu_);
        const double* xd[7] = {w.pose[i], w.speed_bias[i], w.pose[i + 1], w.speed_bias[i + 1], &psi_, anchor_, &e->drift};
        if (df.Evaluate(xd, &res, nullptr)) r.rr_mps = res * m.rr_sigma_mps;
      }
      residuals_.push_back(r);
    }
    break;
  }
}

std::vector<double*> GnssWindowProvider::CovarianceBlocks() {
  // Anchor and psi are in every problem once initialized; they carry information once GNSS
  // factors are in the window or its prior (in an outage the prior alone: the marginal then
  // grows with the VIO's drift since the last epoch).
  if (!initialized_ || (factors_last_ == 0 && !in_prior_)) return {};
  return {anchor_, &psi_};
}

void GnssWindowProvider::OnCovariance(const vio::WindowParameters& w, const Eigen::MatrixXd& cov) {
  // cov: [δp_w (3), δθ (3), v_w (3), b_a (3), b_g (3), anchor (3), psi (1)] of the newest state.
  if (cov.rows() != 19 || cov.cols() != 19 || w.num_states < 1) return;
  // p_ecef = anchor + R_ecef_enu Rz(psi) p_w; dRz/dpsi p = Rz (e_z x p).
  const Eigen::Vector3d p_w = PoseP(w.pose[w.num_states - 1]);
  const Eigen::Matrix3d Rz = RotZ(psi_);
  Eigen::Matrix<double, 3, 19> J = Eigen::Matrix<double, 3, 19>::Zero();
  J.block<3, 3>(0, 0) = R_ecef_enu_ * Rz;
  J.block<3, 3>(0, 15) = Eigen::Matrix3d::Identity();
  J.col(18) = R_ecef_enu_ * Rz * Eigen::Vector3d(-p_w.y(), p_w.x(), 0.0);
  cov_p_ecef_ = J * cov * J.transpose();
  // v_enu = Rz(psi) v_w (the yaw term, |v| sigma_psi, is kept too).
  const double* sb = w.speed_bias[w.num_states - 1];
  Eigen::Matrix<double, 3, 19> Jv = Eigen::Matrix<double, 3, 19>::Zero();
  Jv.block<3, 3>(0, 6) = Rz;
  Jv.col(18) = Rz * Eigen::Vector3d(-sb[1], sb[0], 0.0);
  cov_v_enu_ = Jv * cov * Jv.transpose();
  cov_t_ = w.t_ns[w.num_states - 1];
}

void GnssWindowProvider::AddMarginalizationTerms(const vio::WindowParameters& w, vio::MarginalizationKind kind,
                                                 int leaving_index, vio::MarginalizationInfo* info) {
  // A non-keyframe that leaves (second newest) takes no GNSS information with it: its epochs are
  // re-bracketed by the neighbouring states at the next solve.
  if (!initialized_ || kind != vio::MarginalizationKind::kOldest || leaving_index != 0) return;
  MarkLeaving(w);
  Epoch* prev = nullptr;
  for (auto& ep : epochs_) {
    Epoch* e = ep.get();
    int i = 0;
    double tau = 0.0;
    // Not bracketed: older than the window (leaving, never in it: nothing to keep) or newer than
    // its newest state.
    if (!Bracket(w, e->t_ns, &i, &tau)) continue;
    if (!e->leaving) {
      // First epoch that stays: the clock factors from the last leaving epoch go into the prior.
      if (prev && prev->leaving && e->clocks_initialized) {
        const double dt = NsToSec(e->t_ns - prev->t_ns);
        if (dt <= opt_.max_epoch_gap_s) {
          info->AddResidualBlock(new ClockDriftSmoothnessFactor(dt, opt_.drift_sigma), nullptr,
                                 {&prev->drift, &e->drift}, {0});
          for (int s = 0; s < 4; ++s)
            if (e->has_clk[s] && prev->has_clk[s])
              info->AddResidualBlock(new ClockBiasDriftFactor(dt, opt_.clock_sigma_m * std::sqrt(dt)), nullptr,
                                     {&prev->clk[s], &e->clk[s], &prev->drift, &e->drift}, {0, 2});
        }
      }
      break;
    }
    if (!e->clocks_initialized) InitClocks(w, i, tau, prev, e);
    if (AddEpochFactors(w, e, i, tau, nullptr, info) > 0) in_prior_ = true;
    if (prev && prev->leaving) {
      const double dt = NsToSec(e->t_ns - prev->t_ns);
      if (dt <= opt_.max_epoch_gap_s) {
        info->AddResidualBlock(new ClockDriftSmoothnessFactor(dt, opt_.drift_sigma), nullptr,
                               {&prev->drift, &e->drift}, {0, 1});
        for (int s = 0; s < 4; ++s)
          if (e->has_clk[s] && prev->has_clk[s])
            info->AddResidualBlock(new ClockBiasDriftFactor(dt, opt_.clock_sigma_m * std::sqrt(dt)), nullptr,
                                   {&prev->clk[s], &e->clk[s], &prev->drift, &e->drift}, {0, 1, 2, 3});
      }
    }
    prev = e;
  }
}

void GnssWindowProvider::MarkLeaving(const vio::WindowParameters& w) {
  for (auto& ep : epochs_) {
    int i = 0;
    double tau = 0.0;
    if (!Bracket(w, ep->t_ns, &i, &tau)) {
      if (ep->t_ns < w.t_ns[0]) ep->leaving = true;
      continue;
    }
    if (i != 0) break;
    ep->leaving = true;
  }
}

void GnssWindowProvider::AppendMarginalizedBlocks(const vio::WindowParameters& w, vio::MarginalizationKind kind,
                                                  int leaving_index, std::vector<const double*>* blocks) {
  if (!initialized_ || kind != vio::MarginalizationKind::kOldest || leaving_index != 0) return;
  // Asked before AddMarginalizationTerms too: a leaving epoch's clock that only the old prior
  // references (a system chained through an epoch without its satellites) must be dropped there,
  // or the new prior keeps it and points at freed memory once the epoch is erased.
  MarkLeaving(w);
  for (auto& ep : epochs_) {
    if (!ep->leaving) continue;
    for (int s = 0; s < 4; ++s) blocks->push_back(&ep->clk[s]);
    blocks->push_back(&ep->drift);
  }
}

bool GnssWindowProvider::PredictClocks(TimeNs t, double max_age_s, double clk[4], bool has[4]) const {
  if (!initialized_ || last_fused_t_ == 0) return false;
  for (auto it = epochs_.rbegin(); it != epochs_.rend(); ++it) {
    const Epoch& e = **it;
    if (e.t_ns > last_fused_t_ || !e.clocks_initialized) continue;
    const double dt = NsToSec(t - e.t_ns);
    if (dt < 0.0 || dt > max_age_s) return false;
    for (int s = 0; s < 4; ++s) {
      has[s] = e.has_clk[s];
      clk[s] = e.clk[s] + e.drift * dt;
    }
    return true;
  }
  return false;
}

void GnssWindowProvider::AppendLiveBlocks(std::vector<const double*>* blocks) const {
  blocks->push_back(&psi_);  // members: alive as long as the provider
  blocks->push_back(anchor_);
  for (const auto& ep : epochs_) {
    for (int s = 0; s < 4; ++s) blocks->push_back(&ep->clk[s]);
    blocks->push_back(&ep->drift);
  }
}

void GnssWindowProvider::OnWindowSlid(vio::MarginalizationKind kind, int /*leaving_index*/) {
  if (kind != vio::MarginalizationKind::kOldest) return;
  while (!epochs_.empty() && epochs_.front()->leaving) epochs_.pop_front();
}

}  // namespace skygvins::fusion
