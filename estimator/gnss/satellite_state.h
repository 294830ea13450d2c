#pragma once
// Satellite position, velocity and clock from broadcast ephemerides.
//  - GPS/Galileo/BeiDou/QZSS: Keplerian elements (IS-GPS-200 Table 20-IV) with the relativistic
//    clock term; BeiDou GEO satellites (C01-C05, C59-C63) use the GEO rotation (BDS-SIS-ICD 5.2.4.12).
//  - GLONASS: 4th-order Runge-Kutta integration of the PZ-90 equations of motion with J2 and the
//    broadcast lunisolar acceleration (GLONASS ICD 5.1 Appendix A.3.1.2), 60 s steps.
// Positions are ECEF at the given time (no Sagnac rotation: the caller rotates by the travel time).
#include <Eigen/Core>

#include "estimator/gnss/ephemeris.h"

namespace skygvins::gnss {

struct SatState {
  Eigen::Vector3d p_ecef = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d v_ecef = Eigen::Vector3d::Zero();  // m/s
  double clock_bias_s = 0.0;   // including the relativistic term (no group delay)
  double clock_drift = 0.0;    // s/s
  double relativity_s = 0.0;   // the relativistic part of clock_bias_s (0 for GLONASS: inside tau/gamma)
  double ura_m = 0.0;          // accuracy from the ephemeris (GLONASS: nominal 5 m per RTKLIB's glonass error)
  int glo_freq_channel = -100; // GLONASS k
};

// Constants per system (IS-GPS-200, Galileo OS SIS ICD, BDS-SIS-ICD, GLONASS ICD).
double GravitationalParameter(GnssSystem sys);  // m^3/s^2
double EarthRotationRate(GnssSystem sys);      // rad/s

// Satellite state at time t (GPST instant of signal transmission).
SatState KeplerSatState(const KeplerEphemeris& eph, const GnssTime& t);
SatState GlonassSatState(const GlonassEphemeris& eph, const GnssTime& t);

// Satellite clock only (cheap; used to refine the transmission time before the orbit).
double KeplerClockBias(const KeplerEphemeris& eph, const GnssTime& t);  // without relativity
double GlonassClockBias(const GlonassEphemeris& eph, const GnssTime& t);

// Select the ephemeris and compute the state. Returns the selection status; *state valid if kOk.
EphStatus ComputeSatState(const EphemerisStore& store, const SatId& sat, const GnssTime& t, SatState* state);

// Group delay (s) to subtract from the satellite clock for a single-frequency code of `band`
// (GPS L1: TGD; Galileo E1: BGD E5b/E1 for I/NAV, E5a/E1 for F/NAV; BeiDou B1I: TGD1, B2I: TGD2).
double GroupDelaySeconds(const KeplerEphemeris& eph, char band);

// Rotates an ECEF position/velocity by the Earth rotation during the signal travel time tau (Sagnac).
Eigen::Vector3d SagnacRotate(const Eigen::Vector3d& p_ecef, double tau_s);

}  // namespace skygvins::gnss
