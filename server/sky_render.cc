#include "server/sky_render.h"

#include <cmath>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace skygvins::server {

bool RenderSkyPng(const SkyFrame& frame, const api::SatelliteList& sats, std::string* png, std::string* error) {
  if (!frame.image) {
    *error = "no sky image received yet";
    return false;
  }
  const auto& img = *frame.image;
  const int w = static_cast<int>(img.width()), h = static_cast<int>(img.height());
  const bool mono = img.encoding().to_string() == "mono8";
  cv::Mat src(h, w, mono ? CV_8UC1 : CV_8UC3, const_cast<uint8_t*>(img.pixels().data()), img.step());
  cv::Mat bgr;
  if (mono) cv::cvtColor(src, bgr, cv::COLOR_GRAY2BGR);
  else if (img.encoding().to_string() == "rgb8") cv::cvtColor(src, bgr, cv::COLOR_RGB2BGR);
  else bgr = src.clone();
  if (frame.mask_width == w && frame.mask_height == h && frame.mask.size() == static_cast<size_t>(w) * h) {
    // Non-sky pixels blended towards dark blue so the sky region stands out.
    for (int y = 0; y < h; ++y) {
      const uint8_t* m = frame.mask.data() + static_cast<size_t>(y) * w;
      cv::Vec3b* p = bgr.ptr<cv::Vec3b>(y);
      for (int x = 0; x < w; ++x) {
        if (m[x] == 0) p[x] = cv::Vec3b(static_cast<uint8_t>(p[x][0] / 2 + 80), static_cast<uint8_t>(p[x][1] / 3), static_cast<uint8_t>(p[x][2] / 3));
      }
    }
  }
  const int r = std::max(6, w / 90);
  for (const auto& s : sats.satellites) {
    if (!s.in_image || !std::isfinite(s.u_px) || !std::isfinite(s.v_px)) continue;
    const cv::Scalar color = s.verdict == "LOS" ? cv::Scalar(0, 220, 0) : s.verdict == "NLOS" ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 220, 255);
    const cv::Point c(static_cast<int>(std::lround(s.u_px)), static_cast<int>(std::lround(s.v_px)));
    cv::circle(bgr, c, r, color, s.used ? -1 : 2, cv::LINE_AA);
    cv::putText(bgr, s.sat, c + cv::Point(r + 2, -r), cv::FONT_HERSHEY_SIMPLEX, std::max(0.4, w / 1600.0), color, 1, cv::LINE_AA);
  }
  std::string legend = "LOS green  NLOS red  UNKNOWN yellow  (filled = used)";
  if (!frame.mask_valid) legend += "  mask invalid: " + frame.mask_reason;
  cv::putText(bgr, legend, cv::Point(10, h - 12), cv::FONT_HERSHEY_SIMPLEX, std::max(0.4, w / 2000.0), cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  std::vector<uint8_t> buf;
  if (!cv::imencode(".png", bgr, buf, {cv::IMWRITE_PNG_COMPRESSION, 1})) {
    *error = "PNG encoding failed";
    return false;
  }
  png->assign(buf.begin(), buf.end());
  return true;
}

}  // namespace skygvins::server
