#pragma once
// Forward-camera images in the EuRoC layout: cam0/data/<t_ns>.png (8-bit grayscale) listed in
// cam0/data.csv as "#timestamp [ns],filename" rows in strictly increasing time.
#include <iosfwd>
#include <string>
#include <vector>

#include "tools/dataset/sky_images.h"

namespace skygvins::dataset {

inline constexpr const char* kForwardImagesDir = "cam0/data";
inline constexpr const char* kForwardImagesCsv = "cam0/data.csv";

void WriteImageListHeader(std::ostream& out);
void WriteImageListRow(std::ostream& out, TimeNs t_ns);  // "<t_ns>,<t_ns>.png"
// Reads the list; each entry's path is image_dir/filename. Rows must be strictly increasing in time,
// the file name must be <timestamp>.png, and the file must exist; errors name source:line.
bool ParseImageList(std::istream& in, const std::string& source, const std::string& image_dir,
                    std::vector<StampedFile>* out, std::string* error);
bool ReadImageList(const std::string& csv_path, const std::string& image_dir, std::vector<StampedFile>* out,
                   std::string* error);

}  // namespace skygvins::dataset
