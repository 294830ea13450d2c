#pragma once
// GNSS truth written by the simulator (proto/dataset.md):
//  gnss_truth.csv, one row per satellite above the horizon and epoch:
//    timestamp [ns],sat,label,az_deg,el_deg,range_m,extra_delay_m,cn0_dbhz,iono_m,tropo_m
//    label: LOS (direct path), NLOS (received only via a facade reflection; extra_delay_m > 0),
//           BLOCKED (no usable path: not in the observation file).
//    range_m: true geometric range of the direct path (receive-time antenna to transmit-time
//             satellite, Earth rotation included); iono_m/tropo_m: L1 delays that were applied.
//  gnss_clock_truth.csv: timestamp [ns],bias_G_m,bias_R_m,bias_E_m,bias_C_m,drift_mps
//    (receiver clock bias per constellation times c, and its drift times c).
#include <array>
#include <iosfwd>
#include <string>
#include <vector>

#include "estimator/common/sat_id.h"
#include "estimator/common/time.h"

namespace skygvins::dataset {

enum class SignalLabel { kLos, kNlos, kBlocked };
const char* SignalLabelName(SignalLabel l);

struct GnssTruthRow {
  TimeNs t_ns = 0;
  SatId sat;
  SignalLabel label = SignalLabel::kLos;
  double az_deg = 0, el_deg = 0;
  double range_m = 0;
  double extra_delay_m = 0;
  double cn0_dbhz = 0;
  double iono_m = 0, tropo_m = 0;
};

struct GnssClockTruthRow {
  TimeNs t_ns = 0;
  std::array<double, 4> bias_m{};  // G R E C
  double drift_mps = 0;
};

bool ParseGnssTruthCsv(std::istream& in, const std::string& source, std::vector<GnssTruthRow>* out,
                       std::string* error);
bool ReadGnssTruthCsv(const std::string& path, std::vector<GnssTruthRow>* out, std::string* error);
void WriteGnssTruthHeader(std::ostream& out);
void WriteGnssTruthRow(std::ostream& out, const GnssTruthRow& r);

bool ReadGnssClockTruthCsv(const std::string& path, std::vector<GnssClockTruthRow>* out, std::string* error);
void WriteGnssClockTruthHeader(std::ostream& out);
void WriteGnssClockTruthRow(std::ostream& out, const GnssClockTruthRow& r);

}  // namespace skygvins::dataset
