#pragma once
// What the VIO front end needs from a camera model: pixel <-> normalized plane.
// estimator/camera models are wrapped by MakeCameraProjection (camera_adapter.h).
#include <Eigen/Core>

namespace skygvins::vio {

class CameraProjection {
 public:
  virtual ~CameraProjection() = default;
  // Undistorts a pixel to a bearing in the camera frame (any positive z scale).
  virtual bool Lift(const Eigen::Vector2d& px, Eigen::Vector3d* ray_c) const = 0;
  // Projects a point in the camera frame to pixels; false if behind or outside the model.
  virtual bool Project(const Eigen::Vector3d& p_c, Eigen::Vector2d* px) const = 0;
  virtual int width() const = 0;
  virtual int height() const = 0;
};

// An ideal pinhole camera (no distortion), used by tests and as a fallback.
class PinholeProjection final : public CameraProjection {
 public:
  PinholeProjection(double fx, double fy, double cx, double cy, int width, int height)
      : fx_(fx), fy_(fy), cx_(cx), cy_(cy), w_(width), h_(height) {}
  bool Lift(const Eigen::Vector2d& px, Eigen::Vector3d* ray_c) const override {
    *ray_c = Eigen::Vector3d((px.x() - cx_) / fx_, (px.y() - cy_) / fy_, 1.0);
    return true;
  }
  bool Project(const Eigen::Vector3d& p_c, Eigen::Vector2d* px) const override {
    if (!(p_c.z() > 1e-6)) return false;
    *px = Eigen::Vector2d(fx_ * p_c.x() / p_c.z() + cx_, fy_ * p_c.y() / p_c.z() + cy_);
    return true;
  }
  int width() const override { return w_; }
  int height() const override { return h_; }

 private:
  double fx_, fy_, cx_, cy_;
  int w_, h_;
};

}  // namespace skygvins::vio
