#pragma once
// RINEX observation reader: versions 2.10/2.11 and 3.0x (any observation-type order, e.g.
// Septentrio/gfzrnx "all C, then D, L, S"). Epochs stream one at a time from a std::istream.
// RINEX 2 types are mapped to RINEX 3 signal codes: C1->1C, P1->1W (GLONASS 1P), L1/D1/S1->1C,
// C2->2C (GPS 2X), P2->2W (GLONASS 2P), L2/D2/S2->2W (GLONASS 2P), band 5/6/7/8 -> 'X' attribute.
// Epoch flags 2-5 (events, header records inside the data) are skipped after their records are read;
// flag 6 (cycle-slip records) too. Malformed input fails with file:line and the field name.
#include <istream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimator/gnss/gnss_time.h"
#include "estimator/gnss/observation.h"
#include "estimator/gnss/read_error.h"

namespace skygvins::gnss {

struct RinexObsHeader {
  double version = 0.0;
  char file_system = 'M';  // 'G', 'R', 'E', 'C', 'M' ...
  std::string marker_name;
  std::string receiver_type;
  std::string antenna_type;
  bool has_approx_position = false;
  Eigen::Vector3d approx_p_ecef = Eigen::Vector3d::Zero();
  Eigen::Vector3d antenna_delta_hen = Eigen::Vector3d::Zero();  // height, east, north (m)
  // Observation types per system letter, as RINEX 3 three-character codes ("C1C", "L2W", ...).
  std::map<char, std::vector<std::string>> obs_types;
  double interval_s = 0.0;
  TimeSystem time_system = TimeSystem::kGpst;
  bool has_first_obs = false;
  GnssTime first_obs;
  std::map<int, int> glonass_freq_channel;  // slot -> k, from GLONASS SLOT / FRQ #
  int leap_seconds = -1;
};

class RinexObsReader {
 public:
  RinexObsReader(std::istream& in, std::string source_name);
  ~RinexObsReader();
  // Reads the header; must be called once before Next().
  bool ReadHeader(ReadError* err);
  const RinexObsHeader& header() const;
  // Reads the next observation epoch. Returns false at the end of the input (err->message empty)
  // or on malformed input (err filled; a truncated last epoch is an error, never a silent skip).
  bool Next(ObsEpoch* epoch, ReadError* err);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Whole-file convenience: header and every epoch.
bool ReadRinexObs(std::istream& in, const std::string& source_name, RinexObsHeader* header,
                  std::vector<ObsEpoch>* epochs, ReadError* err);

}  // namespace skygvins::gnss
