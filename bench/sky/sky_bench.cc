// sky_bench: speed of the sky pipeline on a 1280x1024 colour image (the reference 190 deg lens).
//   BM_PaperPipelineOurs    grey + 5x5 mean blur + Otsu + circle mask (our fused pass) with the
//                           degenerate-image checks, then back-projection of 40 satellites
//   BM_PaperPipelineOpenCV  the same steps from OpenCV calls (cvtColor, blur, threshold OTSU,
//                           bitwise_and), then the same back-projection
//   BM_BestMethod           our skyclf cascade (1/4-scale features and two perceptrons, full-resolution
//                           refinement in the uncertain band) with the degenerate checks, + back-projection
// Single core: OpenCV is limited to one thread. Compare the two pipelines as a ratio in one run:
//   build/bench/sky/sky_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <cmath>
#include <filesystem>
#include <numbers>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "estimator/common/geodesy.h"
#include "estimator/sky/backprojection.h"
#include "estimator/sky/segmentation.h"

namespace {

using namespace skygvins;

struct Fixture {
  std::unique_ptr<camera::CameraModel> cam = camera::MakeCameraModel(camera::ReferenceSkyFisheye());
  sky::ValidRegion region = sky::ValidRegion::FromCamera(*cam);
  cv::Mat region_mask;
  cv::Mat bgr;
  std::vector<sky::SatelliteInput> sats;
  Eigen::Vector3d rcv;
  sky::SkyCameraPose pose;

  Fixture() {
    const sky::Mask rm = region.ToMask();
    region_mask = cv::Mat(rm.height, rm.width, CV_8UC1, const_cast<uint8_t*>(rm.data.data())).clone();
    // A real urban fisheye frame (scaled to 1280x1024) if the shared data is there, else a synthetic one.
    const std::string real = std::string(SKYGVINS_SHARED_DATA_DIR) + "/sky_fisheye_masks/raw_images/280457_img_roi.jpg";
    cv::Mat img = std::filesystem::exists(real) ? cv::imread(real, cv::IMREAD_COLOR) : cv::Mat();
    if (img.empty()) {
      img = cv::Mat(1024, 1280, CV_8UC3);
      cv::RNG rng(1);
      rng.fill(img, cv::RNG::UNIFORM, 0, 60);
      cv::circle(img, {640, 512}, 380, cv::Scalar(235, 205, 170), cv::FILLED);
      cv::rectangle(img, {900, 0}, {1280, 1024}, cv::Scalar(90, 110, 120), cv::FILLED);
    }
    cv::resize(img, bgr, cv::Size(1280, 1024), 0, 0, cv::INTER_LINEAR);
    const Lla anchor{31.0256 * std::numbers::pi / 180.0, 121.4337 * std::numbers::pi / 180.0, 12.0};
    pose.anchor_ecef = LlaToEcef(anchor);
    rcv = pose.anchor_ecef;
    const Eigen::Matrix3d R_ecef_enu = RotEnuFromEcef(anchor.lat_rad, anchor.lon_rad).transpose();
    for (int i = 0; i < 40; ++i) {  // 40 satellites spread over the sky
      const double az = 2.0 * std::numbers::pi * ((i * 0.618034) - std::floor(i * 0.618034));
      const double el = (5.0 + 85.0 * (i % 10) / 9.0) * std::numbers::pi / 180.0;
      sats.push_back({SatId{GnssSystem::kGps, 1 + i % 32}, rcv + 2.2e7 * (R_ecef_enu * AzElToEnuUnit({az, el}))});
    }
  }
  sky::ImageView View() const { return {bgr.cols, bgr.rows, sky::PixelFormat::kBgr8, bgr.step[0], bgr.data}; }
};

const Fixture& F() {
  static const Fixture f;
  return f;
}

void BM_PaperPipelineOurs(benchmark::State& state) {
  const Fixture& f = F();
  sky::SegmentationOptions opt;
  opt.method = sky::SegmentationMethod::kOtsu;
  sky::SegmentationWorkspace ws;
  sky::SegmentationResult seg;
  sky::FrameHistory history;
  for (auto _ : state) {
    history = {};  // every iteration is a fresh frame (the frozen test is still computed)
    sky::Segment(f.View(), f.region, opt, &history, &ws, &seg);
    auto vis = sky::ClassifySatellites(f.sats, f.rcv, f.pose, *f.cam, seg, f.region, {});
    benchmark::DoNotOptimize(vis.data());
    benchmark::DoNotOptimize(seg.sky.data.data());
  }
  if (!seg.ok()) state.SkipWithError(seg.reason.c_str());
  state.counters["threshold"] = seg.threshold;
}

void BM_PaperPipelineOpenCV(benchmark::State& state) {
  const Fixture& f = F();
  cv::Mat grey, blur, bin;
  sky::SegmentationResult seg;
  seg.status = sky::MaskStatus::kOk;
  seg.sky.Reset(f.bgr.cols, f.bgr.rows);
  cv::Mat out(f.bgr.rows, f.bgr.cols, CV_8UC1, seg.sky.data.data());
  double t = 0;
  for (auto _ : state) {
    cv::cvtColor(f.bgr, grey, cv::COLOR_BGR2GRAY);
    cv::blur(grey, blur, cv::Size(5, 5));
    t = cv::threshold(blur, bin, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    cv::bitwise_and(bin, f.region_mask, out);
    auto vis = sky::ClassifySatellites(f.sats, f.rcv, f.pose, *f.cam, seg, f.region, {});
    benchmark::DoNotOptimize(vis.data());
    benchmark::DoNotOptimize(out.data);
  }
  state.counters["threshold"] = t;
}

void BM_BestMethod(benchmark::State& state) {
  const Fixture& f = F();
  sky::SegmentationOptions opt;
  opt.method = sky::kBestSegmentationMethod;
  sky::SegmentationWorkspace ws;
  sky::SegmentationResult seg;
  for (auto _ : state) {
    sky::Segment(f.View(), f.region, opt, nullptr, &ws, &seg);
    auto vis = sky::ClassifySatellites(f.sats, f.rcv, f.pose, *f.cam, seg, f.region, {});
    benchmark::DoNotOptimize(vis.data());
  }
  if (!seg.ok()) state.SkipWithError(seg.reason.c_str());
}

BENCHMARK(BM_PaperPipelineOurs)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PaperPipelineOpenCV)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BestMethod)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core for both pipelines
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  F();  // build the fixture outside the timed loops
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
