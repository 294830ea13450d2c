#include "estimator/fusion/sky_gate.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace skygvins::fusion {

bool CopyImage(const ImageView& v, OwnedImage* out) {
  const int ch = v.channels();
  if (!v.data || v.width <= 0 || v.height <= 0 || v.width > 8192 || v.height > 8192 || v.stride_bytes < v.width * ch)
    return false;
  out->t_ns = v.t_ns;
  out->width = v.width;
  out->height = v.height;
  out->channels = ch;
  out->data.resize(static_cast<size_t>(v.width) * v.height * ch);
  for (int y = 0; y < v.height; ++y) {
    const uint8_t* src = v.data + static_cast<size_t>(y) * v.stride_bytes;
    uint8_t* dst = out->data.data() + static_cast<size_t>(y) * v.width * ch;
    if (v.format == PixelFormat::kRgb8) {
      for (int x = 0; x < v.width; ++x) {
        dst[3 * x + 0] = src[3 * x + 2];
        dst[3 * x + 1] = src[3 * x + 1];
        dst[3 * x + 2] = src[3 * x + 0];
      }
    } else {
      std::memcpy(dst, src, static_cast<size_t>(v.width) * ch);
    }
  }
  return true;
}

struct SkyGate::Impl {};

SkyGate::SkyGate(const EstimatorOptions& options) : impl_(std::make_unique<Impl>()), opt_(options) {}
SkyGate::~SkyGate() = default;

void SkyGate::AddImage(OwnedImage image) {
  images_.push_back(std::move(image));
  while (images_.size() > 4) images_.pop_front();
}

void SkyGate::Reset() {
  images_.clear();
  mask_ = Mask{};
}

SkyQuery SkyGate::Query(TimeNs t_ns, const std::optional<Eigen::Quaterniond>& q_enu_sky) {
  SkyQuery q;
  const OwnedImage* best = nullptr;
  TimeNs best_dt = 0;
  for (const OwnedImage& im : images_) {
    const TimeNs dt = std::llabs(im.t_ns - t_ns);
    if (!best || dt < best_dt) {
      best = &im;
      best_dt = dt;
    }
  }
  std::ostringstream os;
  if (!best || NsToSec(best_dt) > opt_.sky.max_image_offset_s) {
    os << "no sky image within " << opt_.sky.max_image_offset_s << " s: elevation mask";
    q.status = os.str();
    return q;
  }
  if (!q_enu_sky) {
    q.status = "sky camera attitude in ENU not known yet (yaw offset not aligned): elevation mask";
    return q;
  }
  q.status = "sky segmentation not integrated in this build: elevation mask";
  return q;
}

}  // namespace skygvins::fusion
