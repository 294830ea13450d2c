#include "estimator/gnss/spp.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "estimator/common/clock_system.h"
#include "estimator/common/constants.h"
#include "estimator/common/geodesy.h"
#include "estimator/gnss/atmosphere.h"

namespace skygvins::gnss {

const char* SatReasonName(SatReason r) {
  switch (r) {
    case SatReason::kUsed: return "USED";
    case SatReason::kSystemDisabled: return "SYSTEM_DISABLED";
    case SatReason::kNoPseudorange: return "NO_PSEUDORANGE";
    case SatReason::kNonFinite: return "NON_FINITE";
    case SatReason::kOutOfRange: return "OUT_OF_RANGE";
    case SatReason::kNoEphemeris: return "NO_EPHEMERIS";
    case SatReason::kStaleEphemeris: return "STALE_EPHEMERIS";
    case SatReason::kUnhealthy: return "UNHEALTHY";
    case SatReason::kLowElevation: return "LOW_ELEVATION";
    case SatReason::kLowCn0: return "LOW_CN0";
    case SatReason::kFdeExcluded: return "FDE_EXCLUDED";
  }
  return "?";
}

const char* SppStatusName(SppStatus s) {
  switch (s) {
    case SppStatus::kOk: return "OK";
    case SppStatus::kTooFewSatellites: return "TOO_FEW_SATELLITES";
    case SppStatus::kNotConverged: return "NOT_CONVERGED";
    case SppStatus::kGdopTooHigh: return "GDOP_TOO_HIGH";
    case SppStatus::kChiSquareFailed: return "CHI_SQUARE_FAILED";
    case SppStatus::kInvalidOptions: return "INVALID_OPTIONS";
  }
  return "?";
}

const char* IonoSourceName(IonoSource s) {
  switch (s) {
    case IonoSource::kOff: return "OFF";
    case IonoSource::kGpsBroadcast: return "GPS_BROADCAST";
    case IonoSource::kBeidouBroadcast: return "BEIDOU_BROADCAST";
    case IonoSource::kDefault: return "DEFAULT";
  }
  return "?";
}

bool SppOptions::Validate(std::string* error) const {
  auto fail = [&](const char* key, const char* what) {
    if (error) *error = std::string(key) + ": " + what;
    return false;
  };
  if (!(elevation_mask_deg >= 0.0 && elevation_mask_deg < 90.0)) return fail("elevation_mask_deg", "must be in [0, 90)");
  if (!(max_gdop > 0.0)) return fail("max_gdop", "must be > 0");
  if (!(chi2_alpha > 0.0 && chi2_alpha < 0.5)) return fail("chi2_alpha", "must be in (0, 0.5)");
  if (fde_min_satellites < 5) return fail("fde_min_satellites", "must be >= 5");
  if (max_exclusions < 0) return fail("max_exclusions", "must be >= 0");
  if (max_iterations < 1 || max_iterations > 100) return fail("max_iterations", "must be in [1, 100]");
  if (!(min_cn0_dbhz >= 0.0 && min_cn0_dbhz < 70.0)) return fail("min_cn0_dbhz", "must be in [0, 70)");
  if (!use_gps && !use_glonass && !use_galileo && !use_beidou) return fail("systems", "no system selected");
  return true;
}

int SppSolution::CountReason(SatReason r) const {
  int n = 0;
  for (const SatSolution& s : sats) n += s.reason == r;
  return n;
}

namespace {
// Regularised lower incomplete gamma P(a, x) by its power series (Abramowitz & Stegun 6.5.29);
// converges for every x, in at most a few hundred terms for the arguments used here.
double LowerGammaP(double a, double x) {
  if (x <= 0.0) return 0.0;
  double term = 1.0 / a, sum = term;
  for (int n = 1; n < 2000; ++n) {
    term *= x / (a + n);
    sum += term;
    if (term < sum * 1e-15) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * sum;
}
}  // namespace

double ChiSquareQuantile(int dof, double alpha) {
  if (dof <= 0 || !(alpha > 0.0 && alpha < 1.0)) return kNaN;
  // Solve 1 - P(dof/2, x/2) = alpha by bisection (the CDF is monotone).
  double lo = 0.0, hi = 10.0 * dof + 100.0;
  for (int i = 0; i < 100 && hi - lo > 1e-9 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (1.0 - LowerGammaP(0.5 * dof, 0.5 * mid) > alpha) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

namespace {
// IS-GPS-200 20.3.3.3.1.3 URA nominal upper bounds (m) for indices 0..14.
constexpr double kUra[] = {2.4, 3.4, 4.85, 6.85, 9.65, 13.65, 24.0, 48.0, 96.0, 192.0, 384.0, 768.0, 1536.0, 3072.0, 6144.0};
}  // namespace

double UraValueM(int index) {
  if (index < 0) return kUra[0];
  if (index >= 15) return 6144.0;
  return kUra[index];
}

int UraIndex(double accuracy_m) {
  for (int i = 0; i < 15; ++i)
    if (accuracy_m <= kUra[i]) return i;
  return 15;
}

namespace {

constexpr double kMinRange = 1.0e7, kMaxRange = 6.0e7;

// L1-band code priorities per system (ALGORITHMS.md: one L1-band signal per system).
constexpr const char* kCodePriority[4] = {"1C1W1P1X1S1L", "1C1P", "1C1X1B", "2I2Q2X1I1Q"};

struct Cand {
  int sat_index = 0;  // into SppSolution::sats
  int sys = 0;
  double pr = 0.0;
  double dts_s = 0.0;  // satellite clock for this signal (relativity included, group delay removed)
  double freq_hz = 0.0;
  double doppler_hz = kNaN;
  double code_std_m = kNaN;
  double cn0 = kNaN;
  SatState st;
  bool active = true;  // not excluded by FDE
};

struct Work {
  double az = kNaN, el = kNaN, iono = 0.0, tropo = 0.0, var = 0.0, res = kNaN;
  bool used = false, low_el = false;
};

struct Estimate {
  SppStatus status = SppStatus::kTooFewSatellites;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  std::array<double, 4> clk{0, 0, 0, 0};
  std::array<bool, 4> has_clk{false, false, false, false};
  std::vector<Work> w;
  int n_used = 0, iterations = 0;
  double chi2 = kNaN, chi2_thr = kNaN, rms = kNaN, gdop = kNaN, pdop = kNaN, hdop = kNaN, vdop = kNaN;
};

double Variance(const SppOptions& o, const Cand& c, const Work& w) {
  const double se = std::max(std::sin(w.el), 0.05);
  double model = 0.0;
  if (o.iono) model += (0.5 * w.iono) * (0.5 * w.iono);  // RTKLIB ERR_BRDCI
  if (o.tropo) model += (0.3 / (se + 0.1)) * (0.3 / (se + 0.1));  // RTKLIB ERR_SAAS
  // GPS/BeiDou broadcast a URA index (RINEX gives its nominal value): quantise to the IS-GPS-200 table.
  // Galileo broadcasts SISA with its own finer table: use the value as given. GLONASS: 5 m (no URA).
  const double ura = c.sys == 1 ? 5.0 : (c.sys == 2 && c.st.ura_m > 0 ? c.st.ura_m : UraValueM(UraIndex(c.st.ura_m)));
  switch (o.weight) {
    case WeightModel::kRtklib: {
      const double efact = c.sys == 1 ? 1.5 : 1.0;
      return efact * efact * (0.09 + 0.09 / se) + ura * ura + model + 0.09;  // + ERR_CBIAS^2
    }
    case WeightModel::kElevationCn0: {
      double v = 0.25 / (se * se);
      if (std::isfinite(c.cn0) && c.cn0 > 0) v *= std::max(1.0, std::pow(10.0, (45.0 - c.cn0) / 10.0));
      return v + ura * ura + model;
    }
    case WeightModel::kPaperEq5: {
      const double n_si = (c.sys == 1 ? UraIndex(5.0) : UraIndex(c.st.ura_m)) + 1.0;
      const double n_p = std::isfinite(c.code_std_m) && c.code_std_m > 0 ? c.code_std_m / 0.16 : 1.0;
      return n_si * n_p / (se * se) + model;
    }
  }
  return 1.0;
}

// Broadcast ionosphere in use: the GPS Klobuchar coefficients with the GPS formula, or, when only
// BeiDou's are broadcast, those with BeiDou's own formula (they are fitted for it).
struct IonoModel {
  KlobucharParams params;
  bool beidou_formula = false;
  // Delay (m) on GPS L1.
  double DelayL1(const GnssTime& t, const Lla& lla, const AzEl& ae) const {
    if (!beidou_formula) return KlobucharDelayL1(params, t, lla, ae);
    constexpr double kRatio = 1561.098e6 / 1575.42e6;  // f_B1I / f_L1: delay scales with 1/f^2
    return BeidouKlobucharDelayB1I(params, t, lla, ae) * kRatio * kRatio;
  }
};

Estimate Solve(const std::vector<Cand>& cands, const SppOptions& o, const IonoModel& klob,
               const GnssTime& t, const Eigen::Vector3d& p0) {
  Estimate e;
  e.p = p0;
  e.w.assign(cands.size(), Work{});
  const double mask = o.elevation_mask_deg * kDegToRad;
  const int max_rows = static_cast<int>(cands.size());
  Eigen::MatrixXd H(max_rows, 7);
  Eigen::VectorXd v(max_rows), wt(max_rows);
  std::vector<int> row_cand(max_rows);
  bool converged = false;
  int ncol = 0;
  std::array<int, 4> col{-1, -1, -1, -1};
  int nrow = 0;
  for (int it = 0; it < o.max_iterations; ++it) {
    e.iterations = it + 1;
    const bool have_pos = e.p.norm() > 1e6;
    Lla lla;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    if (have_pos) {
      lla = EcefToLla(e.p);
      R = RotEnuFromEcef(lla.lat_rad, lla.lon_rad);
    }
    // Columns: position, then one clock per system present among candidates that pass the mask.
    nrow = 0;
    col = {-1, -1, -1, -1};
    ncol = 3;
    for (size_t i = 0; i < cands.size(); ++i) {
      const Cand& c = cands[i];
      Work& w = e.w[i];
      w.used = false;
      w.low_el = false;
      const Eigen::Vector3d d = c.st.p_ecef - e.p;
      const double rg = d.norm();
      const Eigen::Vector3d u = d / rg;
      // Geometric range with the Sagnac (Earth rotation) correction.
      const double r = rg + kOmegaEarth * (c.st.p_ecef.x() * e.p.y() - c.st.p_ecef.y() * e.p.x()) / kSpeedOfLight;
      w.iono = w.tropo = 0.0;
      if (have_pos) {
        const Eigen::Vector3d enu = R * u;
        w.el = std::asin(std::clamp(enu.z(), -1.0, 1.0));
        w.az = std::atan2(enu.x(), enu.y());
        if (w.az < 0) w.az += 2.0 * kPi;
        if (c.active && w.el < mask) {
          w.low_el = true;
          continue;
        }
        if (o.iono) {
          const double f1 = 1575.42e6;
          w.iono = klob.DelayL1(t, lla, AzEl{w.az, w.el}) * (f1 / c.freq_hz) * (f1 / c.freq_hz);
        }
        if (o.tropo) w.tropo = TroposphereDelay(lla, w.el, t, o.tropo_mapping);
      } else {
        w.el = kPi / 2;
        w.az = 0.0;
      }
      // Excluded satellites keep their model terms and residual (against the current estimate) for reporting.
      w.res = c.pr - (r + e.clk[c.sys] - kSpeedOfLight * c.dts_s + w.iono + w.tropo);
      if (!c.active) continue;
      if (col[c.sys] < 0) col[c.sys] = ncol++;
      w.var = Variance(o, c, w);
      w.used = true;
      H.row(nrow).setZero();
      H(nrow, 0) = -u.x();
      H(nrow, 1) = -u.y();
      H(nrow, 2) = -u.z();
      H(nrow, col[c.sys]) = 1.0;
      v(nrow) = w.res;
      wt(nrow) = 1.0 / w.var;
      row_cand[nrow] = static_cast<int>(i);
      ++nrow;
    }
    e.n_used = nrow;
    if (nrow < ncol) {
      e.status = SppStatus::kTooFewSatellites;
      return e;
    }
    const Eigen::MatrixXd Hc = H.topLeftCorner(nrow, ncol);
    const Eigen::MatrixXd A = Hc.transpose() * wt.head(nrow).asDiagonal() * Hc;
    const Eigen::VectorXd b = Hc.transpose() * (wt.head(nrow).asDiagonal() * v.head(nrow));
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) {
      e.status = SppStatus::kTooFewSatellites;
      return e;
    }
    const Eigen::VectorXd dx = ldlt.solve(b);
    if (!dx.allFinite()) {
      e.status = SppStatus::kNotConverged;
      return e;
    }
    e.p += dx.head<3>();
    for (int s = 0; s < 4; ++s) {
      e.has_clk[s] = col[s] >= 0;
      if (col[s] >= 0) e.clk[s] += dx(col[s]);
    }
    if (dx.norm() < 1e-4) {
      converged = true;
      break;
    }
  }
  if (!converged) {
    e.status = SppStatus::kNotConverged;
    return e;
  }
  // Residual test on the last linearisation (dx < 0.1 mm, so residuals are post-fit).
  double chi2 = 0.0, ss = 0.0;
  for (int k = 0; k < nrow; ++k) {
    chi2 += v(k) * v(k) * wt(k);
    ss += v(k) * v(k);
  }
  e.chi2 = chi2;
  e.rms = std::sqrt(ss / nrow);
  const int dof = nrow - ncol;
  e.chi2_thr = dof > 0 ? ChiSquareQuantile(dof, o.chi2_alpha) : kNaN;
  // DOPs from the ENU line-of-sight with one clock (the usual definition).
  Eigen::MatrixXd G(nrow, 4);
  for (int k = 0; k < nrow; ++k) {
    const Work& w = e.w[row_cand[k]];
    G.row(k) << std::cos(w.el) * std::sin(w.az), std::cos(w.el) * std::cos(w.az), std::sin(w.el), 1.0;
  }
  const Eigen::Matrix4d Q = (G.transpose() * G).inverse();
  e.gdop = std::sqrt(Q.trace());
  e.pdop = std::sqrt(Q(0, 0) + Q(1, 1) + Q(2, 2));
  e.hdop = std::sqrt(Q(0, 0) + Q(1, 1));
  e.vdop = std::sqrt(Q(2, 2));
  if (dof > 0 && chi2 > e.chi2_thr) e.status = SppStatus::kChiSquareFailed;
  else if (!(e.gdop <= o.max_gdop)) e.status = SppStatus::kGdopTooHigh;
  else e.status = SppStatus::kOk;
  return e;
}

void Velocity(std::vector<Cand>& cands, const Estimate& e, SppSolution* sol) {
  // Doppler range-rate model (cf. RTKLIB estvel): -lambda D = u.(v_s - v_r) + Sagnac rate + c ddt - c ddts.
  std::vector<int> idx;
  for (size_t i = 0; i < cands.size(); ++i)
    if (e.w[i].used && std::isfinite(cands[i].doppler_hz) && cands[i].freq_hz > 0) idx.push_back(static_cast<int>(i));
  const int n = static_cast<int>(idx.size());
  if (n < 4) return;
  Eigen::Vector4d x = Eigen::Vector4d::Zero();
  Eigen::MatrixXd H(n, 4);
  Eigen::VectorXd v(n), w(n);
  for (int it = 0; it < 4; ++it) {
    for (int k = 0; k < n; ++k) {
      const Cand& c = cands[idx[k]];
      const Eigen::Vector3d d = c.st.p_ecef - e.p;
      const Eigen::Vector3d u = d / d.norm();
      const Eigen::Vector3d vs = c.st.v_ecef, vr = x.head<3>();
      const double rate = u.dot(vs - vr) + kOmegaEarth / kSpeedOfLight *
                                               (vs.y() * e.p.x() + c.st.p_ecef.y() * vr.x() - vs.x() * e.p.y() -
                                                c.st.p_ecef.x() * vr.y());
      const double lam = kSpeedOfLight / c.freq_hz;
      v(k) = -lam * c.doppler_hz - (rate + x(3) - kSpeedOfLight * c.st.clock_drift);
      H.row(k) << -u.x(), -u.y(), -u.z(), 1.0;
      const double se = std::max(std::sin(e.w[idx[k]].el), 0.05);
      w(k) = se * se / 0.01;  // 0.1 m/s at zenith
    }
    const Eigen::Matrix4d A = H.transpose() * w.asDiagonal() * H;
    const Eigen::Vector4d dx = A.ldlt().solve(H.transpose() * (w.asDiagonal() * v));
    if (!dx.allFinite()) return;
    x += dx;
    if (dx.norm() < 1e-6) break;
  }
  for (int k = 0; k < n; ++k) sol->sats[cands[idx[k]].sat_index].doppler_residual_mps = v(k);
  sol->v_ecef = x.head<3>();
  sol->clock_drift_mps = x(3);
  sol->velocity_valid = true;
}

}  // namespace

SppSolution SolveSpp(const ObsEpoch& epoch, const EphemerisStore& nav, const SppOptions& o,
                     const Eigen::Vector3d* p_init) {
  SppSolution sol;
  sol.time = epoch.time;
  std::string err;
  if (!o.Validate(&err)) {
    sol.status = SppStatus::kInvalidOptions;
    return sol;
  }
  const std::array<bool, 4> enabled{o.use_gps, o.use_glonass, o.use_galileo, o.use_beidou};
  sol.sats.resize(epoch.sats.size());
  std::vector<Cand> cands;
  cands.reserve(epoch.sats.size());
  for (size_t i = 0; i < epoch.sats.size(); ++i) {
    const SatObs& so = epoch.sats[i];
    SatSolution& ss = sol.sats[i];
    ss.sat = so.sat;
    const int sys = ClockSystemIndex(so.sat.system);
    if (sys < 0 || !enabled[sys]) {
      ss.reason = SatReason::kSystemDisabled;
      continue;
    }
    const SignalObs* sig = nullptr;
    bool non_finite = false;
    for (const char* p = kCodePriority[sys]; *p && !sig; p += 2) {
      const SignalObs* s = so.Find(p[0], p[1]);
      if (!s) continue;
      if (std::isfinite(s->pseudorange_m)) sig = s;
      else if (std::isinf(s->pseudorange_m) || (s->flags & kCodeValid)) non_finite = true;
    }
    if (!sig) {
      ss.reason = non_finite ? SatReason::kNonFinite : SatReason::kNoPseudorange;
      continue;
    }
    ss.band = sig->band;
    ss.attr = sig->attr;
    ss.pseudorange_m = sig->pseudorange_m;
    if (std::isinf(sig->cn0_dbhz) || std::isinf(sig->doppler_hz)) {
      ss.reason = SatReason::kNonFinite;
      continue;
    }
    if (sig->pseudorange_m < kMinRange || sig->pseudorange_m > kMaxRange) {
      ss.reason = SatReason::kOutOfRange;
      continue;
    }
    if (o.min_cn0_dbhz > 0 && std::isfinite(sig->cn0_dbhz) && sig->cn0_dbhz < o.min_cn0_dbhz) {
      ss.reason = SatReason::kLowCn0;
      continue;
    }
    // Transmission time: t_rx - P/c, then minus the satellite clock.
    GnssTime t_tx = epoch.time - sig->pseudorange_m / kSpeedOfLight;
    EphStatus st = EphStatus::kNoEphemeris;
    Cand c;
    c.sat_index = static_cast<int>(i);
    c.sys = sys;
    c.pr = sig->pseudorange_m;
    c.doppler_hz = sig->doppler_hz;
    c.code_std_m = sig->pseudorange_std_m;
    c.cn0 = sig->cn0_dbhz;
    double tgd = 0.0;
    int k = so.glo_freq_channel;
    if (so.sat.system == GnssSystem::kGlonass) {
      const GlonassEphemeris* g = nav.SelectGlonass(so.sat, t_tx, &st);
      if (g) {
        t_tx = t_tx - GlonassClockBias(*g, t_tx);
        c.st = GlonassSatState(*g, t_tx);
        if (k == kNoFreqChannel) k = g->freq_channel;
      }
    } else {
      const KeplerEphemeris* ke = nav.SelectKepler(so.sat, t_tx, &st);
      if (ke) {
        t_tx = t_tx - KeplerClockBias(*ke, t_tx);
        c.st = KeplerSatState(*ke, t_tx);
        tgd = GroupDelaySeconds(*ke, sig->band);
      }
    }
    if (st != EphStatus::kOk) {
      ss.reason = st == EphStatus::kUnhealthy ? SatReason::kUnhealthy
                  : st == EphStatus::kStale   ? SatReason::kStaleEphemeris
                                              : SatReason::kNoEphemeris;
      continue;
    }
    c.dts_s = c.st.clock_bias_s - tgd;
    c.freq_hz = CarrierFrequencyHz(so.sat.system, sig->band, k == kNoFreqChannel ? 0 : k);
    if (so.sat.system == GnssSystem::kGlonass && k == kNoFreqChannel) c.doppler_hz = kNaN;  // wavelength unknown
    if (!c.st.p_ecef.allFinite() || !std::isfinite(c.dts_s) || !std::isfinite(c.freq_hz)) {
      ss.reason = SatReason::kNonFinite;
      continue;
    }
    ss.state = c.st;
    ss.reason = SatReason::kUsed;  // provisional
    cands.push_back(c);
  }

  IonoModel klob;
  if (nav.iono_gps.valid) {
    klob.params = nav.iono_gps;
  } else if (nav.iono_beidou.valid) {
    klob.params = nav.iono_beidou;
    klob.beidou_formula = true;
  } else {
    klob.params = DefaultKlobuchar();
  }
  sol.iono_source = !o.iono                 ? IonoSource::kOff
                    : nav.iono_gps.valid    ? IonoSource::kGpsBroadcast
                    : nav.iono_beidou.valid ? IonoSource::kBeidouBroadcast
                                            : IonoSource::kDefault;
  const Eigen::Vector3d p0 = p_init && p_init->allFinite() ? *p_init : Eigen::Vector3d::Zero();
  Estimate best = Solve(cands, o, klob, epoch.time, p0);
  // Leave-one-out FDE.
  int exclusions = 0;
  while (o.fde && best.status == SppStatus::kChiSquareFailed &&
         best.n_used >= o.fde_min_satellites && exclusions < o.max_exclusions) {
    int best_i = -1;
    Estimate cand_best;
    for (size_t i = 0; i < cands.size(); ++i) {
      if (!best.w[i].used) continue;
      cands[i].active = false;
      Estimate e = Solve(cands, o, klob, epoch.time, best.p);
      cands[i].active = true;
      if (e.status != SppStatus::kOk) continue;
      if (best_i < 0 || e.rms < cand_best.rms) {
        best_i = static_cast<int>(i);
        cand_best = std::move(e);
      }
    }
    if (best_i < 0) break;
    cands[best_i].active = false;
    sol.sats[cands[best_i].sat_index].reason = SatReason::kFdeExcluded;
    best = std::move(cand_best);
    ++exclusions;
  }

  sol.status = best.status;
  sol.p_ecef = best.p;
  for (int s = 0; s < 4; ++s) sol.clock_bias_m[s] = best.has_clk[s] ? best.clk[s] : kNaN;
  sol.gdop = best.gdop;
  sol.pdop = best.pdop;
  sol.hdop = best.hdop;
  sol.vdop = best.vdop;
  sol.residual_rms_m = best.rms;
  sol.chi2 = best.chi2;
  sol.chi2_threshold = best.chi2_thr;
  sol.num_used = best.n_used;
  sol.iterations = best.iterations;
  for (size_t i = 0; i < cands.size(); ++i) {
    SatSolution& ss = sol.sats[cands[i].sat_index];
    const Work& w = best.w[i];
    ss.az_rad = w.az;
    ss.el_rad = w.el;
    ss.iono_m = w.iono;
    ss.tropo_m = w.tropo;
    if (ss.reason == SatReason::kFdeExcluded) {
      ss.residual_m = w.res;  // shows the size of the fault
      continue;
    }
    if (w.used) {
      ss.reason = SatReason::kUsed;
      ss.residual_m = w.res;
      ss.sigma_m = std::sqrt(w.var);
    } else {
      // An active candidate that is not used was removed by the elevation mask (w.low_el), or the
      // solve stopped early (too few satellites) before reaching it; in both cases its elevation decides.
      ss.reason = SatReason::kLowElevation;
    }
  }
  if (o.velocity && best.status == SppStatus::kOk) Velocity(cands, best, &sol);
  return sol;
}

}  // namespace skygvins::gnss
