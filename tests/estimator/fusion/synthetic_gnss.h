#pragma once
// Test-only synthetic GNSS: a Walker-like GPS + Galileo constellation of broadcast Kepler sets
// and exact pseudoranges / Dopplers for a receiver at a known ECEF position and velocity,
// generated with the physical model (transmit-time iteration, Sagnac, satellite clock, TGD,
// Klobuchar, Saastamoinen) so the estimator's corrections can be checked end to end.
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "estimator/common/constants.h"
#include "estimator/common/geodesy.h"
#include "estimator/gnss/atmosphere.h"
#include "estimator/gnss/ephemeris.h"
#include "estimator/gnss/observation.h"
#include "estimator/gnss/satellite_state.h"

namespace skygvins::fusion::testing {

inline gnss::GnssTime TestEpoch() { return gnss::GnssTime::FromWeekTow(gnss::TimeSystem::kGpst, 2300, 345600.0); }

inline std::vector<gnss::KeplerEphemeris> MakeConstellation(const gnss::GnssTime& toe) {
  std::vector<gnss::KeplerEphemeris> out;
  const gnss::WeekTow wt = toe.ToWeekTow(gnss::TimeSystem::kGpst);
  auto add = [&](GnssSystem sys, int prn, double sqrt_a, double incl_deg, double raan_deg, double m0_deg) {
    gnss::KeplerEphemeris e;
    e.sat = SatId{sys, prn};
    e.toe = toe;
    e.toc = toe;
    e.week = sys == GnssSystem::kGalileo ? wt.week : wt.week;
    e.toe_sow = wt.tow_s;
    e.sqrt_a = sqrt_a;
    e.e = 0.005;
    e.i0 = incl_deg * kDegToRad;
    e.omega0 = raan_deg * kDegToRad;
    e.omega = 0.3;
    e.m0 = m0_deg * kDegToRad;
    e.omega_dot = -8.0e-9;
    e.af0 = 1.0e-5 * ((prn % 7) - 3);
    e.af1 = 1.0e-12;
    e.tgd = {-5.0e-9, 0.0};
    e.sv_accuracy_m = 2.0;
    e.iode = 1;
    out.push_back(e);
  };
  int prn = 1;
  for (int plane = 0; plane < 6; ++plane)
    for (int k = 0; k < 4; ++k) add(GnssSystem::kGps, prn++, 5153.6, 55.0, plane * 60.0, k * 90.0 + plane * 15.0);
  prn = 1;
  for (int plane = 0; plane < 3; ++plane)
    for (int k = 0; k < 6; ++k) add(GnssSystem::kGalileo, prn++, 5440.6, 56.0, plane * 120.0 + 20.0, k * 60.0 + plane * 20.0);
  return out;
}

struct TruthReceiver {
  Eigen::Vector3d p_ecef;
  Eigen::Vector3d v_ecef = Eigen::Vector3d::Zero();
  double clock_m[4] = {3000.0, 0, 3010.0, 0};  // per system (G, R, E, C)
  double drift_mps = 0.5;
};

// Satellites above `min_el_deg` with exact L1 pseudorange and Doppler (plus optional noise and
// per-satellite biases, e.g. an NLOS excess path).
inline gnss::ObsEpoch MakeEpoch(const gnss::EphemerisStore& store, const gnss::GnssTime& t_rx, const TruthReceiver& rx,
                                double min_el_deg, double noise_m = 0.0, std::mt19937* rng = nullptr,
                                const std::vector<std::pair<SatId, double>>& bias_m = {}) {
  gnss::ObsEpoch ep;
  ep.time = t_rx;
  const Lla lla = EcefToLla(rx.p_ecef);
  const gnss::KlobucharParams iono = store.iono_gps.valid ? store.iono_gps : gnss::DefaultKlobuchar();
  std::normal_distribution<double> n01(0.0, 1.0);
  for (GnssSystem sys : {GnssSystem::kGps, GnssSystem::kGalileo}) {
    for (int prn = 1; prn <= 24; ++prn) {
      const SatId id{sys, prn};
      gnss::SatState st;
      if (gnss::ComputeSatState(store, id, t_rx, &st) != gnss::EphStatus::kOk) continue;
      double tau = (st.p_ecef - rx.p_ecef).norm() / kSpeedOfLight;
      for (int it = 0; it < 5; ++it) {
        gnss::ComputeSatState(store, id, t_rx - tau, &st);
        tau = (gnss::SagnacRotate(st.p_ecef, tau) - rx.p_ecef).norm() / kSpeedOfLight;
      }
      const Eigen::Vector3d ps = gnss::SagnacRotate(st.p_ecef, tau);
      const Eigen::Vector3d vs = gnss::SagnacRotate(st.v_ecef, tau);
      const AzEl ae = SatelliteAzEl(ps, rx.p_ecef);
      if (ae.el_rad < min_el_deg * kDegToRad) continue;
      gnss::EphStatus es;
      const gnss::KeplerEphemeris* ke = store.SelectKepler(id, t_rx, &es);
      const double tgd = gnss::GroupDelaySeconds(*ke, '1');
      const int ci = sys == GnssSystem::kGps ? 0 : 2;
      double pr = tau * kSpeedOfLight + rx.clock_m[ci] - kSpeedOfLight * (st.clock_bias_s - tgd) +
                  gnss::KlobucharDelayL1(iono, t_rx, lla, ae) + gnss::SaastamoinenDelay(lla, ae.el_rad);
      for (const auto& [sid, b] : bias_m)
        if (sid == id) pr += b;
      if (rng && noise_m > 0.0) pr += noise_m * n01(*rng);
      const Eigen::Vector3d e = (ps - rx.p_ecef).normalized();
      const double range_rate = e.dot(vs - rx.v_ecef) + rx.drift_mps - kSpeedOfLight * st.clock_drift;
      const double lambda = kSpeedOfLight / 1575.42e6;
      gnss::SatObs so;
      so.sat = id;
      gnss::SignalObs* s = so.FindOrAdd('1', 'C');
      s->pseudorange_m = pr;
      s->doppler_hz = -range_rate / lambda;
      s->cn0_dbhz = 45.0;
      s->pseudorange_std_m = 0.5;
      s->doppler_std_hz = 0.1;
      s->lock_time_s = 100.0;
      s->flags = gnss::kCodeValid;
      ep.sats.push_back(so);
    }
  }
  return ep;
}

// Shanghai, near the simulator's default anchor.
inline Eigen::Vector3d TestReceiverEcef() {
  return LlaToEcef(Lla{31.03 * kDegToRad, 121.44 * kDegToRad, 10.0});
}

}  // namespace skygvins::fusion::testing
