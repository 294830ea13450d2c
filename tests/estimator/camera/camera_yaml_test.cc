#include "estimator/camera/camera_yaml.h"

#include <sstream>

#include <gtest/gtest.h>

namespace skygvins::camera {
namespace {

bool Parse(const std::string& text, CameraParams* p, std::string* err) {
  std::istringstream in(text);
  return ParseCameraYaml(in, p, err, "cam.yaml");
}

TEST(CameraYaml, ReadsKalibrEquidistantCamchain) {
  const std::string text =
      "cam0:\n"
      "  T_cam_imu:\n"
      "  - [1, 0, 0, 0]\n  - [0, 1, 0, 0]\n  - [0, 0, 1, 0]\n  - [0, 0, 0, 1]\n"
      "  cam_overlaps: []\n"
      "  camera_model: pinhole\n"
      "  distortion_coeffs: [-0.057964, -0.026466, 0.011980, -0.003041]\n"
      "  distortion_model: equidistant\n"
      "  intrinsics: [542.993, 541.388, 629.003, 503.718]\n"
      "  resolution: [1280, 1024]\n"
      "  rostopic: /camera/sky/image_raw\n";
  CameraParams p;
  std::string err;
  ASSERT_TRUE(Parse(text, &p, &err)) << err;
  EXPECT_EQ(p.model, CameraModelType::kKannalaBrandt);
  EXPECT_EQ(p.width, 1280);
  EXPECT_EQ(p.height, 1024);
  EXPECT_DOUBLE_EQ(p.fx, 542.993);
  EXPECT_DOUBLE_EQ(p.cy, 503.718);
  EXPECT_DOUBLE_EQ(p.dist[3], -0.003041);
}

TEST(CameraYaml, ReadsCamodocalKannalaBrandtWithOpenCvHeader) {
  const std::string text =
      "%YAML:1.0\n"
      "---\n"
      "model_type: KANNALA_BRANDT\n"
      "camera_name: camera\n"
      "image_width: 1280\n"
      "image_height: 1024\n"
      "projection_parameters:\n"
      "   k2: -0.057964\n   k3: -0.026466\n   k4: 0.011980\n   k5: -0.003041\n"
      "   mu: 542.993\n   mv: 541.388\n   u0: 629.003\n   v0: 503.718\n";
  CameraParams p;
  std::string err;
  ASSERT_TRUE(Parse(text, &p, &err)) << err;
  EXPECT_DOUBLE_EQ(p.dist[0], -0.057964);  // camodocal k2 is cv::fisheye k1
  EXPECT_DOUBLE_EQ(p.fx, 542.993);
}

TEST(CameraYaml, WriteThenReadIsExact) {
  for (CameraParams p : {ReferenceSkyFisheye(), CameraParams{}}) {
    if (p.width == 0) {
      p.model = CameraModelType::kPinholeRadtan;
      p.width = 752;
      p.height = 480;
      p.fx = 458.654;
      p.fy = 457.296;
      p.cx = 367.215;
      p.cy = 248.375;
      p.alpha = 1.0 / 3.0;
      p.dist = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05, 1e-7};
    }
    std::ostringstream out;
    WriteCameraYaml(p, out);
    CameraParams q;
    std::string err;
    ASSERT_TRUE(Parse(out.str(), &q, &err)) << err << "\n" << out.str();
    EXPECT_EQ(q.model, p.model);
    EXPECT_EQ(q.width, p.width);
    EXPECT_EQ(q.height, p.height);
    EXPECT_EQ(q.fx, p.fx);
    EXPECT_EQ(q.fy, p.fy);
    EXPECT_EQ(q.cx, p.cx);
    EXPECT_EQ(q.cy, p.cy);
    EXPECT_EQ(q.alpha, p.alpha);
    EXPECT_EQ(q.fov_deg, p.fov_deg);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(q.dist[i], p.dist[i]);
  }
}

TEST(CameraYaml, ErrorsNameTheLineAndKey) {
  CameraParams p;
  std::string err;
  const std::string base = "model_type: PINHOLE\nimage_width: 640\nimage_height: 480\n";
  EXPECT_FALSE(Parse(base + "fx: 500\nfy: 500\ncx: 320\ncy: 240\nk1: 0\nk2: 0\np1: 0\np2: 0\nfocal: 3\n", &p, &err));
  EXPECT_EQ(err, "cam.yaml:12: unknown key 'focal'");
  EXPECT_FALSE(Parse(base + "fx: abc\nfy: 500\ncx: 320\ncy: 240\nk1: 0\nk2: 0\np1: 0\np2: 0\n", &p, &err));
  EXPECT_EQ(err, "cam.yaml:4: key 'fx': expected a number, got 'abc'");
  EXPECT_FALSE(Parse(base + "fx: 500\nfy: 500\ncx: 320\ncy: 240\nk1: 0\nk2: 0\np1: 0\n", &p, &err));
  EXPECT_NE(err.find("missing key 'p2'"), std::string::npos) << err;
  EXPECT_FALSE(Parse(base + "fx: 500\nfy: 500\ncx: 320\ncy: 240\nk1: 0\nk2: 0\np1: 0\np2: 0\nk4: 1\n", &p, &err));
  EXPECT_NE(err.find("cam.yaml:12: key 'k4' does not belong"), std::string::npos) << err;
  EXPECT_FALSE(Parse(base + "fx: -5\nfy: 500\ncx: 320\ncy: 240\nk1: 0\nk2: 0\np1: 0\np2: 0\n", &p, &err));
  EXPECT_NE(err.find("fx and fy must be positive"), std::string::npos) << err;
  EXPECT_FALSE(Parse("model_type: [unclosed\n", &p, &err));
  EXPECT_EQ(err.rfind("cam.yaml:", 0), 0u) << err;
  EXPECT_FALSE(Parse("cam0:\n  camera_model: omni\n  intrinsics: [1, 1, 1, 1, 1]\n  resolution: [2, 2]\n", &p, &err));
  EXPECT_NE(err.find("cam.yaml:2: camera_model 'omni' is not supported"), std::string::npos) << err;
  EXPECT_FALSE(Parse("- 1\n- 2\n", &p, &err));
  EXPECT_FALSE(Parse("", &p, &err));
}

}  // namespace
}  // namespace skygvins::camera
