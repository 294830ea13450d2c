#include "estimator/fusion/global_aligner.h"

#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <sstream>

#include <ceres/ceres.h>

#include "estimator/common/constants.h"
#include "estimator/common/geodesy.h"
#include "estimator/fusion/gnss_factors.h"

namespace skygvins::fusion {
namespace {

Eigen::Matrix3d RotZ(double psi) { return Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

// Weak Gaussian prior on a block: r = (x - x0) / sigma.
struct PriorCost {
  PriorCost(const double* x0, int n, double sigma) : x0_(x0, x0 + n), inv_(1.0 / sigma) {}
  template <typename T>
  bool operator()(const T* x, T* r) const {
    for (size_t i = 0; i < x0_.size(); ++i) r[i] = (x[i] - T(x0_[i])) * T(inv_);
    return true;
  }
  std::vector<double> x0_;
  double inv_;
};

}  // namespace

GlobalAligner::GlobalAligner(const EstimatorOptions& options, const AlignerOptions& aopt)
    : opt_(ResolveModeDefaults(options)), a_(aopt) {}

ceres::LossFunction* GlobalAligner::NewLoss() const {
  return opt_.gnss.robust_loss.value_or(false) ? new ceres::HuberLoss(a_.huber_whitened) : nullptr;
}

void GlobalAligner::Reset(const std::string& why) {
  epochs_.clear();
  aligned_ = false;
  wait_reason_ = "re-initializing: " + why;
  cov_ = Eigen::Matrix4d::Identity() * 1e6;
  residuals_.clear();
}

Eigen::Vector3d GlobalAligner::ToEcef(const Eigen::Vector3d& p_w) const {
  return anchor_ + R_ecef_enu_ * RotZ(psi_) * p_w;
}

Eigen::Matrix3d GlobalAligner::R_enu_w() const { return RotZ(psi_); }

void GlobalAligner::AddEpoch(const GnssEpochResult& r, const LocalState& local) {
  if (!epochs_.empty() && NsToSec(r.t_ns - epochs_.back().t_ns) < a_.epoch_spacing_s) {
    // Decimated out; still counts as "GNSS present" for the caller.
    return;
  }
  if (!r.has_fix || r.meas.size() < static_cast<size_t>(opt_.gnss.min_satellites)) {
    std::ostringstream os;
    os << "latest GNSS epoch unusable (" << (r.has_fix ? "too few satellites" : r.why_no_fix) << ")";
    if (!aligned_) wait_reason_ = os.str();
    return;
  }
  Epoch e;
  e.t_ns = r.t_ns;
  e.meas = r.meas;
  e.local = local;
  e.spp_ecef = r.p_ecef;
  e.has_spp_velocity = r.has_velocity;
  e.spp_v_ecef = r.v_ecef;
  for (int i = 0; i < 4; ++i) e.clock_m[i] = r.clock_bias_m[i];
  e.drift_mps = r.clock_drift_mps;
  epochs_.push_back(std::move(e));
  while (!epochs_.empty() && NsToSec(r.t_ns - epochs_.front().t_ns) > a_.window_s) epochs_.pop_front();
  if (!aligned_) {
    TryInitialize();
    return;
  }
  if (NsToSec(r.t_ns - last_solve_t_) >= a_.solve_every_s) Solve(false);
}

bool GlobalAligner::TryInitialize() {
  const int n = static_cast<int>(epochs_.size());
  const double span = n > 1 ? NsToSec(epochs_.back().t_ns - epochs_.front().t_ns) : 0.0;
  std::ostringstream os;
  if (n < a_.init_min_epochs || span < a_.init_min_span_s) {
    os << "GNSS-VI alignment waits for epochs: " << n << "/" << a_.init_min_epochs << " usable epochs over " << span
       << "/" << a_.init_min_span_s << " s";
    wait_reason_ = os.str();
    return false;
  }
  double speed = 0.0;
  for (const Epoch& e : epochs_) speed += e.local.v_w.head<2>().norm();
  speed /= n;
  if (speed < a_.init_min_speed_mps) {
    os << "GNSS-VI alignment waits for motion: mean horizontal speed " << speed << " < " << a_.init_min_speed_mps
       << " m/s (yaw unobservable)";
    wait_reason_ = os.str();
    return false;
  }
  // Step 1: coarse anchor frame from the WLS fixes (reference for R_ecef_enu).
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Epoch& e : epochs_) mean += e.spp_ecef;
  mean /= n;
  const Lla ref = EcefToLla(mean);
  R_ecef_enu_ = RotEnuFromEcef(ref.lat_rad, ref.lon_rad).transpose();
  // Step 2 (closed-form start): yaw from the horizontal Doppler velocities against VIO's.
  double s = 0.0, c = 0.0;
  for (const Epoch& e : epochs_) {
    if (!e.has_spp_velocity) continue;
    const Eigen::Vector3d v_enu = R_ecef_enu_.transpose() * e.spp_v_ecef;
    const Eigen::Vector2d a = e.local.v_w.head<2>(), b = v_enu.head<2>();
    s += a.x() * b.y() - a.y() * b.x();
    c += a.dot(b);
  }
  if (std::hypot(s, c) < 1e-6) {
    wait_reason_ = "GNSS-VI alignment waits: no Doppler velocity to calibrate the yaw offset";
    return false;
  }
  psi_ = std::atan2(s, c);
  // Step 3 (start): anchor so that the local trajectory matches the fixes on average.
  Eigen::Vector3d anc = Eigen::Vector3d::Zero();
  for (const Epoch& e : epochs_) anc += e.spp_ecef - R_ecef_enu_ * RotZ(psi_) * e.local.p_w;
  anchor_ = anc / n;
  // Steps 2 and 3 refined jointly in the factor graph: Doppler for yaw/drift, pseudorange with
  // clock factors for anchor and clocks.
  if (!Solve(true)) {
    wait_reason_ = "GNSS-VI alignment: refinement did not converge, retrying with the next epochs";
    return false;
  }
  aligned_ = true;
  wait_reason_.clear();
  return true;
}

bool GlobalAligner::Solve(bool init) {
  const auto t0 = std::chrono::steady_clock::now();
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  double psi = psi_;
  double anchor[3] = {anchor_.x(), anchor_.y(), anchor_.z()};
  problem.AddParameterBlock(&psi, 1);
  problem.AddParameterBlock(anchor, 3);
  const size_t n = epochs_.size();
  std::vector<std::array<double, 4>> clk(n);
  std::vector<double> drift(n);
  // Each epoch's local state enters as both bracketing states (tau = 0): Ceres needs distinct
  // blocks, so a constant copy serves as the second one.
  std::vector<std::array<double, 7>> pose(n), pose2(n);
  std::vector<std::array<double, 9>> sb(n), sb2(n);
  const Eigen::Vector3d lever = opt_.p_b_antenna;
  for (size_t k = 0; k < n; ++k) {
    const Epoch& e = epochs_[k];
    for (int i = 0; i < 4; ++i) clk[k][i] = e.clock_m[i];
    drift[k] = e.drift_mps;
    const Eigen::Quaterniond q = e.local.q_w_b.normalized();
    pose[k] = {e.local.p_w.x(), e.local.p_w.y(), e.local.p_w.z(), q.x(), q.y(), q.z(), q.w()};
    sb[k] = {e.local.v_w.x(), e.local.v_w.y(), e.local.v_w.z(), 0, 0, 0, 0, 0, 0};
    pose2[k] = pose[k];
    sb2[k] = sb[k];
    for (double* b : {pose[k].data(), pose2[k].data()}) {
      problem.AddParameterBlock(b, 7);
      problem.SetParameterBlockConstant(b);
    }
    for (double* b : {sb[k].data(), sb2[k].data()}) {
      problem.AddParameterBlock(b, 9);
      problem.SetParameterBlockConstant(b);
    }
    problem.AddParameterBlock(&drift[k], 1);
    bool used_clock[4] = {false, false, false, false};
    for (const GnssMeasurement& m : e.meas) {
      used_clock[m.clock_index] = true;
      problem.AddResidualBlock(new PseudorangeFactor(m, 0.0, lever, R_ecef_enu_), NewLoss(), pose[k].data(),
                               pose2[k].data(), &psi, anchor, &clk[k][m.clock_index]);
      if (m.has_doppler)
        problem.AddResidualBlock(new DopplerFactor(m, 0.0, lever, R_ecef_enu_), NewLoss(), pose[k].data(),
                                 sb[k].data(), pose2[k].data(), sb2[k].data(), &psi, anchor, &drift[k]);
    }
    if (k > 0) {
      const double dt = NsToSec(e.t_ns - epochs_[k - 1].t_ns);
      problem.AddResidualBlock(new ClockDriftSmoothnessFactor(dt, a_.drift_sigma), nullptr, &drift[k - 1], &drift[k]);
      for (int i = 0; i < 4; ++i)
        if (used_clock[i] && problem.HasParameterBlock(&clk[k - 1][i]))
          problem.AddResidualBlock(new ClockBiasDriftFactor(dt, a_.clock_sigma_m), nullptr, &clk[k - 1][i], &clk[k][i],
                                   &drift[k - 1], &drift[k]);
    }
  }
  if (!init) {
    // The previous alignment as a weak prior, loosened by the time without GNSS updates (VIO
    // drifts while GNSS is absent, so the window must be free to re-anchor when it returns).
    const double gap_s = std::max(0.0, NsToSec(epochs_.back().t_ns - last_update_t_) - a_.solve_every_s);
    const double s_anchor = a_.prior_anchor_sigma_m + 0.2 * gap_s;
    const double s_psi = a_.prior_psi_sigma_rad + 0.005 * gap_s;
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<PriorCost, 3, 3>(new PriorCost(anchor_.data(), 3, s_anchor)), nullptr, anchor);
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PriorCost, 1, 1>(new PriorCost(&psi_, 1, s_psi)), nullptr,
                             &psi);
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.max_num_iterations = init ? 30 : 8;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  last_solve_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const bool usable = summary.IsSolutionUsable() && std::isfinite(psi) && std::isfinite(anchor[0]) &&
                      std::isfinite(anchor[1]) && std::isfinite(anchor[2]);
  if (!usable) return false;
  // Sanity: the anchor must not move by more than a city block per solve after init.
  const Eigen::Vector3d new_anchor(anchor[0], anchor[1], anchor[2]);
  if (!init && (new_anchor - anchor_).norm() > 50.0 + 0.5 * NsToSec(epochs_.back().t_ns - last_update_t_)) return false;
  psi_ = std::remainder(psi, 2.0 * kPi);
  anchor_ = new_anchor;
  last_solve_t_ = epochs_.back().t_ns;
  last_update_t_ = epochs_.back().t_ns;
  ++num_solves_;
  // Covariance of anchor + psi.
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.null_space_rank = -1;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> blocks = {
      {anchor, anchor}, {&psi, &psi}, {anchor, &psi}};
  if (cov.Compute(blocks, &problem)) {
    double ca[9], cp = 0.0, cap[3];
    cov.GetCovarianceBlock(anchor, anchor, ca);
    cov.GetCovarianceBlock(&psi, &psi, &cp);
    cov.GetCovarianceBlock(anchor, &psi, cap);
    cov_.setZero();
    cov_.topLeftCorner<3, 3>() = Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(ca);
    cov_(3, 3) = cp;
    cov_.block<3, 1>(0, 3) = Eigen::Map<Eigen::Vector3d>(cap);
    cov_.block<1, 3>(3, 0) = Eigen::Map<Eigen::Vector3d>(cap).transpose();
  }
  // Residuals of the newest epoch.
  residuals_.clear();
  const Epoch& last = epochs_.back();
  const Eigen::Vector3d p_e = ToEcef(last.local.p_w + last.local.q_w_b * lever);
  const Eigen::Vector3d v_e = R_ecef_enu_ * RotZ(psi_) * last.local.v_w;
  for (const GnssMeasurement& m : last.meas) {
    Residual r;
    r.sat = m.sat;
    r.pr_m = m.pseudorange_m - ((m.sat_p_ecef - p_e).norm() + clk[n - 1][m.clock_index]);
    const Eigen::Vector3d u = (m.sat_p_ecef - p_e).normalized();
    r.rr_mps = m.has_doppler ? m.range_rate_mps - (u.dot(m.sat_v_ecef - v_e) + drift[n - 1]) : 0.0;
    residuals_.push_back(r);
  }
  return true;
}

}  // namespace skygvins::fusion
