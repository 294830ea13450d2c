#include "tools/dataset/tum.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <ostream>

#include "tools/dataset/csv_util.h"

namespace skygvins::dataset {

namespace {

CsvRowFn TumRowReader(std::vector<StampedPose>* out) {
  return [out](const std::vector<std::string_view>& f) -> std::string {
    static const char* kCols[] = {"t", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
    if (auto bad = CheckColumnCount(f, 8, "t tx ty tz qx qy qz qw"); !bad.empty()) return bad;
    StampedPose p;
    if (!ParseSecondsToNs(f[0], &p.t_ns)) return "column t: not a time in seconds";
    double v[7];
    for (int i = 0; i < 7; ++i)
      if (!ParseDouble(f[i + 1], &v[i])) return std::string("column ") + kCols[i + 1] + ": not a finite number";
    p.p = Eigen::Vector3d(v[0], v[1], v[2]);
    p.q = Eigen::Quaterniond(v[6], v[3], v[4], v[5]);
    if (std::abs(p.q.norm() - 1.0) > 1e-3) return "quaternion norm " + std::to_string(p.q.norm()) + " is not 1";
    p.q.normalize();
    if (!out->empty() && p.t_ns <= out->back().t_ns) return "column t: not strictly increasing";
    out->push_back(p);
    return {};
  };
}

}  // namespace

bool ParseTum(std::istream& in, const std::string& source, std::vector<StampedPose>* out, std::string* error) {
  out->clear();
  return ReadCsvRows(in, source, 0, TumRowReader(out), error);
}

bool ReadTum(const std::string& path, std::vector<StampedPose>* out, std::string* error) {
  out->clear();
  return ReadCsvFile(path, 0, TumRowReader(out), error);
}

void WriteTumRow(std::ostream& out, const StampedPose& p) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%s %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", NsToSecondsText(p.t_ns).c_str(), p.p.x(),
                p.p.y(), p.p.z(), p.q.x(), p.q.y(), p.q.z(), p.q.w());
  out << buf;
}

bool WriteTum(const std::string& path, const std::vector<StampedPose>& poses, std::string* error) {
  std::ofstream f(path, std::ios::binary);
  f << "# timestamp tx ty tz qx qy qz qw\n";
  for (const auto& p : poses) WriteTumRow(f, p);
  if (!f) {
    if (error) *error = path + ": write failed";
    return false;
  }
  return true;
}

}  // namespace skygvins::dataset
