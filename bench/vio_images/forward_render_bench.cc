// forward_render_bench: cost of one rendered forward-camera frame (tools/sim/forward_render.h) and of
// what goes with it, against peers in the same run:
//   BM_ForwardRender        render one 752x480 frame in the city (street01, t = 30..60 s)
//   BM_ForwardRenderOpen    the same at the open start (t = 0..10 s: sky and road only)
//   BM_ForwardPngEncode     PNG encoding of that frame with the dataset writer's settings
//   BM_TrackFrame           the track simulator's frame (visibility + tracker model), the peer
//   BM_FrontEndTrack        the VIO image front end (corners + KLT + F-RANSAC) on rendered frames
// A 300 s run at 10 Hz is 3000 frames (at 20 Hz 6000).
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "estimator/camera/camera_model.h"
#include "estimator/vio/camera_adapter.h"
#include "estimator/vio/feature_tracker.h"
#include "tools/dataset/camera_params.h"
#include "tools/sim/camera_sim.h"
#include "tools/sim/forward_render.h"
#include "tools/sim/forward_scene.h"
#include "tools/sim/scenario.h"
#include "tools/sim/simulator.h"

namespace {
using namespace skygvins;
using namespace skygvins::sim;

ForwardScene& S() {
  static ForwardScene s("street01", 1, 120);
  return s;
}

void RenderLoop(benchmark::State& state, double t_from, double t_to) {
  ForwardScene& s = S();
  cv::Mat img;
  int k = 0;
  for (auto _ : state) {
    const double t = t_from + std::fmod(0.1 * k++, t_to - t_from);
    s.renderer->Render(s.T_w_c(t), static_cast<uint64_t>(k), &img);
    benchmark::DoNotOptimize(img.data);
  }
}
void BM_ForwardRender(benchmark::State& state) { RenderLoop(state, 30, 60); }
void BM_ForwardRenderOpen(benchmark::State& state) { RenderLoop(state, 0, 10); }

void BM_ForwardPngEncode(benchmark::State& state) {
  ForwardScene& s = S();
  cv::Mat img;
  s.renderer->Render(s.T_w_c(40), 1, &img);
  const std::vector<int> params = {cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY,
                                   cv::IMWRITE_PNG_STRATEGY_RLE};  // tools/dataset WritePng
  std::vector<uchar> buf;
  for (auto _ : state) {
    cv::imencode(".png", img, buf, params);
    benchmark::DoNotOptimize(buf.data());
  }
  state.counters["bytes"] = static_cast<double>(buf.size());
}

void BM_TrackFrame(benchmark::State& state) {
  ForwardScene& s = S();
  ForwardCameraSim cam(s.world, *s.traj, s.info.forward, 1, CameraSimOptions{});
  std::vector<dataset::FeatureObs> obs;
  int k = 0;
  for (auto _ : state) {
    const double t = 30 + std::fmod(0.1 * k, 30.0);
    obs.clear();
    cam.Frame(k++, s.T_w_b(t), &obs);
    benchmark::DoNotOptimize(obs.data());
  }
}

void BM_FrontEndTrack(benchmark::State& state) {
  ForwardScene& s = S();
  std::vector<cv::Mat> frames(50);
  for (int k = 0; k < 50; ++k) s.renderer->Render(s.T_w_c(30 + 0.1 * k), k, &frames[k]);
  camera::CameraParams cp;
  std::string err;
  dataset::ToCameraParams(s.info.forward.intrinsics, &cp, &err);
  std::shared_ptr<const camera::CameraModel> model(camera::MakeCameraModel(cp, &err));
  vio::FeatureTracker tracker(vio::FrontEndOptions{}, vio::MakeCameraProjection(model));
  int k = 0;
  for (auto _ : state) {
    const cv::Mat& img = frames[k++ % 50];
    if (k % 50 == 1) tracker.Reset();  // the sequence restarts: do not track across the jump
    const auto f = tracker.Track({img.cols, img.rows, static_cast<int>(img.step), img.ptr<uint8_t>(0)});
    benchmark::DoNotOptimize(f.data());
  }
}

BENCHMARK(BM_ForwardRender)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ForwardRenderOpen)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ForwardPngEncode)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TrackFrame)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FrontEndTrack)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
