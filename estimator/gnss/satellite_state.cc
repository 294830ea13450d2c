#include "estimator/gnss/satellite_state.h"

#include <cmath>

#include "estimator/common/constants.h"

namespace skygvins::gnss {
namespace {
// IS-GPS-200 20.3.3.3.3.1 (mu, Omega_e), Galileo OS SIS ICD 5.1.1, BDS-SIS-ICD-B1I 5.2.4.10 (CGCS2000).
constexpr double kMuGps = 3.986005e14;
constexpr double kMuGal = 3.986004418e14;
constexpr double kMuBds = 3.986004418e14;
constexpr double kOmegaGps = 7.2921151467e-5;
constexpr double kOmegaBds = 7.292115e-5;
// GLONASS ICD 5.1 (PZ-90): mu, equatorial radius, J2 (second zonal harmonic), Earth rotation.
constexpr double kMuGlo = 3.9860044e14;
constexpr double kAeGlo = 6378136.0;
constexpr double kJ2Glo = 1.0826257e-3;
constexpr double kOmegaGlo = 7.292115e-5;
constexpr double kGloStep = 60.0;  // s, integration step (RTKLIB uses the same)

struct Orbit {
  Eigen::Vector3d p;
  double ek = 0.0;  // eccentric anomaly
};

Orbit KeplerPosition(const KeplerEphemeris& eph, double tk) {
  const GnssSystem sys = eph.sat.system;
  const double mu = GravitationalParameter(sys);
  const double omega_e = EarthRotationRate(sys);
  const double a = eph.sqrt_a * eph.sqrt_a;
  const double n = std::sqrt(mu / (a * a * a)) + eph.delta_n;
  const double mk = eph.m0 + n * tk;
  double ek = mk;
  for (int i = 0; i < 30; ++i) {  // Newton on Kepler's equation
    const double f = ek - eph.e * std::sin(ek) - mk;
    const double d = f / (1.0 - eph.e * std::cos(ek));
    ek -= d;
    if (std::abs(d) < 1e-14) break;
  }
  const double sek = std::sin(ek), cek = std::cos(ek);
  const double vk = std::atan2(std::sqrt(1.0 - eph.e * eph.e) * sek, cek - eph.e);
  const double phi = vk + eph.omega;
  const double s2 = std::sin(2.0 * phi), c2 = std::cos(2.0 * phi);
  const double uk = phi + eph.cus * s2 + eph.cuc * c2;
  const double rk = a * (1.0 - eph.e * cek) + eph.crs * s2 + eph.crc * c2;
  const double ik = eph.i0 + eph.idot * tk + eph.cis * s2 + eph.cic * c2;
  const double xp = rk * std::cos(uk), yp = rk * std::sin(uk);
  const double ci = std::cos(ik), si = std::sin(ik);
  Orbit out;
  out.ek = ek;
  if (sys == GnssSystem::kBeidou && IsBeidouGeo(eph.sat)) {
    // BDS-SIS-ICD 5.2.4.12: GEO in an inertial-like frame, then Rz(omega_e tk) Rx(-5 deg).
    const double om = eph.omega0 + eph.omega_dot * tk - omega_e * eph.toe_sow;
    const double co = std::cos(om), so = std::sin(om);
    const Eigen::Vector3d pg(xp * co - yp * ci * so, xp * so + yp * ci * co, yp * si);
    const double f = -5.0 * kDegToRad;
    const double cf = std::cos(f), sf = std::sin(f);
    const Eigen::Vector3d px(pg.x(), cf * pg.y() + sf * pg.z(), -sf * pg.y() + cf * pg.z());
    const double r = omega_e * tk, cr = std::cos(r), sr = std::sin(r);
    out.p = Eigen::Vector3d(cr * px.x() + sr * px.y(), -sr * px.x() + cr * px.y(), px.z());
  } else {
    const double om = eph.omega0 + (eph.omega_dot - omega_e) * tk - omega_e * eph.toe_sow;
    const double co = std::cos(om), so = std::sin(om);
    out.p = Eigen::Vector3d(xp * co - yp * ci * so, xp * so + yp * ci * co, yp * si);
  }
  return out;
}

// PZ-90 equations of motion: state [p, v] -> [v, a].
void GloDerivative(const double* x, const Eigen::Vector3d& acc, double* dx) {
  const double r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
  const double r = std::sqrt(r2), r3 = r2 * r;
  const double omg2 = kOmegaGlo * kOmegaGlo;
  const double a = 1.5 * kJ2Glo * kMuGlo * kAeGlo * kAeGlo / (r2 * r3);
  const double b = 5.0 * x[2] * x[2] / r2;
  const double c = -kMuGlo / r3 - a * (1.0 - b);
  dx[0] = x[3];
  dx[1] = x[4];
  dx[2] = x[5];
  dx[3] = (c + omg2) * x[0] + 2.0 * kOmegaGlo * x[4] + acc.x();
  dx[4] = (c + omg2) * x[1] - 2.0 * kOmegaGlo * x[3] + acc.y();
  dx[5] = (c - 2.0 * a) * x[2] + acc.z();
}

void GloRk4(double h, const Eigen::Vector3d& acc, double* x) {
  double k1[6], k2[6], k3[6], k4[6], w[6];
  GloDerivative(x, acc, k1);
  for (int i = 0; i < 6; ++i) w[i] = x[i] + k1[i] * h / 2.0;
  GloDerivative(w, acc, k2);
  for (int i = 0; i < 6; ++i) w[i] = x[i] + k2[i] * h / 2.0;
  GloDerivative(w, acc, k3);
  for (int i = 0; i < 6; ++i) w[i] = x[i] + k3[i] * h;
  GloDerivative(w, acc, k4);
  for (int i = 0; i < 6; ++i) x[i] += (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) * h / 6.0;
}
}  // namespace

double GravitationalParameter(GnssSystem sys) {
  switch (sys) {
    case GnssSystem::kGalileo: return kMuGal;
    case GnssSystem::kBeidou: return kMuBds;
    case GnssSystem::kGlonass: return kMuGlo;
    default: return kMuGps;
  }
}

double EarthRotationRate(GnssSystem sys) {
  switch (sys) {
    case GnssSystem::kBeidou: return kOmegaBds;
    case GnssSystem::kGlonass: return kOmegaGlo;
    default: return kOmegaGps;
  }
}

double KeplerClockBias(const KeplerEphemeris& eph, const GnssTime& t) {
  const double dt = t - eph.toc;
  return eph.af0 + eph.af1 * dt + eph.af2 * dt * dt;
}

SatState KeplerSatState(const KeplerEphemeris& eph, const GnssTime& t) {
  const double tk = t - eph.toe;
  const Orbit o = KeplerPosition(eph, tk);
  // Velocity by a central difference of the analytic orbit (1 ms; error << 1 mm/s).
  constexpr double h = 1e-3;
  const Eigen::Vector3d p1 = KeplerPosition(eph, tk + h).p;
  const Eigen::Vector3d p0 = KeplerPosition(eph, tk - h).p;
  SatState s;
  s.p_ecef = o.p;
  s.v_ecef = (p1 - p0) / (2.0 * h);
  // Relativistic correction F e sqrt(A) sin(Ek), F = -2 sqrt(mu) / c^2 (IS-GPS-200 20.3.3.3.3.1).
  const double f = -2.0 * std::sqrt(GravitationalParameter(eph.sat.system)) / (kSpeedOfLight * kSpeedOfLight);
  s.relativity_s = f * eph.e * eph.sqrt_a * std::sin(o.ek);
  const double dtc = t - eph.toc;
  s.clock_bias_s = eph.af0 + eph.af1 * dtc + eph.af2 * dtc * dtc + s.relativity_s;
  s.clock_drift = eph.af1 + 2.0 * eph.af2 * dtc;
  s.ura_m = eph.sv_accuracy_m;
  return s;
}

double GlonassClockBias(const GlonassEphemeris& eph, const GnssTime& t) {
  return -eph.tau_n + eph.gamma_n * (t - eph.toe);
}

SatState GlonassSatState(const GlonassEphemeris& eph, const GnssTime& t) {
  double tt = t - eph.toe;
  double x[6] = {eph.p_pz90.x(), eph.p_pz90.y(), eph.p_pz90.z(), eph.v_pz90.x(), eph.v_pz90.y(), eph.v_pz90.z()};
  while (std::abs(tt) > 1e-9) {
    const double h = std::abs(tt) < kGloStep ? tt : (tt < 0 ? -kGloStep : kGloStep);
    GloRk4(h, eph.a_pz90, x);
    tt -= h;
  }
  SatState s;
  s.p_ecef = Eigen::Vector3d(x[0], x[1], x[2]);
  s.v_ecef = Eigen::Vector3d(x[3], x[4], x[5]);
  s.clock_bias_s = GlonassClockBias(eph, t);
  s.clock_drift = eph.gamma_n;
  s.ura_m = 5.0;  // no URA in the GLONASS RINEX record; RTKLIB uses 5 m (ERREPH_GLO)
  s.glo_freq_channel = eph.freq_channel;
  return s;
}

EphStatus ComputeSatState(const EphemerisStore& store, const SatId& sat, const GnssTime& t, SatState* state) {
  EphStatus st = EphStatus::kNoEphemeris;
  if (sat.system == GnssSystem::kGlonass) {
    const GlonassEphemeris* e = store.SelectGlonass(sat, t, &st);
    if (e) *state = GlonassSatState(*e, t);
  } else {
    const KeplerEphemeris* e = store.SelectKepler(sat, t, &st);
    if (e) *state = KeplerSatState(*e, t);
  }
  return st;
}

double GroupDelaySeconds(const KeplerEphemeris& eph, char band) {
  switch (eph.sat.system) {
    case GnssSystem::kGps: case GnssSystem::kQzss:
      // IS-GPS-200 20.3.3.3.3.2: L1 uses TGD, L2 uses gamma*TGD with gamma = (77/60)^2.
      if (band == '1') return eph.tgd[0];
      if (band == '2') return (77.0 / 60.0) * (77.0 / 60.0) * eph.tgd[0];
      return 0.0;
    case GnssSystem::kGalileo: {
      // Galileo OS SIS ICD 5.1.5: E1 single frequency uses BGD(E1,E5b) for I/NAV clocks, BGD(E1,E5a) for F/NAV.
      const bool fnav = (eph.data_source & 0x2) != 0 && (eph.data_source & 0x5) == 0;
      if (band == '1') return fnav ? eph.tgd[0] : eph.tgd[1];
      if (band == '5') return (1575.42 / 1176.45) * (1575.42 / 1176.45) * eph.tgd[0];
      if (band == '7') return (1575.42 / 1207.14) * (1575.42 / 1207.14) * eph.tgd[1];
      return 0.0;
    }
    case GnssSystem::kBeidou:
      // BDS-SIS-ICD-B1I 5.2.4.10: B1I uses TGD1, B2I uses TGD2 (clock reference is B3I).
      if (band == '2' || band == '1') return eph.tgd[0];
      if (band == '7') return eph.tgd[1];
      return 0.0;
    default: return 0.0;
  }
}

Eigen::Vector3d SagnacRotate(const Eigen::Vector3d& p, double tau_s) {
  const double a = kOmegaEarth * tau_s, c = std::cos(a), s = std::sin(a);
  return Eigen::Vector3d(c * p.x() + s * p.y(), -s * p.x() + c * p.y(), p.z());
}

}  // namespace skygvins::gnss
