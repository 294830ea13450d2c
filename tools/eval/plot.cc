// PNG plots of an evaluation, drawn with OpenCV (no plotting library needed).
#include <algorithm>
#include <cmath>
#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tools/eval/eval.h"

namespace skygvins::eval {
namespace {

struct Series {
  std::vector<cv::Point2d> pts;
  cv::Scalar color;
  std::string label;
};

// Axis-aligned plot; equal_axes keeps metres square (trajectory view).
cv::Mat Plot(const std::vector<Series>& series, const std::string& title, const std::string& xlabel,
             const std::string& ylabel, bool equal_axes) {
  const int W = 1000, H = 800, L = 90, R = 30, T = 50, B = 70;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& s : series)
    for (const auto& p : s.pts) {
      x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
    }
  if (x0 > x1) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (x1 - x0 < 1e-9) x1 = x0 + 1;
  if (y1 - y0 < 1e-9) y1 = y0 + 1;
  const double pw = W - L - R, ph = H - T - B;
  double sx = pw / (x1 - x0), sy = ph / (y1 - y0);
  if (equal_axes) {
    const double s = std::min(sx, sy);
    const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
    sx = sy = s;
    x0 = cx - pw / (2 * s), x1 = cx + pw / (2 * s), y0 = cy - ph / (2 * s), y1 = cy + ph / (2 * s);
  }
  auto to_px = [&](const cv::Point2d& p) {
    return cv::Point(static_cast<int>(L + (p.x - x0) * sx), static_cast<int>(H - B - (p.y - y0) * sy));
  };
  // Ticks: a "nice" step giving 5-10 ticks.
  auto nice_step = [](double range) {
    const double raw = range / 6, mag = std::pow(10, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 5.0, 10.0})
      if (raw <= m * mag) return m * mag;
    return 10 * mag;
  };
  const cv::Scalar grid(225, 225, 225), black(0, 0, 0);
  const double stx = nice_step(x1 - x0), sty = nice_step(y1 - y0);
  char buf[64];
  for (double x = std::ceil(x0 / stx) * stx; x <= x1; x += stx) {
    const cv::Point a = to_px({x, y0}), b = to_px({x, y1});
    cv::line(img, a, b, grid, 1);
    std::snprintf(buf, sizeof(buf), "%g", std::abs(x) < 1e-12 ? 0.0 : x);
    cv::putText(img, buf, {a.x - 15, H - B + 22}, cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  }
  for (double y = std::ceil(y0 / sty) * sty; y <= y1; y += sty) {
    const cv::Point a = to_px({x0, y}), b = to_px({x1, y});
    cv::line(img, a, b, grid, 1);
    std::snprintf(buf, sizeof(buf), "%g", std::abs(y) < 1e-12 ? 0.0 : y);
    cv::putText(img, buf, {8, a.y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  }
  cv::rectangle(img, {L, T}, {W - R, H - B}, black, 1);
  for (const auto& s : series) {
    std::vector<cv::Point> poly;
    for (const auto& p : s.pts) poly.push_back(to_px(p));
    if (poly.size() >= 2) cv::polylines(img, poly, false, s.color, 2, cv::LINE_AA);
  }
  cv::putText(img, title, {L, 32}, cv::FONT_HERSHEY_SIMPLEX, 0.7, black, 2, cv::LINE_AA);
  cv::putText(img, xlabel, {W / 2 - 40, H - 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, black, 1, cv::LINE_AA);
  cv::putText(img, ylabel, {8, T - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.55, black, 1, cv::LINE_AA);
  int ly = T + 25;
  for (const auto& s : series) {
    cv::line(img, {W - R - 230, ly - 5}, {W - R - 190, ly - 5}, s.color, 3);
    cv::putText(img, s.label, {W - R - 180, ly}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1, cv::LINE_AA);
    ly += 22;
  }
  return img;
}

bool Save(const std::string& path, const cv::Mat& img, std::string* error) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, img);
  } catch (const cv::Exception& e) {
    ok = false;
  }
  if (!ok && error) *error = path + ": cannot write PNG";
  return ok;
}

}  // namespace

bool WritePlots(const EvalResult& r, const std::string& dir, std::string* error) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    if (error) *error = dir + ": cannot create: " + ec.message();
    return false;
  }
  const cv::Scalar gt_color(40, 40, 40), est_color(30, 90, 230), h_color(200, 110, 20), v_color(40, 160, 40);
  Series gxy{{}, gt_color, "ground truth"}, exy{{}, est_color, "estimate"};
  Series gz{{}, gt_color, "ground truth"}, ez{{}, est_color, "estimate"};
  Series eh{{}, h_color, "horizontal"}, ev{{}, v_color, "vertical"};
  if (r.gt_matched.empty()) return true;
  const TimeNs t0 = r.gt_matched.front().t_ns;
  for (size_t i = 0; i < r.gt_matched.size(); ++i) {
    const auto& g = r.gt_matched[i];
    const auto& e = r.est_aligned[i];
    const double t = NsToSec(g.t_ns - t0);
    gxy.pts.push_back({g.p.x(), g.p.y()});
    exy.pts.push_back({e.p.x(), e.p.y()});
    gz.pts.push_back({t, g.p.z()});
    ez.pts.push_back({t, e.p.z()});
    eh.pts.push_back({t, (e.p - g.p).head<2>().norm()});
    ev.pts.push_back({t, std::abs(e.p.z() - g.p.z())});
  }
  if (!Save(dir + "/trajectory_xy.png", Plot({gxy, exy}, "Trajectory (ENU)", "east [m]", "north [m]", true), error))
    return false;
  if (!Save(dir + "/height_time.png", Plot({gz, ez}, "Height over time", "time [s]", "up [m]", false), error))
    return false;
  char title[128];
  std::snprintf(title, sizeof(title), "ATE over time (RMSE %.3f m)", r.ate.rmse);
  return Save(dir + "/error_time.png", Plot({eh, ev}, title, "time [s]", "error [m]", false), error);
}

}  // namespace skygvins::eval
