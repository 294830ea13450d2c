#include "tools/dataset/camera_params.h"

namespace skygvins::dataset {

bool ToCameraParams(const CameraIntrinsics& in, camera::CameraParams* out, std::string* why) {
  if (in.model == "kannala_brandt") {
    out->model = camera::CameraModelType::kKannalaBrandt;
  } else if (in.model == "pinhole") {
    out->model = camera::CameraModelType::kPinholeRadtan;
  } else {
    *why = "camera model '" + in.model + "' not supported";
    return false;
  }
  out->width = in.width;
  out->height = in.height;
  out->fx = in.fx;
  out->fy = in.fy;
  out->cx = in.cx;
  out->cy = in.cy;
  out->alpha = in.alpha;
  out->dist = {in.k[0], in.k[1], in.k[2], in.k[3], 0.0};
  out->fov_deg = in.fov_deg;
  return out->IsValid(why);
}

}  // namespace skygvins::dataset
