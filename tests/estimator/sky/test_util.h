#pragma once
// Shared helpers of the sky tests: real labelled images from ../shared/data/sky_fisheye_masks.
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "estimator/sky/image.h"

namespace skygvins::sky::testing {

inline std::string SkyDataDir() { return std::string(SKYGVINS_SHARED_DATA_DIR) + "/sky_fisheye_masks"; }

struct LabelledImage {
  std::string name;
  cv::Mat bgr;
  cv::Mat mask;
};

// Every labelled pair, sorted by name; empty if the shared data folder is missing.
inline std::vector<LabelledImage> LoadLabelled() {
  namespace fs = std::filesystem;
  std::vector<LabelledImage> out;
  const fs::path raw = fs::path(SkyDataDir()) / "raw_images";
  if (!fs::exists(raw)) return out;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(raw)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    LabelledImage li;
    li.name = f.stem().string();
    li.bgr = cv::imread(f.string(), cv::IMREAD_COLOR);
    li.mask = cv::imread((fs::path(SkyDataDir()) / "mask_images" / (li.name + ".png")).string(), cv::IMREAD_GRAYSCALE);
    if (!li.bgr.empty() && !li.mask.empty()) out.push_back(std::move(li));
  }
  return out;
}

inline ImageView View(const cv::Mat& m) {
  const PixelFormat f = m.channels() == 1 ? PixelFormat::kGray8 : PixelFormat::kBgr8;
  return {m.cols, m.rows, f, m.step[0], m.data};
}

inline Mask ToMask(const cv::Mat& m) {
  Mask out;
  out.Reset(m.cols, m.rows);
  for (int y = 0; y < m.rows; ++y) std::memcpy(out.row(y), m.ptr(y), static_cast<size_t>(m.cols));
  return out;
}

}  // namespace skygvins::sky::testing
