#include "tools/dataset/dataset.h"

#include <filesystem>

namespace skygvins::dataset {

bool LoadDataset(const std::string& dir, Dataset* out, std::string* error, const LoadOptions& opt) {
  namespace fs = std::filesystem;
  Dataset d;
  d.dir = dir;
  const auto path = [&](const char* f) { return (fs::path(dir) / f).string(); };
  if (!ReadDatasetInfo(path(kInfoFile), &d.info, error)) return false;
  if (!ReadImuCsv(path(kImuFile), &d.imu, error)) return false;
  if (d.info.forward.enabled && !ReadTracksCsv(path(kTracksFile), &d.tracks, error)) return false;
  if (d.info.forward.enabled && d.info.forward.images &&
      !ReadImageList(path(kForwardImagesCsv), path(kForwardImagesDir), &d.forward_images, error))
    return false;
  if (d.info.sky.enabled) {
    if (!ListStampedPngs(path(kSkyDir), &d.sky_images, error)) return false;
    if (!ListStampedPngs(path(kSkyGtDir), &d.sky_masks, error)) return false;
  }
  if (d.info.gnss.enabled) {
    d.obs_path = (fs::path(dir) / d.info.gnss.obs_file).string();
    d.nav_path = (fs::path(dir) / d.info.gnss.nav_file).string();
    for (const auto& p : {d.obs_path, d.nav_path}) {
      if (!fs::exists(p)) {
        if (error) *error = p + ": missing (named in " + path(kInfoFile) + ")";
        return false;
      }
    }
  }
  if (opt.truth) {
    if (!ReadTum(path(kGroundTruthFile), &d.groundtruth, error)) return false;
    if (d.info.gnss.enabled && !ReadGnssTruthCsv(path(kGnssTruthFile), &d.gnss_truth, error)) return false;
  }
  *out = std::move(d);
  return true;
}

}  // namespace skygvins::dataset
