#include "estimator/vio/camera_adapter.h"

namespace skygvins::vio {
namespace {

class ModelProjection final : public CameraProjection {
 public:
  explicit ModelProjection(std::shared_ptr<const camera::CameraModel> m) : m_(std::move(m)) {}
  bool Lift(const Eigen::Vector2d& px, Eigen::Vector3d* ray_c) const override {
    return m_->Unproject(px, ray_c);
  }
  bool Project(const Eigen::Vector3d& p_c, Eigen::Vector2d* px) const override {
    return m_->Project(p_c, px);
  }
  int width() const override { return m_->width(); }
  int height() const override { return m_->height(); }

 private:
  std::shared_ptr<const camera::CameraModel> m_;
};

}  // namespace

std::shared_ptr<CameraProjection> MakeCameraProjection(std::shared_ptr<const camera::CameraModel> model) {
  if (!model) return nullptr;
  return std::make_shared<ModelProjection>(std::move(model));
}

}  // namespace skygvins::vio
