#include "estimator/gnss/atmosphere.h"

#include <algorithm>
#include <cmath>

#include "estimator/common/constants.h"

namespace skygvins::gnss {

KlobucharParams DefaultKlobuchar() {
  KlobucharParams p;
  p.alpha = {0.1118e-07, -0.7451e-08, -0.5961e-07, 0.1192e-06};
  p.beta = {0.1167e+06, -0.2294e+06, -0.1311e+06, 0.1049e+07};
  p.valid = true;
  return p;
}

double KlobucharDelayL1(const KlobucharParams& p, const GnssTime& t, const Lla& rcv, const AzEl& ae) {
  if (rcv.height_m < -1e3 || ae.el_rad <= 0.0) return 0.0;
  // IS-GPS-200 Figure 20-4; angles in semicircles.
  const double el_sc = ae.el_rad / kPi;
  const double psi = 0.0137 / (el_sc + 0.11) - 0.022;  // Earth-centred angle
  double phi_i = rcv.lat_rad / kPi + psi * std::cos(ae.az_rad);
  if (phi_i > 0.416) phi_i = 0.416;
  if (phi_i < -0.416) phi_i = -0.416;
  const double lam_i = rcv.lon_rad / kPi + psi * std::sin(ae.az_rad) / std::cos(phi_i * kPi);
  const double phi_m = phi_i + 0.064 * std::cos((lam_i - 1.617) * kPi);
  double tloc = 43200.0 * lam_i + t.ToWeekTow().tow_s;
  tloc -= std::floor(tloc / 86400.0) * 86400.0;
  const double f = 1.0 + 16.0 * std::pow(0.53 - el_sc, 3.0);  // obliquity factor
  double amp = p.alpha[0] + phi_m * (p.alpha[1] + phi_m * (p.alpha[2] + phi_m * p.alpha[3]));
  double per = p.beta[0] + phi_m * (p.beta[1] + phi_m * (p.beta[2] + phi_m * p.beta[3]));
  if (amp < 0.0) amp = 0.0;
  if (per < 72000.0) per = 72000.0;
  const double x = 2.0 * kPi * (tloc - 50400.0) / per;
  const double delay_s = std::abs(x) < 1.57 ? f * (5e-9 + amp * (1.0 - x * x / 2.0 + x * x * x * x / 24.0)) : f * 5e-9;
  return kSpeedOfLight * delay_s;
}

double BeidouKlobucharDelayB1I(const KlobucharParams& p, const GnssTime& t, const Lla& rcv, const AzEl& ae) {
  if (rcv.height_m < -1e3 || ae.el_rad <= 0.0) return 0.0;
  // BDS-SIS-ICD-B1I 3.0 section 5.2.4.7: R = 6378 km, shell height 375 km.
  constexpr double kR = 6378.0e3, kH = 375.0e3;
  constexpr double kGpsMinusBdtS = 14.0;  // BDT = GPST - 14 s (BDT epoch 2006-01-01)
  const double ratio = kR / (kR + kH) * std::cos(ae.el_rad);
  const double psi = kPi / 2.0 - ae.el_rad - std::asin(ratio);  // Earth-centred angle, rad
  const double sin_phi_m = std::sin(rcv.lat_rad) * std::cos(psi) + std::cos(rcv.lat_rad) * std::sin(psi) * std::cos(ae.az_rad);
  const double phi_m = std::asin(std::clamp(sin_phi_m, -1.0, 1.0));
  const double lam_m =
      rcv.lon_rad + std::asin(std::clamp(std::sin(psi) * std::sin(ae.az_rad) / std::cos(phi_m), -1.0, 1.0));
  double tloc = t.ToWeekTow().tow_s - kGpsMinusBdtS + lam_m * 43200.0 / kPi;
  tloc -= std::floor(tloc / 86400.0) * 86400.0;
  const double x = std::abs(phi_m) / kPi;  // |latitude| of the pierce point, semicircles
  double amp = p.alpha[0] + x * (p.alpha[1] + x * (p.alpha[2] + x * p.alpha[3]));
  double per = p.beta[0] + x * (p.beta[1] + x * (p.beta[2] + x * p.beta[3]));
  if (amp < 0.0) amp = 0.0;
  per = std::clamp(per, 72000.0, 172800.0);
  const double dt = tloc - 50400.0;
  const double vertical_s = std::abs(dt) < per / 4.0 ? 5e-9 + amp * std::cos(2.0 * kPi * dt / per) : 5e-9;
  const double obliquity = 1.0 / std::sqrt(1.0 - ratio * ratio);
  return kSpeedOfLight * obliquity * vertical_s;
}

void SaastamoinenZenith(const Lla& rcv, double rel_humidity, double* zhd_m, double* zwd_m) {
  const double h = rcv.height_m < 0.0 ? 0.0 : rcv.height_m;
  // Standard atmosphere (Berg 1948 as used with Saastamoinen).
  const double pres_hpa = 1013.25 * std::pow(1.0 - 2.2557e-5 * h, 5.2568);
  const double temp_k = 15.0 - 6.5e-3 * h + 273.16;
  const double e_hpa = 6.108 * rel_humidity * std::exp((17.15 * temp_k - 4684.0) / (temp_k - 38.45));
  *zhd_m = 0.0022768 * pres_hpa / (1.0 - 0.00266 * std::cos(2.0 * rcv.lat_rad) - 0.00028 * h / 1e3);
  *zwd_m = 0.002277 * (1255.0 / temp_k + 0.05) * e_hpa;
}

namespace {
// Marini (1972) continued fraction normalised to 1 at zenith.
double Marini(double se, double a, double b, double c) {
  return (1.0 + a / (1.0 + b / (1.0 + c))) / (se + a / (se + b / (se + c)));
}
double Interp(const double* v, double lat_deg) {
  // Tables at 15, 30, 45, 60, 75 degrees |latitude|, constant outside.
  if (lat_deg <= 15.0) return v[0];
  if (lat_deg >= 75.0) return v[4];
  const int i = static_cast<int>((lat_deg - 15.0) / 15.0);
  const double f = (lat_deg - 15.0 - 15.0 * i) / 15.0;
  return v[i] + (v[i + 1] - v[i]) * f;
}
}  // namespace

void NiellMapping(const Lla& rcv, double el_rad, double doy, double* m_hydro, double* m_wet) {
  // Niell, A. E. (1996), Global mapping functions for the atmosphere delay at radio wavelengths,
  // JGR 101(B2), Table 3 (coefficients) and eq. 4-6 (seasonal term with DOY 28 phase, height correction).
  static constexpr double kHa[5] = {1.2769934e-3, 1.2683230e-3, 1.2465397e-3, 1.2196049e-3, 1.2045996e-3};
  static constexpr double kHb[5] = {2.9153695e-3, 2.9152299e-3, 2.9288445e-3, 2.9022565e-3, 2.9024912e-3};
  static constexpr double kHc[5] = {62.610505e-3, 62.837393e-3, 63.721774e-3, 63.824265e-3, 64.258455e-3};
  static constexpr double kHaAmp[5] = {0.0, 1.2709626e-5, 2.6523662e-5, 3.4000452e-5, 4.1202191e-5};
  static constexpr double kHbAmp[5] = {0.0, 2.1414979e-5, 3.0160779e-5, 7.2562722e-5, 11.723375e-5};
  static constexpr double kHcAmp[5] = {0.0, 9.0128400e-5, 4.3497037e-5, 84.795348e-5, 170.37206e-5};
  static constexpr double kWa[5] = {5.8021897e-4, 5.6794847e-4, 5.8118019e-4, 5.9727542e-4, 6.1641693e-4};
  static constexpr double kWb[5] = {1.4275268e-3, 1.5138625e-3, 1.4572752e-3, 1.5007428e-3, 1.7599082e-3};
  static constexpr double kWc[5] = {4.3472961e-2, 4.6729510e-2, 4.3908931e-2, 4.4626982e-2, 5.4736038e-2};
  constexpr double kAht = 2.53e-5, kBht = 5.49e-3, kCht = 1.14e-3;
  const double lat_deg = std::abs(rcv.lat_rad) * kRadToDeg;
  const double phase = rcv.lat_rad < 0.0 ? 365.25 / 2.0 : 0.0;  // southern hemisphere: half a year later
  const double cs = std::cos(2.0 * kPi * (doy - 28.0 + phase) / 365.25);
  const double a = Interp(kHa, lat_deg) - Interp(kHaAmp, lat_deg) * cs;
  const double b = Interp(kHb, lat_deg) - Interp(kHbAmp, lat_deg) * cs;
  const double c = Interp(kHc, lat_deg) - Interp(kHcAmp, lat_deg) * cs;
  const double se = std::sin(el_rad);
  const double h_km = rcv.height_m / 1e3;
  *m_hydro = Marini(se, a, b, c) + (1.0 / se - Marini(se, kAht, kBht, kCht)) * h_km;
  *m_wet = Marini(se, Interp(kWa, lat_deg), Interp(kWb, lat_deg), Interp(kWc, lat_deg));
}

double SaastamoinenDelay(const Lla& rcv, double el_rad, double rel_humidity) {
  if (rcv.height_m < -100.0 || rcv.height_m > 1e4 || el_rad <= 0.0) return 0.0;
  double zhd = 0.0, zwd = 0.0;
  SaastamoinenZenith(rcv, rel_humidity, &zhd, &zwd);
  return (zhd + zwd) / std::cos(kPi / 2.0 - el_rad);
}

double TroposphereDelay(const Lla& rcv, double el_rad, const GnssTime& t, TropoMapping mapping, double rel_humidity) {
  if (rcv.height_m < -100.0 || rcv.height_m > 1e4 || el_rad <= 0.0) return 0.0;
  double zhd = 0.0, zwd = 0.0;
  SaastamoinenZenith(rcv, rel_humidity, &zhd, &zwd);
  if (mapping == TropoMapping::kCosZenith) return (zhd + zwd) / std::cos(kPi / 2.0 - el_rad);
  const Calendar cal = t.ToCalendar(TimeSystem::kUtc);
  const double doy = static_cast<double>(DaysFromCivil(cal.year, cal.month, cal.day) - DaysFromCivil(cal.year, 1, 1)) +
                     1.0 + (cal.hour + cal.minute / 60.0) / 24.0;
  double mh = 0.0, mw = 0.0;
  NiellMapping(rcv, el_rad, doy, &mh, &mw);
  return zhd * mh + zwd * mw;
}

}  // namespace skygvins::gnss
