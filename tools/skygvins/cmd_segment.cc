// `skygvins segment`: sky masks for a folder of fisheye images, and with --masks the paper's
// Table 2 (IoU inside the fisheye circle and mean time per image, per method).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "estimator/camera/camera_yaml.h"
#include "estimator/sky/segmentation.h"
#include "tools/skygvins/command.h"

namespace {

namespace fs = std::filesystem;
using namespace skygvins;

void Usage(FILE* f) {
  std::fprintf(f,
               "usage: skygvins segment --images DIR [--method NAME | --all-methods] [--masks DIR] [--out DIR]\n"
               "                        [--camera FILE] [--blur K]\n"
               "  --method   otsu (default) | otsu-region | local | grabcut | svm | kmeans | skyclf | best\n"
               "  --masks    ground-truth masks (PNG, same file stem, 255 = sky): print IoU per image and method\n"
               "  --out      write one predicted mask PNG per image (255 = sky); with --all-methods, one\n"
               "             sub-folder per method\n"
               "  --camera   camera YAML (Kannala-Brandt / pinhole): the valid region is the lens' image circle;\n"
               "             without it, the circle inscribed in each image\n"
               "  --blur     mean-blur kernel of the paper pipeline (odd, default 5)\n");
}

bool IsImage(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".bmp";
}

struct Cell {
  double iou = -1.0;
  double ms = 0.0;
  std::string status;
};

int Run(int argc, char** argv) {
  std::string images_dir, masks_dir, out_dir, camera_file, method_name = "otsu";
  bool all = false;
  int blur = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string* dst) {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "segment: %s needs a value\n", a.c_str());
        return false;
      }
      *dst = argv[++i];
      return true;
    };
    std::string tmp;
    if (a == "--help" || a == "-h") {
      Usage(stdout);
      return 0;
    } else if (a == "--images") {
      if (!value(&images_dir)) return 2;
    } else if (a == "--masks") {
      if (!value(&masks_dir)) return 2;
    } else if (a == "--out") {
      if (!value(&out_dir)) return 2;
    } else if (a == "--camera") {
      if (!value(&camera_file)) return 2;
    } else if (a == "--method") {
      if (!value(&method_name)) return 2;
    } else if (a == "--all-methods") {
      all = true;
    } else if (a == "--blur") {
      if (!value(&tmp)) return 2;
      blur = std::atoi(tmp.c_str());
    } else {
      std::fprintf(stderr, "segment: unknown option '%s'\n", a.c_str());
      Usage(stderr);
      return 2;
    }
  }
  if (images_dir.empty()) {
    std::fprintf(stderr, "segment: --images DIR is required\n");
    Usage(stderr);
    return 2;
  }
  std::vector<sky::SegmentationMethod> methods;
  if (all) {
    methods = sky::AllSegmentationMethods();
  } else {
    const auto m = sky::ParseSegmentationMethod(method_name);
    if (!m) {
      std::fprintf(stderr, "segment: unknown method '%s'\n", method_name.c_str());
      Usage(stderr);
      return 2;
    }
    methods.push_back(*m);
  }
  sky::SegmentationOptions base;
  base.paper.blur_kernel = blur;
  std::string why;
  if (!base.IsValid(&why)) {
    std::fprintf(stderr, "segment: --blur: %s\n", why.c_str());
    return 2;
  }
  std::unique_ptr<camera::CameraModel> cam;
  if (!camera_file.empty()) {
    std::ifstream in(camera_file);
    if (!in) {
      std::fprintf(stderr, "segment: cannot open camera file %s\n", camera_file.c_str());
      return 1;
    }
    camera::CameraParams cp;
    if (!camera::ParseCameraYaml(in, &cp, &why, camera_file) || !(cam = camera::MakeCameraModel(cp, &why))) {
      std::fprintf(stderr, "segment: %s\n", why.c_str());
      return 1;
    }
  }
  std::error_code ec;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(images_dir, ec))
    if (e.is_regular_file() && IsImage(e.path())) files.push_back(e.path());
  if (ec) {
    std::fprintf(stderr, "segment: cannot list %s: %s\n", images_dir.c_str(), ec.message().c_str());
    return 1;
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::fprintf(stderr, "segment: no images (.png/.jpg) in %s\n", images_dir.c_str());
    return 1;
  }
  if (!out_dir.empty()) fs::create_directories(out_dir, ec);

  std::map<std::string, std::map<sky::SegmentationMethod, Cell>> table;
  for (const fs::path& f : files) {
    const std::string stem = f.stem().string();
    cv::Mat img = cv::imread(f.string(), cv::IMREAD_COLOR);
    if (img.empty()) {
      std::fprintf(stderr, "segment: cannot decode image %s\n", f.c_str());
      return 1;
    }
    sky::ValidRegion region;
    if (cam) {
      if (img.cols != cam->width() || img.rows != cam->height()) {
        std::fprintf(stderr, "segment: %s is %dx%d but the camera %s is %dx%d\n", f.c_str(), img.cols, img.rows,
                     camera_file.c_str(), cam->width(), cam->height());
        return 1;
      }
      region = sky::ValidRegion::FromCamera(*cam);
    } else {
      region = sky::ValidRegion::Inscribed(img.cols, img.rows);
    }
    sky::Mask truth;
    if (!masks_dir.empty()) {
      fs::path mp = fs::path(masks_dir) / (stem + ".png");
      cv::Mat m = cv::imread(mp.string(), cv::IMREAD_GRAYSCALE);
      if (m.empty()) {
        std::fprintf(stderr, "segment: missing or unreadable mask %s for image %s\n", mp.c_str(), f.c_str());
        return 1;
      }
      if (m.cols != img.cols || m.rows != img.rows) {
        std::fprintf(stderr, "segment: mask %s is %dx%d, image is %dx%d\n", mp.c_str(), m.cols, m.rows, img.cols, img.rows);
        return 1;
      }
      truth.Reset(m.cols, m.rows);
      for (int y = 0; y < m.rows; ++y) std::memcpy(truth.row(y), m.ptr(y), static_cast<size_t>(m.cols));
    }
    const sky::ImageView view{img.cols, img.rows, sky::PixelFormat::kBgr8, img.step[0], img.data};
    for (const auto method : methods) {
      sky::SegmentationOptions opt = base;
      opt.method = method;
      sky::SegmentationWorkspace ws;
      sky::SegmentationResult res;
      const auto t0 = std::chrono::steady_clock::now();
      sky::Segment(view, region, opt, nullptr, &ws, &res);
      const auto t1 = std::chrono::steady_clock::now();
      Cell c;
      c.ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
      c.status = sky::MaskStatusName(res.status);
      const bool have_mask = res.sky.width == img.cols && res.sky.height == img.rows &&
                             res.status != sky::MaskStatus::kBadInput;
      if (!res.ok()) std::fprintf(stderr, "segment: %s [%s]: UNKNOWN: %s\n", stem.c_str(), sky::SegmentationMethodName(method), res.reason.c_str());
      if (have_mask && !masks_dir.empty()) c.iou = sky::SkyIou(res.sky, truth, region);
      if (have_mask && !out_dir.empty()) {
        fs::path dir = all ? fs::path(out_dir) / sky::SegmentationMethodName(method) : fs::path(out_dir);
        fs::create_directories(dir, ec);
        const cv::Mat m(res.sky.height, res.sky.width, CV_8UC1, res.sky.data.data());
        const fs::path op = dir / (stem + ".png");
        if (!cv::imwrite(op.string(), m)) {
          std::fprintf(stderr, "segment: cannot write %s\n", op.c_str());
          return 1;
        }
      }
      table[stem][method] = c;
    }
  }
  // Table: one row per image, one column per method; then the paper's Table 2 rows.
  std::printf("%-22s", "image");
  for (auto m : methods) std::printf(" %11s", sky::SegmentationMethodName(m));
  std::printf("\n");
  std::map<sky::SegmentationMethod, std::pair<double, int>> iou_sum;
  std::map<sky::SegmentationMethod, double> ms_sum;
  for (const auto& [stem, row] : table) {
    std::printf("%-22s", stem.c_str());
    for (auto m : methods) {
      const Cell& c = row.at(m);
      if (c.iou >= 0) {
        std::printf(" %10.4f%s", c.iou, c.status == "OK" ? " " : "*");
        iou_sum[m].first += c.iou;
        iou_sum[m].second += 1;
      } else {
        std::printf(" %11s", c.status == "OK" ? "-" : c.status.c_str());
      }
      ms_sum[m] += c.ms;
    }
    std::printf("\n");
  }
  const double n = static_cast<double>(table.size());
  std::printf("\nTable 2 (%zu images, IoU inside the fisheye circle; * = flagged degenerate)\n", table.size());
  std::printf("%-22s", "Method");
  for (auto m : methods) std::printf(" %11s", sky::SegmentationMethodName(m));
  std::printf("\n%-22s", "Time(s)");
  for (auto m : methods) std::printf(" %11.4f", ms_sum[m] / n / 1000.0);
  if (!masks_dir.empty()) {
    std::printf("\n%-22s", "IOU(%)");
    for (auto m : methods)
      std::printf(" %11.4f", iou_sum[m].second ? 100.0 * iou_sum[m].first / iou_sum[m].second : 0.0);
  }
  std::printf("\n");
  return 0;
}

}  // namespace

SKYGVINS_REGISTER_COMMAND(segment, "sky masks of fisheye images; IoU/time table per method (paper Table 2)", Run);
