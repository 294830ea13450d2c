#include "estimator/camera/camera_model.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

namespace skygvins::camera {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// A 190-deg equidistant-like lens whose polynomial stays monotonic well past 95 deg.
CameraParams Synthetic190() {
  CameraParams p;
  p.model = CameraModelType::kKannalaBrandt;
  p.width = 1280;
  p.height = 1024;
  p.fx = 330.5;
  p.fy = 329.1;
  p.cx = 641.2;
  p.cy = 509.7;
  p.alpha = 0.0013;
  p.dist = {-0.0123, 0.0031, -0.00062, 0.000041, 0.0};
  p.fov_deg = 190.0;
  return p;
}

Eigen::Vector3d Dir(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

TEST(KannalaBrandt, DefaultsAndReferenceLensValidate) {
  std::string why;
  EXPECT_TRUE(ReferenceSkyFisheye().IsValid(&why)) << why;
  EXPECT_TRUE(Synthetic190().IsValid(&why)) << why;
  CameraParams bad = Synthetic190();
  bad.fx = -1.0;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("fx"), std::string::npos);
  bad = Synthetic190();
  bad.dist[1] = std::nan("");
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_EQ(MakeCameraModel(bad, &why), nullptr);
  EXPECT_NE(why.find("not finite"), std::string::npos);
}

TEST(KannalaBrandt, ValidPastNinetyDegrees) {
  const KannalaBrandtCamera cam(Synthetic190());
  EXPECT_NEAR(cam.MaxIncidenceRad(), 95.0 * kDeg, 1e-12);
  Eigen::Vector2d uv;
  EXPECT_TRUE(cam.Project(Dir(94.0 * kDeg, 0.3), &uv));    // below the camera's equator plane
  EXPECT_FALSE(cam.Project(Dir(96.0 * kDeg, 0.3), &uv));   // outside the lens
  EXPECT_FALSE(cam.Project(Eigen::Vector3d(0, 0, -1), &uv));
  EXPECT_FALSE(cam.Project(Eigen::Vector3d(0, 0, 0), &uv));
  EXPECT_FALSE(cam.Project(Eigen::Vector3d(std::nan(""), 0, 1), &uv));
}

TEST(KannalaBrandt, RoundTripToOneNanoOverWholeFov) {
  for (const CameraParams& p : {Synthetic190(), ReferenceSkyFisheye()}) {
    const KannalaBrandtCamera cam(p);
    const double tmax = cam.MaxIncidenceRad();
    double worst_ray = 0.0, worst_px = 0.0;
    for (int i = 0; i <= 400; ++i) {
      const double theta = tmax * i / 400.0;
      for (int j = 0; j < 72; ++j) {
        const Eigen::Vector3d d = Dir(theta, 2.0 * kPi * j / 72.0);
        Eigen::Vector2d uv, uv2;
        Eigen::Vector3d ray;
        ASSERT_TRUE(cam.Project(d * 7.3, &uv)) << theta;
        ASSERT_TRUE(cam.Unproject(uv, &ray)) << theta;
        ASSERT_TRUE(cam.Project(ray, &uv2));
        worst_ray = std::max(worst_ray, (ray - d).norm());
        worst_px = std::max(worst_px, (uv2 - uv).norm());
        EXPECT_NEAR(ray.norm(), 1.0, 1e-12);
      }
    }
    EXPECT_LT(worst_ray, 1e-9);
    EXPECT_LT(worst_px, 1e-9);
  }
}

TEST(KannalaBrandt, UnprojectRejectsPixelsOutsideTheLensCircle) {
  const KannalaBrandtCamera cam(ReferenceSkyFisheye());
  Eigen::Vector3d ray;
  EXPECT_FALSE(cam.Unproject({0.0, 0.0}, &ray));  // image corner is beyond theta_d max of this lens
  EXPECT_TRUE(cam.Unproject({629.0, 503.0}, &ray));
  EXPECT_FALSE(cam.Unproject({std::nan(""), 3.0}, &ray));
}

TEST(KannalaBrandt, ZenithLandsOnPrincipalPoint) {
  const KannalaBrandtCamera cam(ReferenceSkyFisheye());
  Eigen::Vector2d uv;
  ASSERT_TRUE(cam.Project({0.0, 0.0, 20e6}, &uv));
  EXPECT_DOUBLE_EQ(uv.x(), 629.003);
  EXPECT_DOUBLE_EQ(uv.y(), 503.718);
  Eigen::Vector3d ray;
  ASSERT_TRUE(cam.Unproject(uv, &ray));
  EXPECT_NEAR((ray - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-15);
}

TEST(KannalaBrandt, AgreesWithOpenCvFisheyeProjectPoints) {
  const CameraParams p = Synthetic190();
  const KannalaBrandtCamera cam(p);
  std::vector<cv::Point3d> pts;
  for (double theta = 0.0; theta < 89.0 * kDeg; theta += 1.7 * kDeg)
    for (double phi = 0.05; phi < 2 * kPi; phi += 0.37) {
      const Eigen::Vector3d d = Dir(theta, phi) * (1.0 + theta);
      pts.emplace_back(d.x(), d.y(), d.z());
    }
  cv::Matx33d K(p.fx, 0, p.cx, 0, p.fy, p.cy, 0, 0, 1);
  cv::Vec4d D(p.dist[0], p.dist[1], p.dist[2], p.dist[3]);
  std::vector<cv::Point2d> cv_uv;
  cv::fisheye::projectPoints(pts, cv_uv, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, p.alpha);
  ASSERT_EQ(cv_uv.size(), pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(cam.Project({pts[i].x, pts[i].y, pts[i].z}, &uv));
    EXPECT_NEAR(uv.x(), cv_uv[i].x, 1e-8);
    EXPECT_NEAR(uv.y(), cv_uv[i].y, 1e-8);
  }
}

template <typename Cam>
void CheckJacobian(const Cam& cam, const Eigen::Vector3d& p) {
  Eigen::Vector2d uv;
  Eigen::Matrix<double, 2, 3> J;
  ASSERT_TRUE(cam.Project(p, &uv, &J));
  for (int k = 0; k < 3; ++k) {
    const double h = 1e-6 * std::max(1.0, p.norm());
    Eigen::Vector3d pp = p, pm = p;
    pp[k] += h;
    pm[k] -= h;
    Eigen::Vector2d up, um;
    ASSERT_TRUE(cam.Project(pp, &up));
    ASSERT_TRUE(cam.Project(pm, &um));
    const Eigen::Vector2d num = (up - um) / (2 * h);
    EXPECT_NEAR(J(0, k), num.x(), 1e-5 * std::max(1.0, std::abs(num.x()))) << p.transpose() << " col " << k;
    EXPECT_NEAR(J(1, k), num.y(), 1e-5 * std::max(1.0, std::abs(num.y()))) << p.transpose() << " col " << k;
  }
}

TEST(KannalaBrandt, JacobianMatchesNumericDifferentiation) {
  const KannalaBrandtCamera cam(Synthetic190());
  for (double theta : {0.1, 20.0, 60.0, 89.0, 91.0, 94.0})
    for (double phi : {0.2, 1.9, 4.0}) CheckJacobian(cam, Dir(theta * kDeg, phi) * 3.0);
}

CameraParams Pinhole() {
  CameraParams p;
  p.model = CameraModelType::kPinholeRadtan;
  p.width = 752;
  p.height = 480;
  p.fx = 458.654;  // EuRoC cam0 (Kalibr calibration shipped with the dataset)
  p.fy = 457.296;
  p.cx = 367.215;
  p.cy = 248.375;
  p.dist = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05, 0.0};
  return p;
}

TEST(PinholeRadtan, AgreesWithOpenCvProjectPointsAndRoundTrips) {
  CameraParams p = Pinhole();
  p.dist[4] = 0.0012;
  const PinholeRadtanCamera cam(p);
  std::vector<cv::Point3d> pts;
  for (double x = -0.7; x <= 0.7; x += 0.07)
    for (double y = -0.45; y <= 0.45; y += 0.05) pts.emplace_back(x * 2.0, y * 2.0, 2.0);
  cv::Matx33d K(p.fx, 0, p.cx, 0, p.fy, p.cy, 0, 0, 1);
  std::vector<double> D = {p.dist[0], p.dist[1], p.dist[2], p.dist[3], p.dist[4]};
  std::vector<cv::Point2d> cv_uv;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, cv_uv);
  for (size_t i = 0; i < pts.size(); ++i) {
    Eigen::Vector2d uv;
    const Eigen::Vector3d P(pts[i].x, pts[i].y, pts[i].z);
    ASSERT_TRUE(cam.Project(P, &uv));
    EXPECT_NEAR(uv.x(), cv_uv[i].x, 1e-8);
    EXPECT_NEAR(uv.y(), cv_uv[i].y, 1e-8);
    Eigen::Vector3d ray;
    ASSERT_TRUE(cam.Unproject(uv, &ray));
    EXPECT_LT((ray - P.normalized()).norm(), 1e-9);
  }
}

TEST(PinholeRadtan, RejectsPointsBehindAndChecksJacobian) {
  const PinholeRadtanCamera cam(Pinhole());
  Eigen::Vector2d uv;
  EXPECT_FALSE(cam.Project({0.1, 0.1, -1.0}, &uv));
  EXPECT_FALSE(cam.Project({0.1, 0.1, 0.0}, &uv));
  for (const Eigen::Vector3d& P : {Eigen::Vector3d(0.3, -0.2, 1.5), Eigen::Vector3d(-0.5, 0.3, 1.0),
                                   Eigen::Vector3d(0.0, 0.0, 4.0)})
    CheckJacobian(cam, P);
  ASSERT_TRUE(cam.Project({0.0, 0.0, 1.0}, &uv));
  EXPECT_TRUE(cam.InImage(uv));
  EXPECT_FALSE(cam.InImage({-0.6, 10.0}));
  EXPECT_FALSE(cam.InImage({10.0, 479.5}));
}

}  // namespace
}  // namespace skygvins::camera
