// Rendered sky images (fixture datasets): the sky module's segmentation agrees with the ground-truth mask
// (IoU reported per scenario), and the mask agrees with the GNSS ray casting: satellites labelled
// LOS project onto sky pixels, blocked/NLOS ones onto non-sky pixels.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "estimator/camera/camera_model.h"
#include "estimator/common/constants.h"
#include "estimator/sky/segmentation.h"
#include "estimator/sky/valid_region.h"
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

// The sky module's segmentation (estimator/sky) on the rendered images against the ground-truth
// masks, inside the lens' valid region: the paper's Otsu pipeline and our best method, IoU reported.
TEST_P(SkyFixture, SegmentationAgreesWithGroundTruthMask) {
  Dataset d;
  std::string err;
  ASSERT_TRUE(LoadDataset(std::string(SKYGVINS_BINARY_DIR) + "/testdata/" + GetParam(), &d, &err)) << err;
  ASSERT_EQ(d.sky_images.size(), 61u);
  auto model = SkyModel(d.info.sky.intrinsics);
  ASSERT_TRUE(model);
  const sky::ValidRegion region = sky::ValidRegion::FromCamera(*model);
  for (const auto method : {sky::SegmentationMethod::kOtsu, sky::kBestSegmentationMethod}) {
    sky::SegmentationOptions opt;
    opt.method = method;
    double iou_sum = 0, iou_built_sum = 0;
    int n = 0, n_built = 0, n_flagged = 0;
    for (size_t k = 0; k < d.sky_images.size(); k += 5) {
      cv::Mat img, gt;
      ASSERT_TRUE(ReadPng(d.sky_images[k].path, true, &img, &err)) << err;
      ASSERT_TRUE(ReadPng(d.sky_masks[k].path, false, &gt, &err)) << err;
      ASSERT_EQ(img.cols, 1280);
      ASSERT_EQ(img.rows, 1024);
      const sky::ImageView view{img.cols, img.rows, sky::PixelFormat::kBgr8, img.step, img.data};
      sky::SegmentationResult res;
      sky::Segment(view, region, opt, nullptr, nullptr, &res);
      sky::Mask truth;
      truth.Reset(gt.cols, gt.rows);
      for (int y = 0; y < gt.rows; ++y) std::memcpy(truth.row(y), gt.ptr<uint8_t>(y), gt.cols);
      if (!res.ok()) {
        // Flagged (e.g. IMPLAUSIBLE_SKY_FRACTION on a nearly all-sky open-road frame): never
        // silently trusted. The flag must be justified by the truth: such frames are > 90 % sky.
        size_t sky_px = 0;
        for (int y = 0; y < gt.rows; ++y)
          for (int x = region.rows[y].begin; x < region.rows[y].end; ++x) sky_px += truth.at(x, y) > 0;
        EXPECT_GT(static_cast<double>(sky_px) / region.Area(), 0.9) << res.reason;
        ++n_flagged;
        continue;
      }
      const double iou = sky::SkyIou(res.sky, truth, region);
      iou_sum += iou;
      ++n;
      // Frames with at least 10 % non-sky in the region: where a global threshold has two classes.
      size_t non_sky = 0;
      for (int y = 0; y < gt.rows; ++y)
        for (int x = region.rows[y].begin; x < region.rows[y].end; ++x) non_sky += truth.at(x, y) == 0;
      if (non_sky > 0.1 * region.Area()) {
        iou_built_sum += iou;
        ++n_built;
      }
    }
    const double iou = n ? iou_sum / n : 0.0, iou_built = n_built ? iou_built_sum / n_built : 0.0;
    std::printf("sky IoU %-6s %s: %.3f over %d images (%d flagged degenerate); %.3f over the %d with >= 10%% non-sky\n",
                sky::SegmentationMethodName(method), GetParam().c_str(), iou, n, n_flagged, iou_built, n_built);
    RecordProperty(std::string("iou_") + sky::SegmentationMethodName(method), std::to_string(iou));
    EXPECT_EQ(n + n_flagged, 13);
    if (n == 0) continue;  // every frame flagged (checked above): nothing to score
    // Nearly all-sky frames have one class only and a global threshold splits the sky gradient
    // in two (its known weakness in the open), hence the weaker bound over all frames.
    EXPECT_GT(iou, 0.6);
    if (n_built > 0) {
      EXPECT_GT(iou_built, 0.85);
    }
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
