#include "tools/dataset/imu_csv.h"

#include <cstdio>
#include <ostream>

#include "tools/dataset/csv_util.h"

namespace skygvins::dataset {

namespace {

CsvRowFn ImuRowReader(std::vector<ImuSample>* out) {
  return [out](const std::vector<std::string_view>& f) -> std::string {
    static const char* kCols[] = {"timestamp", "w_x", "w_y", "w_z", "a_x", "a_y", "a_z"};
    if (f.size() != 7) return "expected 7 columns, got " + std::to_string(f.size());
    ImuSample s;
    if (!ParseInt64(f[0], &s.t_ns) || s.t_ns < 0) return "column timestamp: not a non-negative integer ns";
    double v[6];
    for (int i = 0; i < 6; ++i)
      if (!ParseDouble(f[i + 1], &v[i])) return std::string("column ") + kCols[i + 1] + ": not a finite number";
    s.gyro_rad_s = Eigen::Vector3d(v[0], v[1], v[2]);
    s.accel_mps2 = Eigen::Vector3d(v[3], v[4], v[5]);
    if (!out->empty() && s.t_ns <= out->back().t_ns) return "column timestamp: not strictly increasing";
    out->push_back(s);
    return {};
  };
}

}  // namespace

bool ParseImuCsv(std::istream& in, const std::string& source, std::vector<ImuSample>* out, std::string* error) {
  out->clear();
  return ReadCsvRows(in, source, ',', ImuRowReader(out), error);
}

bool ReadImuCsv(const std::string& path, std::vector<ImuSample>* out, std::string* error) {
  out->clear();
  return ReadCsvFile(path, ',', ImuRowReader(out), error);
}

void WriteImuCsvHeader(std::ostream& out) {
  out << "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
         "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
}

void WriteImuCsvRow(std::ostream& out, const ImuSample& s) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%lld,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f\n", static_cast<long long>(s.t_ns),
                s.gyro_rad_s.x(), s.gyro_rad_s.y(), s.gyro_rad_s.z(), s.accel_mps2.x(), s.accel_mps2.y(),
                s.accel_mps2.z());
  out << buf;
}

}  // namespace skygvins::dataset
