// GNSS observations: per-satellite line of sight by ray casting, NLOS through one specular facade
// reflection (mirror image), receiver clock, atmosphere, noise; RINEX 3 obs + truth CSVs.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "estimator/common/constants.h"
#include "estimator/common/geodesy.h"
#include "estimator/gnss/atmosphere.h"
#include "estimator/gnss/ephemeris.h"
#include "estimator/gnss/observation.h"
#include "estimator/gnss/rinex_nav.h"
#include "estimator/gnss/rinex_writer.h"
#include "estimator/gnss/satellite_state.h"
#include "tools/dataset/gnss_truth.h"
#include "tools/sim/constellation.h"
#include "tools/sim/rng.h"
#include "tools/sim/sensor_hooks.h"

namespace skygvins::sim {
namespace {

using gnss::GnssTime;

constexpr double kTrackThresholdDbHz = 26.0;  // u-blox M8/F9 tracking sensitivity is ~ -160 dBm (~ 14-20 dB-Hz);
                                              // we keep a conservative 26 dB-Hz for usable code phase.
constexpr double kReflectSearchM = 120.0;

int SysIndex(GnssSystem s) {
  switch (s) {
    case GnssSystem::kGps: return 0;
    case GnssSystem::kGlonass: return 1;
    case GnssSystem::kGalileo: return 2;
    case GnssSystem::kBeidou: return 3;
    default: return -1;
  }
}

// Signal per system: GPS L1 C/A, GLONASS G1 C/A, Galileo E1-C, BeiDou B1I (RINEX 3.04 codes).
char Band(GnssSystem s) { return s == GnssSystem::kBeidou ? '2' : '1'; }
char Attr(GnssSystem s) { return s == GnssSystem::kBeidou ? 'I' : 'C'; }

struct Path {
  bool ok = false;
  double extra_m = 0;
  Eigen::Vector3d mirror_enu = Eigen::Vector3d::Zero();  // mirrored antenna (NLOS) or antenna (LOS)
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();      // facade normal (NLOS)
  uint64_t facade = 0;                                   // reflector key (NLOS)
};

class GnssHook final : public SensorHook {
 public:
  GnssHook(const SensorContext& ctx) : ctx_(ctx), rng_(ctx.opt.seed, static_cast<uint64_t>(RngStream::kGnss)) {}

  bool Init(std::string* error) {
    namespace fs = std::filesystem;
    const auto& info = ctx_.info;
    anchor_lla_ = {info.anchor_lat_deg * kDegToRad, info.anchor_lon_deg * kDegToRad, info.anchor_height_m};
    anchor_ecef_ = LlaToEcef(anchor_lla_);
    R_enu_ecef_ = RotEnuFromEcef(anchor_lla_.lat_rad, anchor_lla_.lon_rad);
    // Satellites present in the navigation data, of the configured systems.
    std::set<SatId> sats;
    for (const auto& k : ctx_.nav->AllKepler()) sats.insert(k.sat);
    for (const auto& g : ctx_.nav->AllGlonass()) sats.insert(g.sat);
    for (const auto& s : sats)
      if (SysIndex(s.system) >= 0 && info.gnss.systems.find(SystemLetter(s.system)) != std::string::npos)
        sats_.push_back(s);
    // Receiver clock (TCXO): bias within +-0.5 ms, drift within +-50 ns/s (15 m/s), drift random walk;
    // inter-system biases (hardware + system time offsets): GLONASS +-60 ns, Galileo +-20 ns, BeiDou +-30 ns.
    clk_bias_s_ = rng_.Uniform(-5e-4, 5e-4);
    clk_drift_ = rng_.Uniform(-5e-8, 5e-8);
    isb_s_ = {0.0, rng_.Uniform(-6e-8, 6e-8), rng_.Uniform(-2e-8, 2e-8), rng_.Uniform(-3e-8, 3e-8)};
    if (ctx_.opt.noiseless) clk_drift_ = 0;
    fs::create_directories(fs::path(ctx_.opt.out_dir) / "gnss");
    obs_.open(fs::path(ctx_.opt.out_dir) / info.gnss.obs_file, std::ios::binary);
    truth_.open(fs::path(ctx_.opt.out_dir) / "gnss_truth.csv", std::ios::binary);
    clock_.open(fs::path(ctx_.opt.out_dir) / "gnss_clock_truth.csv", std::ios::binary);
    if (!obs_ || !truth_ || !clock_) {
      if (error) *error = ctx_.opt.out_dir + ": cannot create GNSS output files";
      return false;
    }
    header_.marker_name = "SKYGVINS-SIM-" + ctx_.opt.scenario;
    header_.receiver_type = "SKYGVINS SIM";
    header_.antenna_type = "SIM";
    header_.has_approx_position = true;
    header_.approx_p_ecef = anchor_ecef_;
    header_.interval_s = 1.0 / info.gnss.rate_hz;
    header_.has_first_obs = true;
    header_.first_obs = GnssTime::FromGpstNs(info.t_start_ns);
    for (char sys : info.gnss.systems) {
      const GnssSystem s = *SystemFromLetter(sys);
      const std::string code{Band(s), Attr(s)};
      header_.obs_types[sys] = {"C" + code, "D" + code, "S" + code};
    }
    for (const auto& s : sats_)
      if (s.system == GnssSystem::kGlonass) header_.glonass_freq_channel[s.prn] = ctx_.nav->GlonassFreqChannel(s.prn);
    gnss::WriteRinexObsHeader(obs_, header_);
    dataset::WriteGnssTruthHeader(truth_);
    dataset::WriteGnssClockTruthHeader(clock_);
    return true;
  }

  bool Step(TimeNs t_ns, std::string*) override {
    const auto& info = ctx_.info;
    const double dt_epoch = 1.0 / info.gnss.rate_hz;
    if (have_prev_) {
      clk_bias_s_ += clk_drift_ * dt_epoch;
      if (!ctx_.opt.noiseless) clk_drift_ += rng_.Normal(2e-10 * std::sqrt(dt_epoch));
    }
    have_prev_ = true;
    // The receiver tags the epoch t_ns with its own clock: true reception time = tag - bias.
    const GnssTime tag = GnssTime::FromGpstNs(t_ns);
    const GnssTime t_rx = tag - clk_bias_s_;
    const double ts = std::max(0.0, NsToSec(t_rx.gpst_ns() - info.t_start_ns));
    const TrajectoryState st = ctx_.traj.At(ts);
    const Eigen::Matrix3d R_w_b = st.q_w_b.toRotationMatrix();
    const Eigen::Vector3d p_ant = st.p_w + R_w_b * info.gnss.p_b_ant;
    const Eigen::Vector3d v_ant = st.v_w + R_w_b * st.omega_b.cross(info.gnss.p_b_ant);
    const Eigen::Vector3d p_r = EnuToEcef(p_ant, anchor_ecef_);
    const Eigen::Vector3d v_r = R_enu_ecef_.transpose() * v_ant;
    const Lla rcv_lla = EcefToLla(p_r);

    dataset::GnssClockTruthRow cr;
    cr.t_ns = t_ns;
    for (int k = 0; k < 4; ++k) cr.bias_m[k] = kSpeedOfLight * (clk_bias_s_ + isb_s_[k]);
    cr.drift_mps = kSpeedOfLight * clk_drift_;
    dataset::WriteGnssClockTruthRow(clock_, cr);

    gnss::ObsEpoch epoch;
    epoch.time = tag;
    for (const SatId& sat : sats_) {
      // Transmission time and Sagnac-rotated satellite position (iterated light time).
      gnss::SatState ss;
      double tau = 0.075;
      Eigen::Vector3d p_s;
      bool ok = true;
      for (int it = 0; it < 3 && ok; ++it) {
        ok = gnss::ComputeSatState(*ctx_.nav, sat, t_rx - tau, &ss) == gnss::EphStatus::kOk;
        p_s = gnss::SagnacRotate(ss.p_ecef, tau);
        tau = (p_s - p_r).norm() / kSpeedOfLight;
      }
      if (!ok) continue;
      const AzEl ae = SatelliteAzEl(p_s, p_r);
      if (ae.el_rad <= 0) continue;
      const double rho = (p_s - p_r).norm();
      const Eigen::Vector3d p_s_enu = R_enu_ecef_ * (p_s - anchor_ecef_);
      const Eigen::Vector3d v_s = gnss::SagnacRotate(ss.v_ecef, tau);
      const int si = SysIndex(sat.system);
      // Line of sight, else the best single facade reflection.
      Path path = TracePath(p_ant, p_s_enu);
      dataset::GnssTruthRow tr;
      tr.t_ns = t_ns;
      tr.sat = sat;
      tr.az_deg = ae.az_rad * kRadToDeg;
      tr.el_deg = ae.el_rad * kRadToDeg;
      tr.range_m = rho;
      const double f = gnss::CarrierFrequencyHz(sat.system, Band(sat.system), ss.glo_freq_channel);
      const double f_l1 = gnss::CarrierFrequencyHz(GnssSystem::kGps, '1');
      tr.iono_m = gnss::KlobucharDelayL1(ctx_.nav->iono_gps, t_rx, rcv_lla, ae) * (f_l1 / f) * (f_l1 / f);
      tr.tropo_m = gnss::SaastamoinenDelay(rcv_lla, ae.el_rad);
      // C/N0: 33 + 14 sin(el) dB-Hz for LOS (typical patch antenna + u-blox: ~34 at 5 deg, ~47 at
      // zenith); a reflection loses 8-16 dB (reflection coefficient and polarisation change). The
      // loss belongs to the reflector: fixed per (satellite, facade), 8-16 dB, plus +-1 dB per
      // epoch. Real u-blox M8T data in Berlin (TU Chemnitz smartLoc, /work/shared/data/
      // urban_gnss_nlos): mean C/N0 LOS 43.8, NLOS 31.4 dB-Hz (12.4 dB lower); NLOS C/N0 changes
      // by a median 1 dB between 5 Hz epochs (an independent 8-16 dB draw per epoch would flicker
      // by ~3 dB and across any C/N0 or std gate, unlike a real receiver).
      double cn0 = 33.0 + 14.0 * std::sin(ae.el_rad) + (ctx_.opt.noiseless ? 0.0 : rng_.Normal(1.0));
      if (path.ok && path.extra_m > 0)
        cn0 -= ctx_.opt.noiseless ? 12.0 : ReflectionLossDb(sat, path.facade) + (rng_.Uniform(8.0, 16.0) - 12.0) / 4.0;
      tr.cn0_dbhz = cn0;
      const bool received = path.ok && cn0 >= kTrackThresholdDbHz;
      tr.label = !received ? dataset::SignalLabel::kBlocked
                           : (path.extra_m > 0 ? dataset::SignalLabel::kNlos : dataset::SignalLabel::kLos);
      tr.extra_delay_m = received ? path.extra_m : 0.0;
      dataset::WriteGnssTruthRow(truth_, tr);
      if (!received) continue;
      // Pseudorange: P = rho + c (dt_r + isb) - c (dt_s - group delay) + I + T + extra + noise.
      double gd = 0;
      if (sat.system != GnssSystem::kGlonass) {
        gnss::EphStatus es;
        const gnss::KeplerEphemeris* eph = ctx_.nav->SelectKepler(sat, t_rx - tau, &es);
        if (eph) gd = gnss::GroupDelaySeconds(*eph, Band(sat.system));
      }
      const double sigma_scale = std::sqrt(std::pow(10.0, (45.0 - cn0) / 10.0));  // DLL noise ~ 1/sqrt(C/N0)
      double pr = rho + kSpeedOfLight * (clk_bias_s_ + isb_s_[si]) - kSpeedOfLight * (ss.clock_bias_s - gd) +
                  tr.iono_m + tr.tropo_m + path.extra_m;
      if (!ctx_.opt.noiseless) pr += rng_.Normal(info.gnss.code_noise_m * sigma_scale);
      // Range rate of the path actually travelled (mirror image for NLOS). p_s and v_s are
      // already rotated into the reception-time frame, so the Earth rotation is in u.(v_s - v_r);
      // RTKLIB's Sagnac rate term belongs to the unrotated form and added here it counted the
      // rotation twice (1-4 mm/s per satellite against a numerically differentiated light-time
      // solution; the estimator's Doppler factor, rotated form, is within 1 mm/s of it).
      Eigen::Vector3d v_rx = v_r, p_rx = p_r;
      if (path.extra_m > 0) {
        const Eigen::Vector3d v_m_enu = v_ant - 2.0 * path.normal.dot(v_ant) * path.normal;
        v_rx = R_enu_ecef_.transpose() * v_m_enu;
        p_rx = EnuToEcef(path.mirror_enu, anchor_ecef_);
      }
      const Eigen::Vector3d u = (p_s - p_rx).normalized();
      const double range_rate = u.dot(v_s - v_rx) + kSpeedOfLight * (clk_drift_ - ss.clock_drift);
      double dop = -range_rate * f / kSpeedOfLight;
      if (!ctx_.opt.noiseless) dop += rng_.Normal(info.gnss.doppler_noise_hz * sigma_scale);
      gnss::SatObs so;
      so.sat = sat;
      if (sat.system == GnssSystem::kGlonass) so.glo_freq_channel = ss.glo_freq_channel;
      gnss::SignalObs* sig = so.FindOrAdd(Band(sat.system), Attr(sat.system));
      sig->pseudorange_m = pr;
      sig->doppler_hz = dop;
      sig->cn0_dbhz = std::round(cn0);  // RAWX reports integer dB-Hz
      sig->flags = gnss::kCodeValid;
      epoch.sats.push_back(so);
    }
    gnss::WriteRinexObsEpoch(obs_, header_, epoch);
    return true;
  }

  bool Finish(std::string* error) override {
    for (auto* f : {&obs_, &truth_, &clock_}) {
      f->flush();
      if (!*f) {
        if (error) *error = ctx_.opt.out_dir + ": GNSS write failed";
        return false;
      }
    }
    return true;
  }

 private:
  Path TracePath(const Eigen::Vector3d& p_ant, const Eigen::Vector3d& p_s_enu) {
    Path direct;
    const Eigen::Vector3d u = (p_s_enu - p_ant).normalized();
    if (!ctx_.world.BelowSkyline(u) && !ctx_.world.Occluded(p_ant, u, 1e8)) {
      direct.ok = true;
      direct.mirror_enu = p_ant;
      return direct;
    }
    ctx_.world.FacadesNear(p_ant, kReflectSearchM, &facades_);
    Path best;
    const double direct_len = (p_s_enu - p_ant).norm();
    for (const Facade& f : facades_) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[f.axis] = f.normal_sign;
      const double d = (p_ant[f.axis] - f.coord) * f.normal_sign;  // > 0
      const Eigen::Vector3d p_m = p_ant - 2.0 * d * n;
      const Eigen::Vector3d u_m = (p_s_enu - p_m).normalized();
      const double un = u_m.dot(n);
      if (un <= 1e-6) continue;  // satellite behind the facade plane
      const Eigen::Vector3d q = p_m + (d / un) * u_m;  // specular point on the facade plane
      const int other = 1 - f.axis;
      if (q[other] < f.a_lo || q[other] > f.a_hi || q.z() < f.z_lo || q.z() > f.z_hi) continue;
      const double extra = (p_s_enu - p_m).norm() - direct_len;
      if (best.ok && extra >= best.extra_m) continue;
      const Eigen::Vector3d leg = q - p_ant;
      const double leg_len = leg.norm();
      if (ctx_.world.Occluded(p_ant, leg / leg_len, leg_len - 0.05)) continue;
      if (ctx_.world.BelowSkyline(u_m) || ctx_.world.Occluded(q + 0.05 * n, u_m, 1e8)) continue;
      best.ok = true;
      best.extra_m = extra;
      best.mirror_enu = p_m;
      best.normal = n;
      best.facade = (static_cast<uint64_t>(f.box + 1) << 3) | (static_cast<uint64_t>(f.axis) << 1) | (f.normal_sign > 0 ? 1u : 0u);
    }
    return best;
  }

  // Reflection loss of one satellite off one facade, 8-16 dB, fixed for the pair (a hash of the
  // seed, satellite and facade: no random draw, so the GNSS noise stream is not consumed).
  double ReflectionLossDb(const SatId& sat, uint64_t facade) const {
    uint64_t x = ctx_.opt.seed * 0x9E3779B97F4A7C15ULL ^ (static_cast<uint64_t>(sat.system) << 56) ^
                 (static_cast<uint64_t>(sat.prn) << 48) ^ facade;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;  // splitmix64 finalizer
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
    x ^= x >> 31;
    return 8.0 + 8.0 * static_cast<double>(x >> 11) * 0x1.0p-53;
  }

  const SensorContext& ctx_;
  Rng rng_;
  Lla anchor_lla_;
  Eigen::Vector3d anchor_ecef_;
  Eigen::Matrix3d R_enu_ecef_;
  std::vector<SatId> sats_;
  double clk_bias_s_ = 0, clk_drift_ = 0;
  std::array<double, 4> isb_s_{};
  bool have_prev_ = false;
  gnss::RinexObsHeader header_;
  std::ofstream obs_, truth_, clock_;
  std::vector<Facade> facades_;
};

}  // namespace

bool PrepareGnssNav(SimOptions* opt, std::unique_ptr<gnss::EphemerisStore>* store, std::string* error) {
  namespace fs = std::filesystem;
  gnss::EphemerisStore built;
  const GnssTime wanted = GnssTime::FromGpstNs(opt->t_start_ns);
  if (opt->nav_file.empty()) {
    BuildNominalEphemerides(wanted, wanted + opt->duration_s, opt->seed, &built);
  } else {
    GnssTime start;
    int weeks = 0;
    if (!LoadShiftedNav(opt->nav_file, wanted, opt->duration_s, &built, &start, &weeks, error)) return false;
    opt->t_start_ns = start.gpst_ns();
  }
  const fs::path dir = fs::path(opt->out_dir) / "gnss";
  std::error_code ec;
  fs::create_directories(dir, ec);
  const std::string nav_path = (dir / "nav.rnx").string();
  {
    std::ofstream out(nav_path, std::ios::binary);
    gnss::RinexNavWriteOptions wo;
    wo.program = "skygvins sim";
    gnss::WriteRinexNav(out, built, wo);
    out.flush();
    if (!out) {
      if (error) *error = nav_path + ": write failed";
      return false;
    }
  }
  std::ifstream in(nav_path);
  auto s = std::make_unique<gnss::EphemerisStore>();
  gnss::ReadError err;
  if (!gnss::ReadRinexNav(in, nav_path, s.get(), &err)) {
    if (error) *error = "re-reading the written navigation file failed: " + err.ToString();
    return false;
  }
  if (!s->iono_gps.valid) s->iono_gps = built.iono_gps;
  *store = std::move(s);
  return true;
}

std::unique_ptr<SensorHook> MakeGnssHook(const SensorContext& ctx, std::string* error) {
  if (!ctx.nav) {
    if (error) *error = "GNSS: no navigation data";
    return nullptr;
  }
  auto h = std::make_unique<GnssHook>(ctx);
  if (!h->Init(error)) return nullptr;
  return h;
}

}  // namespace skygvins::sim
