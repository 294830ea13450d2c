#pragma once
// Forward-camera feature tracks, cam0/tracks.csv: one row per observation,
//   timestamp [ns],track_id,u [px],v [px]
// rows grouped by frame in increasing timestamp; a track id is never reused after the track ends.
// Truth (for tests and evaluation only, not for the estimator):
//   cam0/landmarks.csv        landmark_id,x,y,z            (ENU at the anchor, metres)
//   cam0/track_landmarks.csv  track_id,landmark_id
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimator/common/time.h"

namespace skygvins::dataset {

struct FeatureObs {
  TimeNs t_ns = 0;
  int64_t track_id = 0;
  double u = 0, v = 0;
};

struct Landmark {
  int64_t id = 0;
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
};

struct TrackLandmark {
  int64_t track_id = 0;
  int64_t landmark_id = 0;
};

bool ParseTracksCsv(std::istream& in, const std::string& source, std::vector<FeatureObs>* out, std::string* error);
bool ReadTracksCsv(const std::string& path, std::vector<FeatureObs>* out, std::string* error);
void WriteTracksCsvHeader(std::ostream& out);
void WriteTracksCsvRow(std::ostream& out, const FeatureObs& o);

bool ReadLandmarksCsv(const std::string& path, std::vector<Landmark>* out, std::string* error);
bool WriteLandmarksCsv(const std::string& path, const std::vector<Landmark>& lms, std::string* error);
bool ReadTrackLandmarksCsv(const std::string& path, std::vector<TrackLandmark>* out, std::string* error);
bool WriteTrackLandmarksCsv(const std::string& path, const std::vector<TrackLandmark>& v, std::string* error);

}  // namespace skygvins::dataset
