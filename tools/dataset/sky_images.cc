#include "tools/dataset/sky_images.h"

#include <algorithm>
#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tools/dataset/csv_util.h"

namespace skygvins::dataset {

std::string StampedPngName(TimeNs t_ns) { return std::to_string(t_ns) + ".png"; }

bool ListStampedPngs(const std::string& dir, std::vector<StampedFile>* out, std::string* error) {
  namespace fs = std::filesystem;
  out->clear();
  std::error_code ec;
  if (!fs::exists(dir, ec)) return true;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    int64_t t = 0;
    if (name.size() < 5 || name.substr(name.size() - 4) != ".png" || !ParseInt64(name.substr(0, name.size() - 4), &t) ||
        t < 0) {
      if (error) *error = e.path().string() + ": not named <t_ns>.png";
      return false;
    }
    out->push_back({t, e.path().string()});
  }
  if (ec) {
    if (error) *error = dir + ": " + ec.message();
    return false;
  }
  std::sort(out->begin(), out->end(), [](const StampedFile& a, const StampedFile& b) { return a.t_ns < b.t_ns; });
  return true;
}

bool ReadPng(const std::string& path, bool color, cv::Mat* out, std::string* error) {
  *out = cv::imread(path, color ? cv::IMREAD_COLOR : cv::IMREAD_GRAYSCALE);
  if (out->empty()) {
    if (error) *error = path + ": cannot read as PNG";
    return false;
  }
  return true;
}

bool WritePng(const std::string& path, const cv::Mat& img, std::string* error) {
  // zlib level 1 with the run-length strategy (OpenCV's own default, which setting a level resets to
  // Z_DEFAULT_STRATEGY): string matching gains little on noisy sky images and costs most of the
  // encoding time; masks (long runs) stay small. Deterministic for identical pixels.
  const std::vector<int> params = {cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY,
                                   cv::IMWRITE_PNG_STRATEGY_RLE};
  bool ok = false;
  try {
    ok = cv::imwrite(path, img, params);
  } catch (const cv::Exception& e) {
    if (error) *error = path + ": " + e.what();
    return false;
  }
  if (!ok && error) *error = path + ": write failed";
  return ok;
}

}  // namespace skygvins::dataset
