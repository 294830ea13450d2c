#include "tools/dataset/forward_images.h"

#include <filesystem>
#include <fstream>
#include <ostream>

#include "tools/dataset/csv_util.h"

namespace skygvins::dataset {
namespace {

CsvRowFn ImageRowReader(const std::string& dir, std::vector<StampedFile>* out) {
  return [dir, out](const std::vector<std::string_view>& f) -> std::string {
    if (auto bad = CheckColumnCount(f, 2, "timestamp,filename"); !bad.empty()) return bad;
    int64_t t = 0;
    if (!ParseInt64(f[0], &t) || t < 0) return "column timestamp: not a non-negative integer ns";
    if (!out->empty() && t <= out->back().t_ns) return "column timestamp: not strictly increasing";
    if (f[1] != StampedPngName(t)) return "column filename: '" + std::string(f[1]) + "' is not <timestamp>.png";
    const std::string path = (std::filesystem::path(dir) / std::string(f[1])).string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) return "column filename: " + path + " does not exist";
    out->push_back({t, path});
    return {};
  };
}

}  // namespace

void WriteImageListHeader(std::ostream& out) { out << "#timestamp [ns],filename\n"; }

void WriteImageListRow(std::ostream& out, TimeNs t_ns) { out << t_ns << ',' << StampedPngName(t_ns) << '\n'; }

bool ParseImageList(std::istream& in, const std::string& source, const std::string& image_dir,
                    std::vector<StampedFile>* out, std::string* error) {
  out->clear();
  return ReadCsvRows(in, source, ',', ImageRowReader(image_dir, out), error);
}

bool ReadImageList(const std::string& csv_path, const std::string& image_dir, std::vector<StampedFile>* out,
                   std::string* error) {
  out->clear();
  return ReadCsvFile(csv_path, ',', ImageRowReader(image_dir, out), error);
}

}  // namespace skygvins::dataset
