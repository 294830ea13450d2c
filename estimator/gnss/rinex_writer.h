#pragma once
// RINEX 3.04 writers (observation and navigation) on std::ostream, readable by our readers and by
// RTKLIB (rnx2rtkp). Typical use (a simulator writing a dataset):
//
//   RinexObsHeader h;  h.marker_name = "SIM"; h.approx_p_ecef = p; h.has_approx_position = true;
//   h.obs_types = ObsTypesFromEpochs(epochs);  h.first_obs = epochs.front().time;  h.interval_s = 1.0;
//   WriteRinexObsHeader(out, h);
//   for (const ObsEpoch& e : epochs) WriteRinexObsEpoch(out, h, e);
//
//   WriteRinexNav(nav_out, store);   // every Kepler (G/E/C) and GLONASS record, iono + leap seconds
//
// Observation values: pseudorange m (F14.3), carrier cycles, Doppler Hz, C/N0 dB-Hz; the LLI digit
// is written for carrier phases. Times are written in GPST.
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "estimator/gnss/ephemeris.h"
#include "estimator/gnss/observation.h"
#include "estimator/gnss/rinex_obs.h"

namespace skygvins::gnss {

// Per system, the signal codes seen in the epochs (first-seen order), each expanded to C, L, D, S types.
std::map<char, std::vector<std::string>> ObsTypesFromEpochs(const std::vector<ObsEpoch>& epochs);

// Writes a RINEX 3.04 header. Uses marker_name, receiver/antenna types, approx position, antenna
// delta, obs_types (required), interval_s, first_obs and glonass_freq_channel. The version field of
// `h` is ignored (always 3.04).
void WriteRinexObsHeader(std::ostream& out, const RinexObsHeader& h);
// Writes one epoch; signals whose type is not in h.obs_types are not written.
void WriteRinexObsEpoch(std::ostream& out, const RinexObsHeader& h, const ObsEpoch& epoch);

struct RinexNavWriteOptions {
  std::string program = "skygvins";
  bool write_gps = true, write_glonass = true, write_galileo = true, write_beidou = true;
};
// Writes a RINEX 3.04 mixed navigation file with every record of the store.
void WriteRinexNav(std::ostream& out, const EphemerisStore& store, const RinexNavWriteOptions& opt = {});
void WriteRinexNavHeader(std::ostream& out, const EphemerisStore& store, const RinexNavWriteOptions& opt = {});
void WriteRinexNavRecord(std::ostream& out, const KeplerEphemeris& eph);
void WriteRinexNavRecord(std::ostream& out, const GlonassEphemeris& eph);

}  // namespace skygvins::gnss
