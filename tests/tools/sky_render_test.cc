// Rendered sky images (fixture datasets): Otsu on the image agrees with the ground-truth mask
// (IoU reported per scenario), and the mask agrees with the GNSS ray casting: satellites labelled
// LOS project onto sky pixels, blocked/NLOS ones onto non-sky pixels.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "estimator/camera/camera_model.h"
#include "estimator/common/constants.h"
#include "tools/dataset/dataset.h"

namespace skygvins::dataset {
namespace {

std::unique_ptr<camera::CameraModel> SkyModel(const CameraIntrinsics& K) {
  camera::CameraParams p;
  p.model = camera::CameraModelType::kKannalaBrandt;
  p.width = K.width, p.height = K.height, p.fx = K.fx, p.fy = K.fy, p.cx = K.cx, p.cy = K.cy, p.alpha = K.alpha;
  for (int i = 0; i < 4; ++i) p.dist[i] = K.k[i];
  p.fov_deg = K.fov_deg;
  return camera::MakeCameraModel(p);
}

class SkyFixture : public ::testing::TestWithParam<std::string> {};

// Otsu's threshold on the grey image after a 5x5 mean blur (the paper's pipeline), inside the
// lens circle; sky = bright. The sky module's own segmentation replaces this once it is on main.
TEST_P(SkyFixture, OtsuAgreesWithGroundTruthMask) {
  Dataset d;
  std::string err;
  ASSERT_TRUE(LoadDataset(std::string(SKYGVINS_BINARY_DIR) + "/testdata/" + GetParam(), &d, &err)) << err;
  ASSERT_EQ(d.sky_images.size(), 61u);
  double iou_sum = 0, iou_built_sum = 0;
  int n = 0, n_built = 0;
  for (size_t k = 0; k < d.sky_images.size(); k += 5) {
    cv::Mat img, gt, grey, blur, seg;
    ASSERT_TRUE(ReadPng(d.sky_images[k].path, true, &img, &err)) << err;
    ASSERT_TRUE(ReadPng(d.sky_masks[k].path, false, &gt, &err)) << err;
    ASSERT_EQ(img.cols, 1280);
    ASSERT_EQ(img.rows, 1024);
    cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
    cv::blur(grey, blur, cv::Size(5, 5));
    // Lens circle: pixels that are not pure black in the raw image.
    cv::Mat valid = grey > 0;
    cv::Mat inside;
    blur.copyTo(inside, valid);
    cv::Mat vals;
    inside.reshape(1, 1).copyTo(vals);
    std::vector<uint8_t> pix;
    for (int i = 0; i < blur.rows; ++i)
      for (int j = 0; j < blur.cols; ++j)
        if (valid.at<uint8_t>(i, j)) pix.push_back(blur.at<uint8_t>(i, j));
    cv::Mat pm(1, static_cast<int>(pix.size()), CV_8U, pix.data());
    cv::Mat dummy;
    const double thr = cv::threshold(pm, dummy, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    seg = (blur > thr) & valid;
    const double inter = cv::countNonZero(seg & gt), uni = cv::countNonZero(seg | gt);
    const double iou = uni > 0 ? inter / uni : 1.0;
    iou_sum += iou;
    ++n;
    // Frames with at least 10 % non-sky inside the lens: where a global threshold has two classes.
    if (cv::countNonZero(valid & ~gt) > 0.1 * cv::countNonZero(valid)) {
      iou_built_sum += iou;
      ++n_built;
    }
  }
  const double iou = iou_sum / n;
  std::printf("sky IoU (Otsu, grey, 5x5 mean) %s: %.3f over %d images; %.3f over the %d with >= 10%% non-sky\n",
              GetParam().c_str(), iou, n, n_built ? iou_built_sum / n_built : 0.0, n_built);
  RecordProperty("otsu_iou", std::to_string(iou));
  // A nearly all-sky image has one class only, and Otsu splits the sky gradient in two (the known
  // weakness of a global threshold in the open), hence the lower bound over all frames.
  EXPECT_GT(iou, 0.6);
  if (n_built > 0) {
    EXPECT_GT(iou_built_sum / n_built, 0.85);
  }
}

TEST_P(SkyFixture, MaskAgreesWithGnssLineOfSight) {
  Dataset d;
  std::string err;
  ASSERT_TRUE(LoadDataset(std::string(SKYGVINS_BINARY_DIR) + "/testdata/" + GetParam(), &d, &err)) << err;
  auto model = SkyModel(d.info.sky.intrinsics);
  ASSERT_TRUE(model);
  std::map<TimeNs, const StampedPose*> gt;
  for (const auto& p : d.groundtruth) gt[p.t_ns] = &p;
  std::map<TimeNs, std::string> masks;
  for (const auto& m : d.sky_masks) masks[m.t_ns] = m.path;
  int agree = 0, total = 0, los = 0;
  TimeNs cur = -1;
  cv::Mat mask;
  for (const auto& r : d.gnss_truth) {
    auto it = masks.find(r.t_ns);
    if (it == masks.end() || r.el_deg < 5) continue;
    if (r.t_ns != cur) {
      ASSERT_TRUE(ReadPng(it->second, false, &mask, &err)) << err;
      cur = r.t_ns;
    }
    const StampedPose* p = gt.at(r.t_ns);
    const double az = r.az_deg * kDegToRad, el = r.el_deg * kDegToRad;
    const Eigen::Vector3d e_w(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
    const Eigen::Matrix3d R_w_c = p->q.toRotationMatrix() * d.info.sky.T_b_c.linear();
    Eigen::Vector2d uv;
    if (!model->Project(R_w_c.transpose() * e_w, &uv) || !model->InImage(uv)) continue;
    const bool sky = mask.at<uint8_t>(static_cast<int>(std::lround(uv.y())), static_cast<int>(std::lround(uv.x()))) > 0;
    const bool is_los = r.label == SignalLabel::kLos;
    // NLOS means the direct path is blocked; BLOCKED too (or its weak reflection was lost).
    const bool direct_blocked = r.label == SignalLabel::kNlos || (r.label == SignalLabel::kBlocked && r.extra_delay_m == 0);
    if (!is_los && !direct_blocked) continue;
    agree += (sky == is_los);
    los += is_los;
    ++total;
  }
  ASSERT_GT(total, 200);
  const double frac = static_cast<double>(agree) / total;
  std::printf("%s: %d satellite directions, %d LOS, mask agrees with ray casting for %.1f%%\n", GetParam().c_str(),
              total, los, 100 * frac);
  // Disagreement only at object edges (antenna and camera are 0.2 m apart, pixels are ~0.1 deg).
  EXPECT_GT(frac, 0.97);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, SkyFixture, ::testing::Values("street01", "street02", "street03", "bridge01"));

}  // namespace
}  // namespace skygvins::dataset
