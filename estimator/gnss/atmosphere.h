#pragma once
// Atmospheric delays for single-frequency code positioning.
//  - Klobuchar broadcast ionosphere (IS-GPS-200 20.3.3.5.2.5), delay on GPS L1, scaled to other
//    frequencies by (f_L1/f)^2. Used with the BeiDou coefficients too when only those exist.
//  - Saastamoinen troposphere (Saastamoinen 1972) with a standard atmosphere (pressure 1013.25 hPa,
//    15 C at sea level, lapse 6.5 K/km, relative humidity 70%), mapped by 1/cos(zenith).
#include "estimator/common/geodesy.h"
#include "estimator/gnss/ephemeris.h"
#include "estimator/gnss/gnss_time.h"

namespace skygvins::gnss {

// Documented default when no coefficients are broadcast: RTKLIB's ion_default (2004/1/1 values).
KlobucharParams DefaultKlobuchar();

// Ionospheric delay (m) on GPS L1 at receiver `rcv` toward az/el, GPST time t.
double KlobucharDelayL1(const KlobucharParams& p, const GnssTime& t, const Lla& rcv, const AzEl& ae);

// Tropospheric slant delay (m) at receiver `rcv` for elevation el; 0 outside -100 m..10 km or el <= 0.
double SaastamoinenDelay(const Lla& rcv, double el_rad, double rel_humidity = 0.7);
// Zenith hydrostatic and wet parts (m), exposed for tests.
void SaastamoinenZenith(const Lla& rcv, double rel_humidity, double* zhd_m, double* zwd_m);

}  // namespace skygvins::gnss
