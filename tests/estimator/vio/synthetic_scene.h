#pragma once
// A synthetic visual-inertial scene for VIO tests: an analytic trajectory (smooth loop with
// height, roll and pitch oscillations), exact IMU from its derivatives, random landmarks on
// "street walls" and ideal (or noisy) pinhole feature tracks.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "estimator/vio/camera_projection.h"
#include "estimator/vio/vio_types.h"

namespace skygvins::vio::testing {

struct TruePose {
  Eigen::Vector3d p;
  Eigen::Matrix3d R;  // body to world
  Eigen::Vector3d v;
};

class SyntheticScene {
 public:
  static constexpr double kGravity = 9.81;
  explicit SyntheticScene(unsigned seed = 7, double speed = 5.0, double radius = 40.0)
      : speed_(speed), radius_(radius) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> ang(0, 2 * M_PI), off(-8.0, 8.0), h(-2.0, 10.0);
    // Landmarks on two rings (walls) inside and outside the circular street.
    for (int i = 0; i < 3000; ++i) {
      const double a = ang(rng);
      const double r = radius_ + (i % 2 ? 10.0 : -10.0) + off(rng) * 0.3;
      landmarks_.emplace_back(r * std::cos(a), r * std::sin(a), h(rng));
    }
  }

  // Analytic trajectory: circle at constant speed plus height / attitude oscillations.
  TruePose Pose(double t) const {
    TruePose s;
    s.p = Position(t);
    s.R = Rotation(t);
    s.v = Velocity(t);
    return s;
  }
  Eigen::Vector3d Position(double t) const {
    const double w = speed_ / radius_;
    return Eigen::Vector3d(radius_ * std::cos(w * t), radius_ * std::sin(w * t),
                           0.5 * std::sin(0.7 * t) + 0.2 * std::sin(2.3 * t));
  }
  Eigen::Vector3d Velocity(double t) const {
    const double w = speed_ / radius_;
    return Eigen::Vector3d(-radius_ * w * std::sin(w * t), radius_ * w * std::cos(w * t),
                           0.35 * std::cos(0.7 * t) + 0.46 * std::cos(2.3 * t));
  }
  Eigen::Vector3d Acceleration(double t) const {
    const double w = speed_ / radius_;
    return Eigen::Vector3d(-radius_ * w * w * std::cos(w * t), -radius_ * w * w * std::sin(w * t),
                           -0.245 * std::sin(0.7 * t) - 1.058 * std::sin(2.3 * t));
  }
  Eigen::Matrix3d Rotation(double t) const {
    const double w = speed_ / radius_;
    const double yaw = w * t + M_PI / 2 + 0.05 * std::sin(1.3 * t);
    const double pitch = 0.05 * std::sin(0.9 * t);
    const double roll = 0.04 * std::sin(1.7 * t + 0.3);
    return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX())).toRotationMatrix();
  }
  // Exact IMU: specific force and body rate from derivatives (central differences, h=1e-4).
  ImuSample Imu(double t, const Eigen::Vector3d& ba = Eigen::Vector3d::Zero(),
                const Eigen::Vector3d& bg = Eigen::Vector3d::Zero()) const {
    const double h = 1e-4;
    const Eigen::Vector3d a = Acceleration(t);
    const Eigen::Matrix3d R = Rotation(t);
    const Eigen::Matrix3d dR = (Rotation(t + h) - Rotation(t - h)) / (2 * h);
    const Eigen::Matrix3d W = R.transpose() * dR;
    ImuSample s;
    s.t_ns = SecToNs(t);
    s.gyr_b = Eigen::Vector3d(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1)) * 0.5 + bg;
    s.acc_b = R.transpose() * (a + Eigen::Vector3d(0, 0, kGravity)) + ba;
    return s;
  }

  // Forward camera: z along body x, x along -body y, y along -body z.
  static Eigen::Quaterniond QBodyCam() {
    Eigen::Matrix3d R;
    R.col(0) = Eigen::Vector3d(0, -1, 0);
    R.col(1) = Eigen::Vector3d(0, 0, -1);
    R.col(2) = Eigen::Vector3d(1, 0, 0);
    return Eigen::Quaterniond(R);
  }
  static Eigen::Vector3d PBodyCam() { return Eigen::Vector3d(0.1, 0.0, 0.05); }
  static PinholeProjection Camera() { return PinholeProjection(460, 460, 320, 240, 640, 480); }

  FeatureFrame Frame(double t, double pixel_sigma = 0.0, std::mt19937* rng = nullptr) const {
    const TruePose s = Pose(t);
    const Eigen::Matrix3d R_w_c = s.R * QBodyCam().toRotationMatrix();
    const Eigen::Vector3d p_w_c = s.p + s.R * PBodyCam();
    const PinholeProjection cam = Camera();
    std::normal_distribution<double> n(0.0, pixel_sigma);
    FeatureFrame f;
    f.t_ns = SecToNs(t);
    for (size_t i = 0; i < landmarks_.size(); ++i) {
      const Eigen::Vector3d pc = R_w_c.transpose() * (landmarks_[i] - p_w_c);
      if (pc.z() < 1.0 || pc.z() > 60.0) continue;
      Eigen::Vector2d px;
      if (!cam.Project(pc, &px)) continue;
      if (px.x() < 0 || px.y() < 0 || px.x() >= cam.width() || px.y() >= cam.height()) continue;
      if (rng && pixel_sigma > 0) px += Eigen::Vector2d(n(*rng), n(*rng));
      f.features.push_back({i + 1, px.x(), px.y()});
    }
    return f;
  }
  const std::vector<Eigen::Vector3d>& landmarks() const { return landmarks_; }
  double speed() const { return speed_; }

 private:
  double speed_, radius_;
  std::vector<Eigen::Vector3d> landmarks_;
};

}  // namespace skygvins::vio::testing
