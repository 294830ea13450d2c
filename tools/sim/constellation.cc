#include "tools/sim/constellation.h"

#include <cmath>
#include <fstream>
#include <limits>

#include <Eigen/Geometry>

#include "estimator/common/constants.h"
#include "estimator/gnss/atmosphere.h"
#include "estimator/gnss/rinex_nav.h"
#include "estimator/gnss/satellite_state.h"
#include "tools/sim/rng.h"

namespace skygvins::sim {
namespace {

using gnss::GnssTime;
using gnss::TimeSystem;

constexpr double kDeg = kPi / 180.0;

double Wrap(double a) {
  a = std::fmod(a, 2 * kPi);
  if (a > kPi) a -= 2 * kPi;
  if (a < -kPi) a += 2 * kPi;
  return a;
}

// Orbit in a frame that coincides with ECEF at t_ref (then ECEF turns at the Earth rate).
struct Orbit {
  SatId sat;
  double a = 0, e = 0, i = 0, raan_ref = 0, argp = 0, m_ref = 0;
  double raan_dot = 0;  // nodal precession, rad/s
  bool geo = false;
  double geo_lon = 0;
  double af0 = 0, af1 = 0, tgd = 0;
};

// J2 nodal precession (Vallado, eq. 9-41): -1.5 n J2 (Re/p)^2 cos i.
double NodalRate(double mu, double a, double e, double i) {
  const double J2 = 1.08262668e-3, Re = 6378137.0;
  const double n = std::sqrt(mu / (a * a * a)), p = a * (1 - e * e);
  return -1.5 * n * J2 * (Re / p) * (Re / p) * std::cos(i);
}

TimeSystem SysTime(GnssSystem s) { return s == GnssSystem::kBeidou ? TimeSystem::kBdt : TimeSystem::kGpst; }

gnss::KeplerEphemeris MakeKepler(const Orbit& o, const GnssTime& t_ref, const GnssTime& toe, int iode) {
  gnss::KeplerEphemeris k;
  k.sat = o.sat;
  k.toe = k.toc = toe;
  const gnss::WeekTow wt = toe.ToWeekTow(SysTime(o.sat.system));
  // RINEX 3: GPS week for GPS and Galileo records, BDT week for BeiDou.
  k.week = o.sat.system == GnssSystem::kBeidou ? wt.week : toe.ToWeekTow(TimeSystem::kGpst).week;
  k.toe_sow = wt.tow_s;
  const double mu = gnss::GravitationalParameter(o.sat.system);
  const double we = gnss::EarthRotationRate(o.sat.system);
  const double dt = toe - t_ref;
  const double n0 = std::sqrt(mu / (o.a * o.a * o.a));
  k.sqrt_a = std::sqrt(o.a);
  k.e = o.e;
  k.omega = o.argp;
  k.delta_n = 0;
  k.idot = 0;
  k.iode = k.iodc = iode;
  k.af0 = o.af0 + o.af1 * dt;
  k.af1 = o.af1;
  k.af2 = 0;
  k.tgd = {o.tgd, o.tgd};  // Galileo: equal BGDs so every E1 convention gives the same clock
  k.sv_accuracy_m = 2.0;
  k.health = 0;
  k.fit_interval_h = 4;
  k.data_source = o.sat.system == GnssSystem::kGalileo ? 517 : 0;  // I/NAV E1-B + E5b, E5b/E1 clocks
  k.transmission_sow = std::fmod(wt.tow_s - 600 + 604800, 604800);
  if (o.geo) {
    // BDS GEO (BDS-SIS-ICD 5.2.4.12): orbit computed in a frame tilted by 5 deg, node fixed in it.
    k.i0 = o.i;
    k.omega_dot = 0;
    k.omega0 = Wrap(we * k.toe_sow);
    k.e = 0;
    k.omega = 0;
    k.delta_n = we - n0;
    k.m0 = Wrap(o.geo_lon);
    return k;
  }
  k.i0 = o.i;
  k.omega_dot = o.raan_dot;
  k.m0 = Wrap(o.m_ref + n0 * dt);
  // IS-GPS-200 Table 20-IV: Omega_k = Omega0 + (Omega_dot - we) tk - we toe_sow.
  k.omega0 = Wrap(o.raan_ref + (o.raan_dot - we) * dt + we * k.toe_sow);
  return k;
}

// Mean anomaly from argument of latitude for a near-circular orbit (u = argp + nu ~ argp + M).
Orbit Walker(GnssSystem sys, int prn, double a, double inc_deg, int plane, int slot, int planes, int per_plane,
             int phasing, double raan0_deg, Rng& rng) {
  Orbit o;
  o.sat = {sys, prn};
  o.a = a;
  o.e = rng.Uniform(0.0005, 0.01);
  o.i = inc_deg * kDeg;
  o.raan_ref = Wrap((raan0_deg + plane * 360.0 / planes) * kDeg);
  o.argp = rng.Uniform(-kPi, kPi);
  const double u = (slot * 360.0 / per_plane + plane * phasing * 360.0 / (planes * per_plane)) * kDeg;
  o.m_ref = Wrap(u - o.argp);
  o.raan_dot = NodalRate(gnss::GravitationalParameter(sys), a, o.e, o.i);
  return o;
}

}  // namespace

void BuildNominalEphemerides(const GnssTime& t_begin, const GnssTime& t_end, uint64_t seed,
                             gnss::EphemerisStore* store) {
  Rng rng(seed, static_cast<uint64_t>(RngStream::kOrbits));
  const GnssTime t_ref = t_begin;
  const double raan0 = rng.Uniform(0, 360);  // random constellation orientation per seed
  std::vector<Orbit> orbits;
  // GPS: 6 planes x 5.
  for (int p = 0; p < 6; ++p)
    for (int s = 0; s < 5; ++s)
      orbits.push_back(Walker(GnssSystem::kGps, 1 + p * 5 + s, 26559.7e3, 55.0, p, s, 6, 5, 1, raan0, rng));
  // Galileo: Walker 24/3/1.
  for (int p = 0; p < 3; ++p)
    for (int s = 0; s < 8; ++s)
      orbits.push_back(Walker(GnssSystem::kGalileo, 1 + p * 8 + s, 29600e3, 56.0, p, s, 3, 8, 1, raan0 + 17, rng));
  // BeiDou MEO: Walker 24/3/1, PRNs C11-C15, C19-C37.
  {
    int k = 0;
    for (int p = 0; p < 3; ++p)
      for (int s = 0; s < 8; ++s, ++k) {
        const int prn = k < 5 ? 11 + k : 19 + (k - 5);
        orbits.push_back(Walker(GnssSystem::kBeidou, prn, 27906e3, 55.0, p, s, 3, 8, 1, raan0 + 41, rng));
      }
  }
  // BeiDou IGSO C06-C08: geosynchronous, 55 deg, ascending nodes crossing 118 E, 120 deg apart in phase.
  const double a_geo = std::cbrt(gnss::GravitationalParameter(GnssSystem::kBeidou) /
                                 std::pow(gnss::EarthRotationRate(GnssSystem::kBeidou), 2));
  for (int k = 0; k < 3; ++k) {
    Orbit o;
    o.sat = {GnssSystem::kBeidou, 6 + k};
    o.a = a_geo;
    o.e = 0.003;
    o.i = 55 * kDeg;
    o.raan_ref = Wrap((118.0 + k * 120.0) * kDeg);
    o.argp = 0;
    o.m_ref = Wrap(-k * 120.0 * kDeg);
    o.raan_dot = NodalRate(gnss::GravitationalParameter(GnssSystem::kBeidou), o.a, o.e, o.i);
    orbits.push_back(o);
  }
  const double geo_lon[5] = {140.0, 80.0, 110.5, 160.0, 58.75};
  for (int k = 0; k < 5; ++k) {
    Orbit o;
    o.sat = {GnssSystem::kBeidou, 1 + k};
    o.a = a_geo;
    o.geo = true;
    o.geo_lon = geo_lon[k] * kDeg;
    o.i = -5 * kDeg;  // undoes the ICD's -5 deg tilt: equatorial orbit (checked below)
    orbits.push_back(o);
  }
  for (auto& o : orbits) {
    o.af0 = rng.Uniform(-3e-4, 3e-4);
    o.af1 = rng.Uniform(-5e-12, 5e-12);
    o.tgd = rng.Uniform(-8e-9, 8e-9);
  }
  // Records on each system's usual schedule.
  const double lo = t_begin.GpstSeconds() - 7200, hi = t_end.GpstSeconds() + 7200;
  for (const auto& o : orbits) {
    const double step = o.sat.system == GnssSystem::kGps ? 7200.0 : 3600.0;
    int iode = 1;
    for (double t = std::floor(lo / step) * step; t <= hi; t += step) {
      const GnssTime toe = GnssTime::FromGpstNs(static_cast<int64_t>(t) * kNsPerSec);
      gnss::KeplerEphemeris k = MakeKepler(o, t_ref, toe, iode++ % 256);
      if (o.geo) {
        // Calibrate against the receiver-side GEO formula: the orbit must be equatorial at geo_lon.
        gnss::SatState s = gnss::KeplerSatState(k, toe);
        if (std::abs(s.p_ecef.z()) > 1e5) {
          k.i0 = -k.i0;
          s = gnss::KeplerSatState(k, toe);
        }
        const double lon = std::atan2(s.p_ecef.y(), s.p_ecef.x());
        k.m0 = Wrap(k.m0 + Wrap(o.geo_lon - lon));
      }
      store->Add(k);
    }
  }
  // GLONASS: Walker 24/3/1 at 64.8 deg; published slot -> frequency channel plan.
  static const int kFreq[24] = {1, -4, 5, 6, 1, -4, 5, 6, -2, -7, 0, -1, -2, -7, 0, -1, 4, -3, 3, 2, 4, -3, 3, 2};
  const double mu_r = gnss::GravitationalParameter(GnssSystem::kGlonass);
  const double we_r = gnss::EarthRotationRate(GnssSystem::kGlonass);
  for (int p = 0; p < 3; ++p) {
    for (int s = 0; s < 8; ++s) {
      const int slot = 1 + p * 8 + s;
      Orbit o = Walker(GnssSystem::kGlonass, slot, 25508e3, 64.8, p, s, 3, 8, 1, raan0 + 73, rng);
      const double tau0 = rng.Uniform(-2e-4, 2e-4), gamma = rng.Uniform(-2e-12, 2e-12);
      // Ephemeris times tb at hh:15 and hh:45 of UTC(SU) (GLONASS ICD: 30 min intervals, multiples of
      // 15 min; RTKLIB rounds record times to 15 min of UTC, so they must sit exactly there).
      const double leap = gnss::LeapSecondsAtGpst(t_begin);
      const double t_first = std::floor(lo / 1800.0) * 1800.0 + 900.0 + leap;
      const GnssTime tb0 = GnssTime::FromGpstNs(static_cast<int64_t>(t_first) * kNsPerSec);
      // Initial state from the Kepler orbit at tb0 (inertial -> ECEF: rotate by -we (t - t_ref)).
      const double dt = tb0 - t_ref;
      const double n = std::sqrt(mu_r / (o.a * o.a * o.a));
      double M = o.m_ref + n * dt, E = M;
      for (int it = 0; it < 20; ++it) E = M + o.e * std::sin(E);
      const double nu = std::atan2(std::sqrt(1 - o.e * o.e) * std::sin(E), std::cos(E) - o.e);
      const double r = o.a * (1 - o.e * std::cos(E));
      const double u = o.argp + nu;
      const double raan = o.raan_ref + o.raan_dot * dt - we_r * dt;
      const double pp = o.a * (1 - o.e * o.e), h = std::sqrt(mu_r * pp);
      // Position and inertial velocity in the orbital frame (perifocal via u), then rotated.
      const Eigen::Vector3d p_orb(r * std::cos(u), r * std::sin(u), 0);
      const double vr = std::sqrt(mu_r / pp) * o.e * std::sin(nu), vt = h / r;
      const Eigen::Vector3d v_orb(vr * std::cos(u) - vt * std::sin(u), vr * std::sin(u) + vt * std::cos(u), 0);
      const Eigen::Matrix3d R = (Eigen::AngleAxisd(raan, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(o.i, Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
      const Eigen::Vector3d p_e = R * p_orb;
      // ECEF velocity = inertial velocity - we x p (the frame rotates with the Earth).
      const Eigen::Vector3d v_e = R * v_orb - Eigen::Vector3d(0, 0, we_r).cross(p_e);
      gnss::GlonassEphemeris g;
      g.sat = o.sat;
      g.toe = tb0;
      g.p_pz90 = p_e;
      g.v_pz90 = v_e;
      g.freq_channel = kFreq[slot - 1];
      g.tau_n = tau0;
      g.gamma_n = gamma;
      g.frame_time_sow = std::fmod(tb0.ToWeekTow(TimeSystem::kGpst).tow_s - 900 + 86400 * 7, 86400);
      for (double t = t_first; t <= hi; t += 1800.0) {
        const GnssTime tb = GnssTime::FromGpstNs(static_cast<int64_t>(t) * kNsPerSec);
        if (tb != g.toe) {
          // Chain: the next record continues the receiver-side integration of the previous one.
          const gnss::SatState st = gnss::GlonassSatState(g, tb);
          g.p_pz90 = st.p_ecef;
          g.v_pz90 = st.v_ecef;
          g.tau_n = tau0 - gamma * (tb - tb0);
          g.toe = tb;
          g.frame_time_sow = std::fmod(tb.ToWeekTow(TimeSystem::kGpst).tow_s - 900 + 86400 * 7, 86400);
        }
        store->Add(g);
      }
    }
  }
  store->iono_gps = gnss::DefaultKlobuchar();
  store->iono_gps.valid = true;
  store->leap_seconds = 18;  // IERS Bulletin C: GPST - UTC = 18 s since 2017-01-01
}

bool LoadShiftedNav(const std::string& path, const GnssTime& wanted_start, double duration_s,
                    gnss::EphemerisStore* store, GnssTime* t_start, int* shift_weeks, std::string* error) {
  std::ifstream f(path);
  if (!f) {
    if (error) *error = "--nav: " + path + ": cannot open";
    return false;
  }
  gnss::EphemerisStore raw;
  gnss::ReadError err;
  if (!gnss::ReadRinexNav(f, path, &raw, &err)) {
    if (error) *error = "--nav: " + err.ToString();
    return false;
  }
  const auto kep = raw.AllKepler();
  const auto glo = raw.AllGlonass();
  if (kep.empty() && glo.empty()) {
    if (error) *error = "--nav: " + path + ": no GPS/GLONASS/Galileo/BeiDou records";
    return false;
  }
  int64_t lo = std::numeric_limits<int64_t>::max(), hi = std::numeric_limits<int64_t>::min();
  for (const auto& k : kep) {
    if (k.sat.system == GnssSystem::kQzss) continue;
    lo = std::min(lo, k.toe.gpst_ns());
    hi = std::max(hi, k.toe.gpst_ns());
  }
  for (const auto& g : glo) {
    lo = std::min(lo, g.toe.gpst_ns());
    hi = std::max(hi, g.toe.gpst_ns());
  }
  const double cover_s = static_cast<double>(hi - lo) * 1e-9;
  if (cover_s < duration_s + 3600) {
    if (error)
      *error = "--nav: " + path + ": records span " + std::to_string(static_cast<int>(cover_s)) +
               " s, too short for --duration " + std::to_string(static_cast<int>(duration_s)) + " s plus 1 h";
    return false;
  }
  const int64_t start_ns = lo + 3600 * kNsPerSec;
  const int64_t week_ns = 604800LL * kNsPerSec;
  const int64_t diff = wanted_start.gpst_ns() - start_ns;
  const int weeks = static_cast<int>(std::llround(static_cast<double>(diff) / static_cast<double>(week_ns)));
  const int64_t shift = static_cast<int64_t>(weeks) * week_ns;
  for (auto k : kep) {
    k.toe = GnssTime::FromGpstNs(k.toe.gpst_ns() + shift);
    k.toc = GnssTime::FromGpstNs(k.toc.gpst_ns() + shift);
    k.week += weeks;
    store->Add(k);
  }
  for (auto g : glo) {
    g.toe = GnssTime::FromGpstNs(g.toe.gpst_ns() + shift);
    store->Add(g);
  }
  store->iono_gps = raw.iono_gps.valid ? raw.iono_gps : gnss::DefaultKlobuchar();
  store->iono_gps.valid = true;
  store->iono_beidou = raw.iono_beidou;
  store->leap_seconds = raw.leap_seconds >= 0 ? raw.leap_seconds : 18;
  *t_start = GnssTime::FromGpstNs(start_ns + shift);
  *shift_weeks = weeks;
  return true;
}

}  // namespace skygvins::sim
