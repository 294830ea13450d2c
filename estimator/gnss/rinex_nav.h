#pragma once
// RINEX navigation reader: 2.x GPS ('N') and GLONASS ('G') files, 3.0x single-system and mixed
// files with GPS, GLONASS, Galileo and BeiDou (GEO included) records. QZSS, SBAS, IRNSS records are
// read over and counted as ignored. Header iono parameters (ION ALPHA/BETA, IONOSPHERIC CORR
// GPSA/GPSB/BDSA/BDSB) and LEAP SECONDS go into the store. Errors name file:line and the field.
// Record times: GPS/Galileo toc in GPST/GST, BeiDou toc in BDT, GLONASS toc in UTC (all stored as
// GPST instants); toe is resolved to the week nearest toc (no reliance on the week field roll-over).
#include <istream>
#include <string>

#include "estimator/gnss/ephemeris.h"
#include "estimator/gnss/read_error.h"

namespace skygvins::gnss {

struct RinexNavStats {
  double version = 0.0;
  int gps = 0, glonass = 0, galileo = 0, beidou = 0;
  int ignored = 0;  // QZSS, SBAS, IRNSS records (and RINEX 3 records of unknown systems)
};

// Adds every record of the file to *store. Returns false with *err on malformed input.
bool ReadRinexNav(std::istream& in, const std::string& source_name, EphemerisStore* store, ReadError* err,
                  RinexNavStats* stats = nullptr);

}  // namespace skygvins::gnss
