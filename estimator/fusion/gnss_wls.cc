#include "estimator/fusion/gnss_wls.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Dense>

namespace skygvins::fusion {

bool SolvePositionWls(const std::vector<WlsObs>& obs, const Eigen::Vector3d& init, WlsFix* fix, double max_gdop) {
  *fix = WlsFix{};
  int col[4] = {-1, -1, -1, -1};
  int nclk = 0;
  for (const WlsObs& o : obs)
    if (col[o.clock_index] < 0) col[o.clock_index] = 3 + nclk++;
  const int nx = 3 + nclk;
  const int n = static_cast<int>(obs.size());
  if (n < nx) {
    std::ostringstream os;
    os << n << " satellites for " << nx << " unknowns";
    fix->why = os.str();
    return false;
  }
  Eigen::VectorXd x = Eigen::VectorXd::Zero(nx);
  x.head<3>() = init;
  Eigen::MatrixXd H(n, nx);
  Eigen::VectorXd r(n), w(n);
  for (int it = 0; it < 20; ++it) {
    H.setZero();
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d d = obs[i].sat_p_ecef - x.head<3>();
      const double rho = d.norm();
      r(i) = obs[i].pseudorange_m - (rho + x(col[obs[i].clock_index]));
      H.block<1, 3>(i, 0) = -d.transpose() / rho;
      H(i, col[obs[i].clock_index]) = 1.0;
      w(i) = 1.0 / (obs[i].sigma_m * obs[i].sigma_m);
    }
    const Eigen::MatrixXd HtW = H.transpose() * w.asDiagonal();
    const Eigen::MatrixXd N = HtW * H;
    Eigen::LDLT<Eigen::MatrixXd> ldlt(N);
    if (ldlt.info() != Eigen::Success) {
      fix->why = "singular geometry";
      return false;
    }
    const Eigen::VectorXd dx = ldlt.solve(HtW * r);
    if (!dx.allFinite()) {
      fix->why = "non-finite update";
      return false;
    }
    x += dx;
    if (dx.head<3>().norm() < 1e-4) break;
  }
  // Final residuals and statistics at the solution.
  double chi2 = 0.0;
  fix->residuals_m.resize(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = obs[i].sat_p_ecef - x.head<3>();
    const double rho = d.norm();
    fix->residuals_m[i] = obs[i].pseudorange_m - (rho + x(col[obs[i].clock_index]));
    H.block<1, 3>(i, 0) = -d.transpose() / rho;
    chi2 += fix->residuals_m[i] * fix->residuals_m[i] * w(i);
  }
  const Eigen::MatrixXd Q = (H.transpose() * H).inverse();
  fix->gdop = std::sqrt(std::max(0.0, Q.trace()));
  const Eigen::MatrixXd C = (H.transpose() * w.asDiagonal() * H).inverse();
  fix->cov_p = C.topLeftCorner<3, 3>();
  fix->p_ecef = x.head<3>();
  for (int k = 0; k < 4; ++k) {
    fix->clock_present[k] = col[k] >= 0;
    fix->clock_m[k] = col[k] >= 0 ? x(col[k]) : 0.0;
  }
  fix->chi2 = chi2;
  fix->dof = n - nx;
  if (!fix->p_ecef.allFinite() || fix->p_ecef.norm() < 6.0e6 || fix->p_ecef.norm() > 7.0e6) {
    fix->why = "solution not near the Earth surface";
    return false;
  }
  if (!(fix->gdop <= max_gdop)) {
    std::ostringstream os;
    os << "GDOP " << fix->gdop << " > " << max_gdop;
    fix->why = os.str();
    return false;
  }
  fix->ok = true;
  return true;
}

double ChiSquareUpper(double alpha, int dof) {
  // Normal upper quantile z(alpha) by Abramowitz & Stegun 26.2.23, then Wilson-Hilferty (1931):
  // chi2 ~ k (1 - 2/(9k) + z sqrt(2/(9k)))^3.
  const double p = std::clamp(alpha, 1e-12, 0.5);
  const double t = std::sqrt(-2.0 * std::log(p));
  const double z = t - (2.515517 + 0.802853 * t + 0.010328 * t * t) / (1.0 + 1.432788 * t + 0.189269 * t * t +
                                                                        0.001308 * t * t * t);
  const double k = std::max(1, dof);
  const double a = 2.0 / (9.0 * k);
  const double c = 1.0 - a + z * std::sqrt(a);
  return k * c * c * c;
}

namespace {
std::vector<WlsObs> ToObs(const std::vector<GnssMeasurement>& meas, const std::vector<bool>& keep) {
  std::vector<WlsObs> obs;
  for (size_t i = 0; i < meas.size(); ++i)
    if (keep[i]) obs.push_back({meas[i].sat_p_ecef, meas[i].pseudorange_m, meas[i].pr_sigma_m, meas[i].clock_index});
  return obs;
}
bool Passes(const WlsFix& f, double alpha) { return f.dof <= 0 || f.chi2 <= ChiSquareUpper(alpha, f.dof); }
}  // namespace

FdeResult SolveWithFde(const std::vector<GnssMeasurement>& meas, const Eigen::Vector3d& init, const GnssOptions& g,
                       int max_exclusions) {
  FdeResult res;
  std::vector<bool> keep(meas.size(), true);
  if (static_cast<int>(meas.size()) < g.min_satellites) {
    std::ostringstream os;
    os << meas.size() << " usable satellites < " << g.min_satellites;
    res.why = os.str();
    return res;
  }
  if (!SolvePositionWls(ToObs(meas, keep), init, &res.fix, g.max_gdop)) {
    res.why = res.fix.why;
    return res;
  }
  if (!g.fault_exclusion.value_or(true)) return res;  // resolved per mode by the estimator
  int remaining = static_cast<int>(meas.size());
  for (int round = 0; round < max_exclusions && !Passes(res.fix, g.chi2_alpha); ++round) {
    if (remaining < 6) {
      res.fault_unresolved = true;
      break;
    }
    double best = 1e300;
    size_t best_i = meas.size();
    WlsFix best_fix;
    for (size_t i = 0; i < meas.size(); ++i) {
      if (!keep[i]) continue;
      keep[i] = false;
      WlsFix f;
      if (SolvePositionWls(ToObs(meas, keep), res.fix.p_ecef, &f, g.max_gdop) && f.dof > 0) {
        const double score = f.chi2 / f.dof;
        if (score < best) {
          best = score;
          best_i = i;
          best_fix = f;
        }
      }
      keep[i] = true;
    }
    if (best_i == meas.size()) {
      res.fault_unresolved = true;
      break;
    }
    keep[best_i] = false;
    res.excluded.push_back(best_i);
    res.fix = best_fix;
    --remaining;
  }
  if (!res.fault_unresolved && !Passes(res.fix, g.chi2_alpha)) res.fault_unresolved = true;
  return res;
}

bool SolveVelocityWls(const std::vector<GnssMeasurement>& meas, const Eigen::Vector3d& p_ecef, WlsVelocity* out) {
  std::vector<const GnssMeasurement*> d;
  for (const GnssMeasurement& m : meas)
    if (m.has_doppler) d.push_back(&m);
  if (d.size() < 5) return false;
  const int n = static_cast<int>(d.size());
  Eigen::MatrixXd H(n, 4);
  Eigen::VectorXd y(n), w(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d e = (d[i]->sat_p_ecef - p_ecef).normalized();
    // range rate = e.(v_sat - v) + drift  ->  y = rr - e.v_sat = -e.v + drift
    H.block<1, 3>(i, 0) = -e.transpose();
    H(i, 3) = 1.0;
    y(i) = d[i]->range_rate_mps - e.dot(d[i]->sat_v_ecef);
    w(i) = 1.0 / (d[i]->rr_sigma_mps * d[i]->rr_sigma_mps);
  }
  const Eigen::MatrixXd N = H.transpose() * w.asDiagonal() * H;
  Eigen::LDLT<Eigen::MatrixXd> ldlt(N);
  if (ldlt.info() != Eigen::Success) return false;
  const Eigen::Vector4d x = ldlt.solve(H.transpose() * w.asDiagonal() * y);
  if (!x.allFinite()) return false;
  out->v_ecef = x.head<3>();
  out->drift_mps = x(3);
  out->cov_v = N.inverse().topLeftCorner<3, 3>();
  return true;
}

}  // namespace skygvins::fusion
