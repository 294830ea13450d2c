#pragma once
// Camera projection models behind one small interface:
//   KannalaBrandtCamera  - fisheye, paper eqs. 13-16 with theta = atan2(r, z) so it stays valid
//                          past 90 deg of incidence (190 deg lenses); matches cv::fisheye.
//   PinholeRadtanCamera  - pinhole with radial-tangential distortion; matches cv::projectPoints.
// Points are in the camera frame (x right, y down, z forward/optical axis). Pixels: (u, v) with
// (0, 0) the centre of the top-left pixel, as OpenCV.
#include <memory>
#include <string>

#include <Eigen/Core>

#include "estimator/camera/camera_params.h"

namespace skygvins::camera {

class CameraModel {
 public:
  virtual ~CameraModel() = default;

  const CameraParams& params() const { return params_; }
  int width() const { return params_.width; }
  int height() const { return params_.height; }

  // Projects p_c to a pixel. Returns false (and leaves *uv untouched) when the direction is outside
  // the model's valid domain (behind a pinhole, beyond the fisheye's maximum incidence angle,
  // non-finite). The pixel may still lie outside the image: see InImage. J (optional) = d uv / d p_c.
  virtual bool Project(const Eigen::Vector3d& p_c, Eigen::Vector2d* uv,
                       Eigen::Matrix<double, 2, 3>* J = nullptr) const = 0;

  // Unit-norm ray through pixel uv. Returns false if no valid direction maps to uv.
  virtual bool Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* ray_c) const = 0;

  // Largest incidence angle (from the optical axis) the model accepts, radians.
  virtual double MaxIncidenceRad() const = 0;

  // Pixel inside the image rectangle [-0.5, w-0.5) x [-0.5, h-0.5).
  bool InImage(const Eigen::Vector2d& uv) const;

 protected:
  explicit CameraModel(const CameraParams& p) : params_(p) {}
  CameraParams params_;
};

class KannalaBrandtCamera final : public CameraModel {
 public:
  // p.model must be kKannalaBrandt and p.IsValid(); use MakeCameraModel for checked construction.
  explicit KannalaBrandtCamera(const CameraParams& p);
  bool Project(const Eigen::Vector3d& p_c, Eigen::Vector2d* uv,
               Eigen::Matrix<double, 2, 3>* J = nullptr) const override;
  bool Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* ray_c) const override;
  double MaxIncidenceRad() const override { return theta_max_; }

  // theta_d(theta) = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8) (eq. 14).
  double DistortTheta(double theta) const;
  // Inverse of DistortTheta on [0, MaxIncidenceRad()]; false if theta_d is beyond the range.
  bool UndistortTheta(double theta_d, double* theta) const;

 private:
  double theta_max_ = 0.0;
  double theta_d_max_ = 0.0;
};

class PinholeRadtanCamera final : public CameraModel {
 public:
  explicit PinholeRadtanCamera(const CameraParams& p);
  bool Project(const Eigen::Vector3d& p_c, Eigen::Vector2d* uv,
               Eigen::Matrix<double, 2, 3>* J = nullptr) const override;
  bool Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* ray_c) const override;
  double MaxIncidenceRad() const override { return theta_max_; }

  // Normalised undistorted (x, y) -> distorted (x', y'); J (optional) = d(x',y')/d(x,y).
  Eigen::Vector2d Distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* J = nullptr) const;

 private:
  double theta_max_ = 0.0;
};

// Validated construction: nullptr and *error set (naming the field) if params are unusable.
std::unique_ptr<CameraModel> MakeCameraModel(const CameraParams& p, std::string* error = nullptr);

// Largest theta in (0, pi] up to which theta_d(theta) of the KB polynomial increases with a slope
// of at least 0.01 (so its inverse is well conditioned). 90.0 deg for the reference lens.
double KannalaBrandtMonotonicLimit(const std::array<double, 5>& dist);

}  // namespace skygvins::camera
