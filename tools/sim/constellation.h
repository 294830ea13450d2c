#pragma once
// Broadcast ephemerides for the simulator, so that it needs nothing outside the repo:
//  - nominal constellations turned into broadcast records (Kepler elements for GPS, Galileo,
//    BeiDou MEO/IGSO/GEO; PZ-90 state vectors for GLONASS, chained so the orbit is continuous);
//  - or the records of a real RINEX navigation file, shifted by whole weeks to the simulated time.
// The satellite states the simulator uses are computed from these very records with
// estimator/gnss (the receiver-side code), so simulation and positioning agree exactly.
#include <cstdint>
#include <string>

#include "estimator/gnss/ephemeris.h"
#include "estimator/gnss/gnss_time.h"

namespace skygvins::sim {

// Records covering [t_begin - 2 h, t_end + 2 h]:
//   GPS      30 satellites, 6 planes (RAAN 60 deg apart), i = 55 deg, a = 26 559.7 km (IS-GPS-200 /
//            SPS PS 2020 nominal 24-slot constellation plus expandable slots), toe every 2 h.
//   GLONASS  Walker 24/3/1, i = 64.8 deg, a = 25 508 km (GLONASS ICD 5.1 sec. 3.1), tb every 30 min,
//            frequency channels of the published slot plan (antipodal slots share k).
//   Galileo  Walker 24/3/1, i = 56 deg, a = 29 600 km (Galileo OS SDD), toe every hour.
//   BeiDou   MEO Walker 24/3/1, i = 55 deg, a = 27 906 km; IGSO C06-C08 at i = 55 deg crossing 118 E;
//            GEO C01-C05 at 140, 80, 110.5, 160, 58.75 E (BDS OS SIS ICD / BDS-2 slots), toe every hour.
// Satellite clocks: small random offsets and drifts (continuous across records), group delays of a
// few ns; GPS Klobuchar coefficients = estimator/gnss DefaultKlobuchar(); leap seconds 18.
void BuildNominalEphemerides(const gnss::GnssTime& t_begin, const gnss::GnssTime& t_end, uint64_t seed,
                             gnss::EphemerisStore* store);

// Reads a RINEX 3 nav file and shifts every record by the whole number of weeks that brings the
// file's coverage nearest to `wanted_start`. *t_start is set to (file start + 1 h) shifted, i.e. a
// start time the file covers; *shift_weeks to the shift applied. false with *error on bad input.
bool LoadShiftedNav(const std::string& path, const gnss::GnssTime& wanted_start, double duration_s,
                    gnss::EphemerisStore* store, gnss::GnssTime* t_start, int* shift_weeks, std::string* error);

}  // namespace skygvins::sim
