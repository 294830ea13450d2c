#pragma once
// Atmospheric delays for single-frequency code positioning.
//  - Klobuchar broadcast ionosphere (IS-GPS-200 20.3.3.5.2.5), delay on GPS L1, scaled to other
//    frequencies by (f_L1/f)^2; and the BeiDou variant of it (BDS-SIS-ICD-B1I 3.0 5.2.4.7: thin shell
//    at 375 km on a spherical Earth, geographic pierce-point latitude, cosine day profile, BDT),
//    which is what the BDSA/BDSB coefficients are fitted for.
//  - Saastamoinen troposphere (Saastamoinen 1972) with a standard atmosphere (pressure 1013.25 hPa,
//    15 C at sea level, lapse 6.5 K/km, relative humidity 70%). Zenith delays are mapped to the slant
//    either by the Niell (1996) hydrostatic and wet mapping functions (default) or by 1/cos(zenith)
//    (what RTKLIB's tropmodel does; kept for comparisons).
#include <cstdint>

#include "estimator/common/geodesy.h"
#include "estimator/gnss/ephemeris.h"
#include "estimator/gnss/gnss_time.h"

namespace skygvins::gnss {

// Documented default when no coefficients are broadcast: RTKLIB's ion_default (2004/1/1 values).
KlobucharParams DefaultKlobuchar();

// Ionospheric delay (m) on GPS L1 at receiver `rcv` toward az/el, GPST time t.
double KlobucharDelayL1(const KlobucharParams& p, const GnssTime& t, const Lla& rcv, const AzEl& ae);

// BeiDou Klobuchar: ionospheric delay (m) on BeiDou B1I at `rcv` toward az/el at GPST t
// (converted to BDT inside). BDSA/BDSB coefficients must be used with this, not the GPS formula.
double BeidouKlobucharDelayB1I(const KlobucharParams& p, const GnssTime& t, const Lla& rcv, const AzEl& ae);

enum class TropoMapping : uint8_t { kNiell, kCosZenith };

// Saastamoinen slant delay (m) mapped by 1/cos(zenith) (RTKLIB tropmodel equivalent);
// 0 outside -100 m..10 km or el <= 0.
double SaastamoinenDelay(const Lla& rcv, double el_rad, double rel_humidity = 0.7);
// Saastamoinen zenith delays with a chosen mapping (Niell is seasonal, hence the time). SPP default.
double TroposphereDelay(const Lla& rcv, double el_rad, const GnssTime& t, TropoMapping mapping = TropoMapping::kNiell,
                        double rel_humidity = 0.7);
// Niell mapping functions (hydrostatic, wet) at day-of-year doy (1-based, fractional ok).
void NiellMapping(const Lla& rcv, double el_rad, double doy, double* m_hydro, double* m_wet);
// Zenith hydrostatic and wet parts (m), exposed for tests.
void SaastamoinenZenith(const Lla& rcv, double rel_humidity, double* zhd_m, double* zwd_m);

}  // namespace skygvins::gnss
