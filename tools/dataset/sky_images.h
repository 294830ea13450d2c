#pragma once
// Image folders named by timestamp: sky/<t_ns>.png (8-bit BGR fisheye image) and
// sky_gt/<t_ns>.png (8-bit mask: 255 sky, 0 not sky, 0 also outside the fisheye circle).
#include <string>
#include <vector>

#include "estimator/common/time.h"

namespace cv {
class Mat;
}

namespace skygvins::dataset {

struct StampedFile {
  TimeNs t_ns = 0;
  std::string path;
};

// Lists "<digits>.png" in dir, sorted by time. A missing folder yields an empty list and true;
// any other file name in the folder is an error naming it.
bool ListStampedPngs(const std::string& dir, std::vector<StampedFile>* out, std::string* error);
std::string StampedPngName(TimeNs t_ns);  // "<t_ns>.png"

// Reads a PNG (color: 3-channel BGR; !color: 1-channel). Errors name the file.
bool ReadPng(const std::string& path, bool color, cv::Mat* out, std::string* error);
// Writes with fixed PNG settings so the bytes are reproducible.
bool WritePng(const std::string& path, const cv::Mat& img, std::string* error);

}  // namespace skygvins::dataset
