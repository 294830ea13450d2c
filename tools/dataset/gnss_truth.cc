#include "tools/dataset/gnss_truth.h"

#include <cstdio>
#include <ostream>

#include "tools/dataset/csv_util.h"

namespace skygvins::dataset {

const char* SignalLabelName(SignalLabel l) {
  switch (l) {
    case SignalLabel::kLos: return "LOS";
    case SignalLabel::kNlos: return "NLOS";
    case SignalLabel::kBlocked: return "BLOCKED";
  }
  return "?";
}

namespace {

CsvRowFn TruthRowReader(std::vector<GnssTruthRow>* out) {
  return [out](const std::vector<std::string_view>& f) -> std::string {
    static const char* kCols[] = {"az_deg", "el_deg", "range_m", "extra_delay_m", "cn0_dbhz", "iono_m", "tropo_m"};
    if (f.size() != 10) return "expected 10 columns, got " + std::to_string(f.size());
    GnssTruthRow r;
    if (!ParseInt64(f[0], &r.t_ns)) return "column timestamp: not an integer ns";
    auto sat = SatId::Parse(f[1]);
    if (!sat) return "column sat: '" + std::string(f[1]) + "' is not a satellite id";
    r.sat = *sat;
    if (f[2] == "LOS") r.label = SignalLabel::kLos;
    else if (f[2] == "NLOS") r.label = SignalLabel::kNlos;
    else if (f[2] == "BLOCKED") r.label = SignalLabel::kBlocked;
    else return "column label: '" + std::string(f[2]) + "' is not LOS/NLOS/BLOCKED";
    double* dst[] = {&r.az_deg, &r.el_deg, &r.range_m, &r.extra_delay_m, &r.cn0_dbhz, &r.iono_m, &r.tropo_m};
    for (int i = 0; i < 7; ++i)
      if (!ParseDouble(f[3 + i], dst[i])) return std::string("column ") + kCols[i] + ": not a number";
    out->push_back(r);
    return {};
  };
}

CsvRowFn ClockRowReader(std::vector<GnssClockTruthRow>* out) {
  return [out](const std::vector<std::string_view>& f) -> std::string {
    GnssClockTruthRow r;
    bool ok = f.size() == 6 && ParseInt64(f[0], &r.t_ns);
    for (int i = 0; ok && i < 4; ++i) ok = ParseDouble(f[1 + i], &r.bias_m[i]);
    ok = ok && ParseDouble(f[5], &r.drift_mps);
    if (!ok) return "expected timestamp,bias_G_m,bias_R_m,bias_E_m,bias_C_m,drift_mps";
    out->push_back(r);
    return {};
  };
}

}  // namespace

bool ParseGnssTruthCsv(std::istream& in, const std::string& source, std::vector<GnssTruthRow>* out,
                       std::string* error) {
  out->clear();
  return ReadCsvRows(in, source, ',', TruthRowReader(out), error);
}

bool ReadGnssTruthCsv(const std::string& path, std::vector<GnssTruthRow>* out, std::string* error) {
  out->clear();
  return ReadCsvFile(path, ',', TruthRowReader(out), error);
}

void WriteGnssTruthHeader(std::ostream& out) {
  out << "#timestamp [ns],sat,label,az_deg,el_deg,range_m,extra_delay_m,cn0_dbhz,iono_m,tropo_m\n";
}

void WriteGnssTruthRow(std::ostream& out, const GnssTruthRow& r) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%lld,%s,%s,%.4f,%.4f,%.4f,%.4f,%.2f,%.4f,%.4f\n", static_cast<long long>(r.t_ns),
                r.sat.ToString().c_str(), SignalLabelName(r.label), r.az_deg, r.el_deg, r.range_m, r.extra_delay_m,
                r.cn0_dbhz, r.iono_m, r.tropo_m);
  out << buf;
}

bool ReadGnssClockTruthCsv(const std::string& path, std::vector<GnssClockTruthRow>* out, std::string* error) {
  out->clear();
  return ReadCsvFile(path, ',', ClockRowReader(out), error);
}

void WriteGnssClockTruthHeader(std::ostream& out) {
  out << "#timestamp [ns],bias_G_m,bias_R_m,bias_E_m,bias_C_m,drift_mps\n";
}

void WriteGnssClockTruthRow(std::ostream& out, const GnssClockTruthRow& r) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%lld,%.4f,%.4f,%.4f,%.4f,%.5f\n", static_cast<long long>(r.t_ns), r.bias_m[0],
                r.bias_m[1], r.bias_m[2], r.bias_m[3], r.drift_mps);
  out << buf;
}

}  // namespace skygvins::dataset
