#include "tools/dataset/tracks_csv.h"

#include <cstdio>
#include <fstream>
#include <ostream>

#include "tools/dataset/csv_util.h"

namespace skygvins::dataset {
namespace {

bool Fail(std::string* error, const std::string& msg) {
  if (error) *error = msg;
  return false;
}

CsvRowFn TrackRowReader(std::vector<FeatureObs>* out) {
  return [out](const std::vector<std::string_view>& f) -> std::string {
    if (auto bad = CheckColumnCount(f, 4, "timestamp,track_id,u,v"); !bad.empty()) return bad;
    FeatureObs o;
    if (!ParseInt64(f[0], &o.t_ns) || o.t_ns < 0) return "column timestamp: not an integer ns";
    if (!ParseInt64(f[1], &o.track_id) || o.track_id < 0) return "column track_id: not a non-negative integer";
    if (!ParseDouble(f[2], &o.u)) return "column u: not a finite number";
    if (!ParseDouble(f[3], &o.v)) return "column v: not a finite number";
    if (!out->empty() && o.t_ns < out->back().t_ns)
      return "column timestamp: decreasing (rows must be grouped by frame)";
    out->push_back(o);
    return {};
  };
}

}  // namespace

bool ParseTracksCsv(std::istream& in, const std::string& source, std::vector<FeatureObs>* out, std::string* error) {
  out->clear();
  return ReadCsvRows(in, source, ',', TrackRowReader(out), error);
}

bool ReadTracksCsv(const std::string& path, std::vector<FeatureObs>* out, std::string* error) {
  out->clear();
  return ReadCsvFile(path, ',', TrackRowReader(out), error);
}

void WriteTracksCsvHeader(std::ostream& out) { out << "#timestamp [ns],track_id,u [px],v [px]\n"; }

void WriteTracksCsvRow(std::ostream& out, const FeatureObs& o) {
  char buf[128];
  std::snprintf(buf, sizeof(buf), "%lld,%lld,%.4f,%.4f\n", static_cast<long long>(o.t_ns),
                static_cast<long long>(o.track_id), o.u, o.v);
  out << buf;
}

bool ReadLandmarksCsv(const std::string& path, std::vector<Landmark>* out, std::string* error) {
  out->clear();
  return ReadCsvFile(
      path, ',',
      [out](const std::vector<std::string_view>& f) -> std::string {
        Landmark l;
        double x, y, z;
        if (f.size() != 4 || !ParseInt64(f[0], &l.id) || !ParseDouble(f[1], &x) || !ParseDouble(f[2], &y) ||
            !ParseDouble(f[3], &z))
          return "expected landmark_id,x,y,z";
        l.p_w = Eigen::Vector3d(x, y, z);
        out->push_back(l);
        return {};
      },
      error);
}

bool WriteLandmarksCsv(const std::string& path, const std::vector<Landmark>& lms, std::string* error) {
  std::ofstream f(path, std::ios::binary);
  f << "#landmark_id,x [m],y [m],z [m]\n";
  char buf[128];
  for (const auto& l : lms) {
    std::snprintf(buf, sizeof(buf), "%lld,%.6f,%.6f,%.6f\n", static_cast<long long>(l.id), l.p_w.x(), l.p_w.y(),
                  l.p_w.z());
    f << buf;
  }
  if (!f) return Fail(error, path + ": write failed");
  return true;
}

bool ReadTrackLandmarksCsv(const std::string& path, std::vector<TrackLandmark>* out, std::string* error) {
  out->clear();
  return ReadCsvFile(
      path, ',',
      [out](const std::vector<std::string_view>& f) -> std::string {
        TrackLandmark t;
        if (f.size() != 2 || !ParseInt64(f[0], &t.track_id) || !ParseInt64(f[1], &t.landmark_id))
          return "expected track_id,landmark_id";
        out->push_back(t);
        return {};
      },
      error);
}

bool WriteTrackLandmarksCsv(const std::string& path, const std::vector<TrackLandmark>& v, std::string* error) {
  std::ofstream f(path, std::ios::binary);
  f << "#track_id,landmark_id\n";
  for (const auto& t : v) f << t.track_id << ',' << t.landmark_id << '\n';
  if (!f) return Fail(error, path + ": write failed");
  return true;
}

}  // namespace skygvins::dataset
