#pragma once
// One dataset folder (layout in proto/dataset.md) loaded with every reader of this library.
// RINEX files are only located here; parse them with estimator/gnss's RINEX readers.
#include <string>
#include <vector>

#include "tools/dataset/dataset_info.h"
#include "tools/dataset/forward_images.h"
#include "tools/dataset/gnss_truth.h"
#include "tools/dataset/imu_csv.h"
#include "tools/dataset/sky_images.h"
#include "tools/dataset/tracks_csv.h"
#include "tools/dataset/tum.h"

namespace skygvins::dataset {

// Fixed file names inside a dataset folder.
inline constexpr const char* kInfoFile = "dataset.yaml";
inline constexpr const char* kImuFile = "imu.csv";
inline constexpr const char* kGroundTruthFile = "groundtruth.tum";
inline constexpr const char* kTracksFile = "cam0/tracks.csv";
inline constexpr const char* kLandmarksFile = "cam0/landmarks.csv";
inline constexpr const char* kTrackLandmarksFile = "cam0/track_landmarks.csv";
inline constexpr const char* kSkyDir = "sky";
inline constexpr const char* kSkyGtDir = "sky_gt";
inline constexpr const char* kGnssTruthFile = "gnss_truth.csv";
inline constexpr const char* kGnssClockTruthFile = "gnss_clock_truth.csv";

struct Dataset {
  std::string dir;
  DatasetInfo info;
  std::vector<ImuSample> imu;
  std::vector<StampedPose> groundtruth;
  std::vector<FeatureObs> tracks;
  std::vector<StampedFile> forward_images;  // cam0/data/<t_ns>.png when cameras.forward.images (read with ReadPng)
  std::vector<StampedFile> sky_images;  // paths only; read with ReadPng
  std::vector<StampedFile> sky_masks;
  std::vector<GnssTruthRow> gnss_truth;
  std::string obs_path, nav_path;  // empty when GNSS is disabled
};

struct LoadOptions {
  bool truth = true;  // also read groundtruth.tum and gnss_truth.csv
};

// Reads dataset.yaml and every enabled stream; errors name the file and line.
bool LoadDataset(const std::string& dir, Dataset* out, std::string* error, const LoadOptions& opt = {});

}  // namespace skygvins::dataset
