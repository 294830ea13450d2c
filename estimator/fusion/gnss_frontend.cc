#include "estimator/fusion/gnss_frontend.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Dense>

#include "estimator/common/constants.h"
#include "estimator/common/geodesy.h"
#include "estimator/fusion/gnss_wls.h"
#include "estimator/gnss/atmosphere.h"
#include "estimator/gnss/satellite_state.h"

namespace skygvins::fusion {
namespace {

InputStatus Bad(InputReason r, const std::string& msg) { return InputStatus{r, msg}; }

int ClockIndex(GnssSystem s) {
  switch (s) {
    case GnssSystem::kGps: return 0;
    case GnssSystem::kGlonass: return 1;
    case GnssSystem::kGalileo: return 2;
    case GnssSystem::kBeidou: return 3;
    default: return -1;
  }
}

bool SystemEnabled(const GnssOptions& g, GnssSystem s) {
  switch (s) {
    case GnssSystem::kGps: return g.use_gps;
    case GnssSystem::kGlonass: return g.use_glonass;
    case GnssSystem::kGalileo: return g.use_galileo;
    case GnssSystem::kBeidou: return g.use_beidou;
    default: return false;
  }
}

// Single-frequency signal per system, in order of preference: GPS/QZSS L1 C/A, GLONASS L1 C/A,
// Galileo E1 (C, X, B), BeiDou B1I (2I, 2X), then B1C (1P/1D/1X).
const gnss::SignalObs* PickSignal(const gnss::SatObs& s) {
  static const char* kG[] = {"1C", "1W", "1X"};
  static const char* kR[] = {"1C", "1P"};
  static const char* kE[] = {"1C", "1X", "1B"};
  static const char* kC[] = {"2I", "2X", "1P", "1D", "1X"};
  const char* const* list = kG;
  size_t n = 3;
  switch (s.sat.system) {
    case GnssSystem::kGlonass: list = kR; n = 2; break;
    case GnssSystem::kGalileo: list = kE; n = 3; break;
    case GnssSystem::kBeidou: list = kC; n = 5; break;
    default: break;
  }
  for (size_t i = 0; i < n; ++i) {
    const gnss::SignalObs* o = s.Find(list[i][0], list[i][1]);
    if (o && o->HasPseudorange()) return o;
  }
  return nullptr;
}

bool IsInf(double v) { return std::isinf(v); }

// One receiver std: reported, else derived from C/N0 (scale = sqrt of the C/N0 deficit in linear
// units, GnssOptions::std_from_cn0), else the configured default. *from_cn0 says which.
double PickStd(double reported, bool cn0, double cn0_scale, double at_ref, double fallback, bool* from_cn0) {
  if (std::isfinite(reported)) return reported;
  *from_cn0 = cn0;
  return cn0 ? at_ref * cn0_scale : fallback;
}

}  // namespace

ReceiverStd ReportedOrDerivedStd(const gnss::SignalObs& sig, const GnssOptions& g) {
  ReceiverStd r;
  const bool cn0 = g.std_from_cn0 && std::isfinite(sig.cn0_dbhz) && sig.cn0_dbhz > 0.0;
  const double scale = cn0 ? std::sqrt(std::pow(10.0, (g.std_ref_cn0_dbhz - sig.cn0_dbhz) / 10.0)) : 0.0;
  r.code_m = PickStd(sig.pseudorange_std_m, cn0, scale, g.code_std_at_ref_m, g.default_code_std_m, &r.code_from_cn0);
  r.doppler_hz = PickStd(sig.doppler_std_hz, cn0, scale, g.doppler_std_at_ref_hz, g.default_doppler_std_hz,
                         &r.doppler_from_cn0);
  return r;
}

GnssFrontEnd::GnssFrontEnd(const EstimatorOptions& options) : opt_(ResolveModeDefaults(options)) {
  store_.windows.gps_s = opt_.gnss.max_ephemeris_age_s;
  store_.windows.galileo_s = std::max(opt_.gnss.max_ephemeris_age_s, store_.windows.galileo_s);
  store_.windows.beidou_s = std::max(opt_.gnss.max_ephemeris_age_s, store_.windows.beidou_s);
  store_.windows.glonass_s = opt_.gnss.max_glonass_ephemeris_age_s;
}

InputStatus GnssFrontEnd::AddEphemeris(const gnss::KeplerEphemeris& e) {
  const double f[] = {e.af0, e.af1, e.af2, e.crs, e.crc, e.cus, e.cuc, e.cis, e.cic, e.delta_n, e.m0, e.e,
                      e.sqrt_a, e.omega0, e.i0, e.omega, e.omega_dot, e.idot, e.tgd[0], e.tgd[1], e.toe_sow};
  const char* names[] = {"af0", "af1", "af2", "crs", "crc", "cus", "cuc", "cis", "cic", "delta_n", "m0", "e",
                         "sqrt_a", "omega0", "i0", "omega", "omega_dot", "idot", "tgd[0]", "tgd[1]", "toe_sow"};
  for (size_t i = 0; i < sizeof(f) / sizeof(f[0]); ++i)
    if (!std::isfinite(f[i]))
      return Bad(InputReason::kNonFinite, "ephemeris " + e.sat.ToString() + ": " + names[i] + " is not finite");
  if (e.sat.prn < 1 || e.sat.prn > 63)
    return Bad(InputReason::kInvalidValue, "ephemeris " + e.sat.ToString() + ": PRN out of range");
  // Orbits of every supported system have sqrt(a) between ~5000 (MEO) and ~6500 sqrt(m) (GEO/IGSO).
  if (e.sqrt_a < 1000.0 || e.sqrt_a > 10000.0 || e.e < 0.0 || e.e >= 1.0) {
    std::ostringstream os;
    os << "ephemeris " << e.sat.ToString() << ": sqrt_a = " << e.sqrt_a << ", e = " << e.e << " not an orbit";
    return Bad(InputReason::kInvalidValue, os.str());
  }
  store_.Add(e);
  return {};
}

InputStatus GnssFrontEnd::AddEphemeris(const gnss::GlonassEphemeris& e) {
  if (!e.p_pz90.allFinite() || !e.v_pz90.allFinite() || !e.a_pz90.allFinite() || !std::isfinite(e.tau_n) ||
      !std::isfinite(e.gamma_n))
    return Bad(InputReason::kNonFinite, "ephemeris " + e.sat.ToString() + ": position/velocity/clock not finite");
  if (e.sat.prn < 1 || e.sat.prn > 27)
    return Bad(InputReason::kInvalidValue, "ephemeris " + e.sat.ToString() + ": slot out of range");
  const double r = e.p_pz90.norm();
  if (r < 2.0e7 || r > 3.0e7) {
    std::ostringstream os;
    os << "ephemeris " << e.sat.ToString() << ": |p| = " << r << " m is not a GLONASS orbit";
    return Bad(InputReason::kInvalidValue, os.str());
  }
  store_.Add(e);
  return {};
}

void GnssFrontEnd::SetIonosphere(const gnss::KlobucharParams& k) { store_.iono_gps = k; }

GnssEpochResult GnssFrontEnd::Process(const gnss::ObsEpoch& epoch, TimeNs t_ns,
                                      const std::optional<Eigen::Vector3d>& prior_ecef, const SkyQuery& sky) {
  const GnssOptions& g = opt_.gnss;
  GnssEpochResult out;
  out.t_ns = t_ns;

  // ---- 1. Measurement-level preselection (no position needed).
  struct Cand {
    size_t rec;
    const gnss::SignalObs* sig;
    gnss::SatState st;  // ECEF at transmission; Sagnac-rotated once the receiver is known (step 2)
    double freq_hz;
    double pr_corr;  // pseudorange + c*(dt_sat - tgd): still contains iono/tropo
    ReceiverStd std;
  };
  std::vector<Cand> cands;
  std::map<SatId, int> new_lock;
  for (const gnss::SatObs& so : epoch.sats) {
    SatelliteRecord rec;
    rec.id = so.sat;
    const size_t ri = out.sats.size();
    out.sats.push_back(rec);
    SatelliteRecord& r = out.sats.back();
    if (ClockIndex(so.sat.system) < 0 || !SystemEnabled(g, so.sat.system)) {
      r.reason = SatReason::kUnsupportedSystem;
      continue;
    }
    const gnss::SignalObs* sig = PickSignal(so);
    if (!sig) {
      r.reason = SatReason::kNonFinite;
      r.verdict_reason = "no single-frequency pseudorange";
      continue;
    }
    r.cn0_dbhz = std::isfinite(sig->cn0_dbhz) ? sig->cn0_dbhz : 0.0;
    if (!std::isfinite(sig->pseudorange_m) || IsInf(sig->doppler_hz) || IsInf(sig->cn0_dbhz) ||
        IsInf(sig->pseudorange_std_m) || IsInf(sig->doppler_std_hz) || sig->pseudorange_m < 1.0e7 ||
        sig->pseudorange_m > 5.0e7) {
      r.reason = SatReason::kNonFinite;
      continue;
    }
    // Lock: consecutive epochs with a pseudorange, reset on a lock-time decrease (slip).
    int lock = 1;
    if (auto it = lock_count_.find(so.sat); it != lock_count_.end()) lock = it->second + 1;
    if (std::isfinite(sig->lock_time_s)) {
      auto lt = last_lock_s_.find(so.sat);
      if (lt != last_lock_s_.end() && sig->lock_time_s < lt->second) lock = 1;
      last_lock_s_[so.sat] = sig->lock_time_s;
    }
    new_lock[so.sat] = lock;
    if (lock <= 1) lock_start_[so.sat] = t_ns;
    const ReceiverStd rs = ReportedOrDerivedStd(*sig, g);
    if (rs.code_m > g.max_code_std_m || rs.doppler_hz > g.max_doppler_std_hz) {
      // GVINS: a measurement failing the std gate resets the satellite's lock counter, so it must
      // again be tracked min_lock_epochs consecutive good epochs (ALGORITHMS.md).
      new_lock[so.sat] = 0;
      r.reason = rs.code_m > g.max_code_std_m ? SatReason::kCodeStd : SatReason::kDopplerStd;
      continue;
    }
    // GVINS counts 20 epochs of its 10 Hz receiver (2 s); at lower rates the same time suffices.
    const auto ls = lock_start_.find(so.sat);
    const double tracked_s = ls != lock_start_.end() ? NsToSec(t_ns - ls->second) : 0.0;
    if (lock < g.min_lock_epochs && !(lock >= 2 && tracked_s >= g.min_lock_s)) {
      r.reason = SatReason::kLockTime;
      continue;
    }
    // Satellite state at transmit time: t_tx = t_rx - P/c - dt_sat (clock refined once).
    gnss::SatState st;
    gnss::EphStatus es = gnss::ComputeSatState(store_, so.sat, epoch.time - sig->pseudorange_m / kSpeedOfLight, &st);
    if (es == gnss::EphStatus::kOk)
      es = gnss::ComputeSatState(store_, so.sat,
                                 epoch.time - (sig->pseudorange_m / kSpeedOfLight + st.clock_bias_s), &st);
    if (es != gnss::EphStatus::kOk) {
      r.reason = es == gnss::EphStatus::kNoEphemeris ? SatReason::kNoEphemeris
                 : es == gnss::EphStatus::kStale     ? SatReason::kStaleEphemeris
                                                     : SatReason::kUnhealthy;
      continue;
    }
    double tgd = 0.0;
    if (so.sat.system != GnssSystem::kGlonass) {
      gnss::EphStatus ks;
      const gnss::KeplerEphemeris* ke =
          store_.SelectKepler(so.sat, epoch.time, &ks);
      if (ke) tgd = gnss::GroupDelaySeconds(*ke, sig->band);
    }
    const int k = so.glo_freq_channel != gnss::kNoFreqChannel ? so.glo_freq_channel : st.glo_freq_channel;
    const double f = gnss::CarrierFrequencyHz(so.sat.system, sig->band, k);
    if (!std::isfinite(f) || f <= 0.0) {
      r.reason = SatReason::kUnsupportedSystem;
      r.verdict_reason = "unknown carrier frequency";
      continue;
    }
    cands.push_back(Cand{ri, sig, st, f, sig->pseudorange_m + kSpeedOfLight * (st.clock_bias_s - tgd), rs});
  }
  lock_count_ = std::move(new_lock);

  // ---- 2. Receiver position for elevation, atmosphere and the sky gate.
  std::optional<Eigen::Vector3d> rcv = prior_ecef;
  if (!rcv) {
    std::vector<WlsObs> rough;
    // Without a position the Earth rotation is over P/c: it holds the receiver clock bias (up to
    // 1 ms, a rotation error of omega * dt_r that shifts the fix ~0.15 m east per 0.37 ms at 31 deg
    // latitude), good enough for this rough fix only.
    for (const Cand& c : cands)
      rough.push_back({gnss::SagnacRotate(c.st.p_ecef, c.sig->pseudorange_m / kSpeedOfLight), c.pr_corr, 10.0,
                       ClockIndex(out.sats[c.rec].id.system)});
    WlsFix fix;
    if (SolvePositionWls(rough, Eigen::Vector3d::Zero(), &fix) && fix.ok) rcv = fix.p_ecef;
  }
  if (!rcv) {
    for (const Cand& c : cands) out.sats[c.rec].reason = SatReason::kNotInitialized;
    out.why_no_fix = cands.size() < 4 ? "fewer than 4 satellites passed preselection"
                                      : "no receiver position yet (rough fix failed)";
    return out;
  }
  // Sagnac: rotate the satellites by the Earth rotation over the geometric travel time
  // |p_s(t_tx) - p_r| / c (as the simulator and RTKLIB's geodist; a metre of receiver error changes
  // it by 3 ns, a negligible rotation).
  for (Cand& c : cands) {
    const double tau = (c.st.p_ecef - *rcv).norm() / kSpeedOfLight;
    c.st.p_ecef = gnss::SagnacRotate(c.st.p_ecef, tau);
    c.st.v_ecef = gnss::SagnacRotate(c.st.v_ecef, tau);
  }
  const Lla lla = EcefToLla(*rcv);
  const Eigen::Matrix3d R_enu_ecef = RotEnuFromEcef(lla.lat_rad, lla.lon_rad);
  const gnss::KlobucharParams iono = store_.iono_gps.valid ? store_.iono_gps : gnss::DefaultKlobuchar();
  constexpr double kFreqL1 = 1575.42e6;  // IS-GPS-200
  out.sky_status = sky.status;
  std::vector<Cand> kept;
  for (const Cand& c : cands) {
    SatelliteRecord& r = out.sats[c.rec];
    const AzEl ae = SatelliteAzEl(c.st.p_ecef, *rcv);
    r.az_rad = ae.az_rad;
    r.el_rad = ae.el_rad;
    r.has_azel = true;
    bool elevation_ok = ae.el_rad >= g.elevation_mask_deg * kDegToRad;
    if (opt_.mode == EstimatorMode::kSkyGvins && sky.classify) {
      std::string why;
      r.verdict = sky.classify(c.st.p_ecef, *rcv, &r.pixel, &r.has_pixel, &why);
      r.verdict_reason = why;
      out.sky_used = true;
      if (r.verdict == SkyVerdict::kNlos) {
        r.reason = SatReason::kNlos;
        continue;
      }
      if (r.verdict == SkyVerdict::kLos) elevation_ok = ae.el_rad >= g.los_elevation_mask_deg * kDegToRad;
    } else {
      r.verdict_reason = opt_.mode == EstimatorMode::kSkyGvins ? sky.status : "gvins mode: elevation mask only";
    }
    if (!elevation_ok) {
      r.reason = SatReason::kLowElevation;
      continue;
    }
    kept.push_back(c);
  }

  // ---- 3. Corrections, weights (paper eqs. 5-6) and the measurement list.
  std::vector<GnssMeasurement> meas;
  for (const Cand& c : kept) {
    const SatelliteRecord& r = out.sats[c.rec];
    const AzEl ae{r.az_rad, r.el_rad};
    const double iono_m = gnss::KlobucharDelayL1(iono, epoch.time, lla, ae) * (kFreqL1 / c.freq_hz) * (kFreqL1 / c.freq_hz);
    const double tropo_m = gnss::SaastamoinenDelay(lla, ae.el_rad);
    GnssMeasurement m;
    m.sat = r.id;
    m.clock_index = ClockIndex(r.id.system);
    m.sat_p_ecef = c.st.p_ecef;
    m.sat_v_ecef = c.st.v_ecef;
    m.pseudorange_m = c.pr_corr - iono_m - tropo_m;
    const double sin_el = std::max(std::sin(ae.el_rad), 0.1);
    // n_si: broadcast accuracy index relative to a nominal 2 m URA; n_p, n_d: receiver-reported
    // std relative to GVINS' normalisers (0.16 m code, 0.256 Hz Doppler; ALGORITHMS.md).
    const double n_si = std::max(1.0, c.st.ura_m / 2.0);
    const double code_std = c.std.code_m;
    m.pr_sigma_m = std::max(0.1, n_si * code_std / (sin_el * sin_el));
    const double lambda = kSpeedOfLight / c.freq_hz;
    if (std::isfinite(c.sig->doppler_hz)) {
      m.has_doppler = true;
      m.range_rate_mps = -lambda * c.sig->doppler_hz + kSpeedOfLight * c.st.clock_drift;
      const double dop_std = c.std.doppler_hz;
      m.rr_sigma_mps = std::max(0.01, n_si * dop_std * lambda / (sin_el * sin_el));
    }
    m.el_rad = ae.el_rad;
    m.record_index = c.rec;
    meas.push_back(m);
  }

  // ---- 4. Fix with chi-square + leave-one-out fault exclusion.
  FdeResult fde = SolveWithFde(meas, *rcv, g);
  for (size_t idx : fde.excluded) out.sats[meas[idx].record_index].reason = SatReason::kFdeExcluded;
  out.fde_excluded = static_cast<int>(fde.excluded.size());
  if (!fde.fix.ok) {
    for (size_t i = 0; i < meas.size(); ++i)
      if (out.sats[meas[i].record_index].reason != SatReason::kFdeExcluded)
        out.sats[meas[i].record_index].reason = SatReason::kGeometry;
    out.why_no_fix = fde.why;
    if (prior_ecef && !meas.empty()) {
      out.meas = std::move(meas);
      out.meas_without_fix = true;
    }
    return out;
  }
  out.has_fix = true;
  out.p_ecef = fde.fix.p_ecef;
  out.cov_p_ecef = fde.fix.cov_p;
  out.gdop = fde.fix.gdop;
  for (int i = 0; i < 4; ++i) out.clock_bias_m[i] = fde.fix.clock_m[i];
  std::vector<GnssMeasurement> used;
  for (size_t i = 0; i < meas.size(); ++i) {
    if (std::find(fde.excluded.begin(), fde.excluded.end(), i) != fde.excluded.end()) continue;
    SatelliteRecord& r = out.sats[meas[i].record_index];
    r.reason = SatReason::kUsed;
    r.used = true;
    r.has_residual = true;
    r.pr_residual_m = meas[i].pseudorange_m -
                      ((meas[i].sat_p_ecef - out.p_ecef).norm() + out.clock_bias_m[meas[i].clock_index]);
    used.push_back(meas[i]);
  }
  // Velocity and clock drift from Doppler with the position fixed.
  WlsVelocity vel;
  if (SolveVelocityWls(used, out.p_ecef, &vel)) {
    out.has_velocity = true;
    out.v_ecef = vel.v_ecef;
    out.cov_v_ecef = vel.cov_v;
    out.clock_drift_mps = vel.drift_mps;
    for (const GnssMeasurement& m : used) {
      if (!m.has_doppler) continue;
      const Eigen::Vector3d e = (m.sat_p_ecef - out.p_ecef).normalized();
      out.sats[m.record_index].doppler_residual_mps = m.range_rate_mps - (e.dot(m.sat_v_ecef - vel.v_ecef) + vel.drift_mps);
    }
  }
  out.meas = std::move(used);
  (void)R_enu_ecef;
  return out;
}

}  // namespace skygvins::fusion
