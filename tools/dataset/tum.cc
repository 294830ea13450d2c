#include "tools/dataset/tum.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <ostream>

#include "tools/dataset/csv_util.h"

namespace skygvins::dataset {

bool ParseTum(std::istream& in, const std::string& source, std::vector<StampedPose>* out, std::string* error) {
  LineReader lr(in, source);
  std::string line;
  out->clear();
  static const char* kCols[] = {"t", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  while (lr.Next(&line)) {
    auto f = SplitFields(line, line.find(',') != std::string::npos ? ',' : ' ');
    if (f.size() != 8) {
      if (error) *error = lr.Where() + ": expected 8 columns (t tx ty tz qx qy qz qw), got " + std::to_string(f.size());
      return false;
    }
    StampedPose p;
    if (!ParseSecondsToNs(f[0], &p.t_ns)) {
      if (error) *error = lr.Where() + ": column t: not a time in seconds";
      return false;
    }
    double v[7];
    for (int i = 0; i < 7; ++i) {
      if (!ParseDouble(f[i + 1], &v[i])) {
        if (error) *error = lr.Where() + ": column " + kCols[i + 1] + ": not a finite number";
        return false;
      }
    }
    p.p = Eigen::Vector3d(v[0], v[1], v[2]);
    p.q = Eigen::Quaterniond(v[6], v[3], v[4], v[5]);
    if (std::abs(p.q.norm() - 1.0) > 1e-3) {
      if (error) *error = lr.Where() + ": quaternion norm " + std::to_string(p.q.norm()) + " is not 1";
      return false;
    }
    p.q.normalize();
    if (!out->empty() && p.t_ns <= out->back().t_ns) {
      if (error) *error = lr.Where() + ": column t: not strictly increasing";
      return false;
    }
    out->push_back(p);
  }
  return true;
}

bool ReadTum(const std::string& path, std::vector<StampedPose>* out, std::string* error) {
  std::ifstream f(path);
  if (!f) {
    if (error) *error = path + ": cannot open";
    return false;
  }
  return ParseTum(f, path, out, error);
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
