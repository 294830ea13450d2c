#pragma once
// "key=value" overrides of the image front end's options (vio::FrontEndOptions), shared by the
// bench/vio_images tools.
#include <cmath>
#include <cstdlib>
#include <string>

#include "estimator/vio/vio_options.h"

namespace skygvins::vio_images {

// One "key=value" override; false with *error naming the key.
inline bool ApplyFrontEnd(const std::string& kv, vio::FrontEndOptions* fe, std::string* error) {
  const size_t eq = kv.find('=');
  char* end = nullptr;
  const double v = eq == std::string::npos ? 0.0 : std::strtod(kv.c_str() + eq + 1, &end);
  if (eq == std::string::npos || end == kv.c_str() + eq + 1 || *end != '\0' || !std::isfinite(v)) {
    *error = "--front-end '" + kv + "': expected key=number";
    return false;
  }
  const std::string key = kv.substr(0, eq);
  if (key == "max_features") fe->max_features = static_cast<int>(v);
  else if (key == "min_distance_px") fe->min_distance_px = v;
  else if (key == "ransac_threshold_px") fe->ransac_threshold_px = v;
  else if (key == "klt_window") fe->klt_window = static_cast<int>(v);
  else if (key == "klt_pyramid_levels") fe->klt_pyramid_levels = static_cast<int>(v);
  else if (key == "corner_quality") fe->corner_quality = v;
  else if (key == "reference_mode") fe->reference_mode = static_cast<int>(v);
  else if (key == "reference_patch_px") fe->reference_patch_px = static_cast<int>(v);
  else if (key == "reference_max_age") fe->reference_max_age = static_cast<int>(v);
  else if (key == "reference_max_scale") fe->reference_max_scale = v;
  else if (key == "reference_min_zncc") fe->reference_min_zncc = v;
  else if (key == "reference_max_correction_px") fe->reference_max_correction_px = v;
  else if (key == "subpixel_corners") fe->subpixel_corners = v != 0;
  else if (key == "reference_drop_failed") fe->reference_drop_failed = v != 0;
  else if (key == "epipolar_span_frames") fe->epipolar_span_frames = static_cast<int>(v);
  else if (key == "epipolar_threshold_px") fe->epipolar_threshold_px = v;
  else {
    *error = "--front-end: unknown key '" + key + "'";
    return false;
  }
  return true;
}

}  // namespace skygvins::vio_images
