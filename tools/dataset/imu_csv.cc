#include "tools/dataset/imu_csv.h"

#include <cstdio>
#include <fstream>
#include <ostream>

#include "tools/dataset/csv_util.h"

namespace skygvins::dataset {

bool ParseImuCsv(std::istream& in, const std::string& source, std::vector<ImuSample>* out, std::string* error) {
  LineReader lr(in, source);
  std::string line;
  out->clear();
  static const char* kCols[] = {"timestamp", "w_x", "w_y", "w_z", "a_x", "a_y", "a_z"};
  while (lr.Next(&line)) {
    auto f = SplitFields(line, ',');
    if (f.size() != 7) {
      if (error) *error = lr.Where() + ": expected 7 columns, got " + std::to_string(f.size());
      return false;
    }
    ImuSample s;
    if (!ParseInt64(f[0], &s.t_ns) || s.t_ns < 0) {
      if (error) *error = lr.Where() + ": column timestamp: not a non-negative integer ns";
      return false;
    }
    double v[6];
    for (int i = 0; i < 6; ++i) {
      if (!ParseDouble(f[i + 1], &v[i])) {
        if (error) *error = lr.Where() + ": column " + kCols[i + 1] + ": not a finite number";
        return false;
      }
    }
    s.gyro_rad_s = Eigen::Vector3d(v[0], v[1], v[2]);
    s.accel_mps2 = Eigen::Vector3d(v[3], v[4], v[5]);
    if (!out->empty() && s.t_ns <= out->back().t_ns) {
      if (error) *error = lr.Where() + ": column timestamp: not strictly increasing";
      return false;
    }
    out->push_back(s);
  }
  return true;
}

bool ReadImuCsv(const std::string& path, std::vector<ImuSample>* out, std::string* error) {
  std::ifstream f(path);
  if (!f) {
    if (error) *error = path + ": cannot open";
    return false;
  }
  return ParseImuCsv(f, path, out, error);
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
