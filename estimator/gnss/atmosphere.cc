#include "estimator/gnss/atmosphere.h"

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

void SaastamoinenZenith(const Lla& rcv, double rel_humidity, double* zhd_m, double* zwd_m) {
  const double h = rcv.height_m < 0.0 ? 0.0 : rcv.height_m;
  // Standard atmosphere (Berg 1948 as used with Saastamoinen).
  const double pres_hpa = 1013.25 * std::pow(1.0 - 2.2557e-5 * h, 5.2568);
  const double temp_k = 15.0 - 6.5e-3 * h + 273.16;
  const double e_hpa = 6.108 * rel_humidity * std::exp((17.15 * temp_k - 4684.0) / (temp_k - 38.45));
  *zhd_m = 0.0022768 * pres_hpa / (1.0 - 0.00266 * std::cos(2.0 * rcv.lat_rad) - 0.00028 * h / 1e3);
  *zwd_m = 0.002277 * (1255.0 / temp_k + 0.05) * e_hpa;
}

double SaastamoinenDelay(const Lla& rcv, double el_rad, double rel_humidity) {
  if (rcv.height_m < -100.0 || rcv.height_m > 1e4 || el_rad <= 0.0) return 0.0;
  double zhd = 0.0, zwd = 0.0;
  SaastamoinenZenith(rcv, rel_humidity, &zhd, &zwd);
  const double z = kPi / 2.0 - el_rad;
  return (zhd + zwd) / std::cos(z);
}

}  // namespace skygvins::gnss
