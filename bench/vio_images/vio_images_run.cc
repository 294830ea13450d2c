// vio_images_run: runs the VIO estimator from rendered forward-camera images (the estimator's image
// path: VioEstimator::AddImage -> FeatureTracker corners + KLT + F-RANSAC) instead of the simulator's
// feature tracks, as fast as it can, and scores it like bench/vio/vio_run does for tracks.
//   vio_images_run --dataset DIR --out est.tum [--timing timing.csv] [--max-seconds S] [--set key=value]...
//                  [--front-end key=value]...   (FrontEndOptions: max_features, min_distance_px,
//                  ransac_threshold_px, klt_window, klt_pyramid_levels, corner_quality, subpixel_corners,
//                  reference_mode, reference_patch_px, reference_max_age, reference_max_scale,
//                  reference_min_zncc, reference_max_correction_px, reference_drop_failed,
//                  epipolar_span_frames, epipolar_threshold_px)
// The dataset must have been simulated with `skygvins sim --forward-images`. Options come from
// dataset.yaml and --set exactly as in vio_run (bench/vio/vio_dataset_run.h), so the two runs differ
// only in where the features come from.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <string>

#include <opencv2/core.hpp>

#include "bench/vio/vio_dataset_run.h"
#include "bench/vio_images/front_end_args.h"
#include "estimator/camera/camera_model.h"
#include "estimator/vio/camera_adapter.h"
#include "estimator/vio/trajectory_metrics.h"
#include "tools/dataset/camera_params.h"

using namespace skygvins;

namespace {

double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Ground-truth position at t (linear interpolation); false outside the truth's span.
bool TruthPosition(const std::vector<dataset::StampedPose>& gt, TimeNs t, Eigen::Vector3d* p) {
  auto it = std::lower_bound(gt.begin(), gt.end(), t, [](const dataset::StampedPose& a, TimeNs b) { return a.t_ns < b; });
  if (it == gt.end() || (it == gt.begin() && it->t_ns != t)) return false;
  if (it->t_ns == t) {
    *p = it->p;
    return true;
  }
  const auto& a = *(it - 1);
  const double r = static_cast<double>(t - a.t_ns) / static_cast<double>(it->t_ns - a.t_ns);
  *p = (1 - r) * a.p + r * it->p;
  return true;
}

[[noreturn]] void Die(const std::string& msg, int code = 1) {
  std::cerr << "vio_images_run: " << msg << "\n";
  std::exit(code);
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir, out, timing_path;
  double max_seconds = 0;
  std::vector<std::string> overrides, front_end;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) Die(a + " needs a value", 2);
      return argv[++i];
    };
    if (a == "--dataset") dir = next();
    else if (a == "--out") out = next();
    else if (a == "--timing") timing_path = next();
    else if (a == "--max-seconds") max_seconds = std::atof(next().c_str());
    else if (a == "--set") overrides.push_back(next());
    else if (a == "--front-end") front_end.push_back(next());
    else
      Die("unknown argument '" + a + "'\nusage: vio_images_run --dataset DIR --out est.tum [--timing timing.csv] "
          "[--max-seconds S] [--set key=value]... [--front-end key=value]...", 2);
  }
  if (dir.empty()) Die("--dataset DIR is required", 2);
  dataset::Dataset data;
  std::string err;
  if (!dataset::LoadDataset(dir, &data, &err)) Die(err);
  if (!data.info.forward.images || data.forward_images.empty())
    Die(dir + "/dataset.yaml: cameras.forward.images is not set: no rendered images (simulate with "
              "`skygvins sim --forward-images`)");
  vio::VioOptions opt;
  if (!vio_bench::OptionsFromDataset(data.info, &opt, &err)) Die(err);
  for (const std::string& kv : overrides)
    if (!vio_bench::ApplyOverride(kv, &opt, &err)) Die(err, 2);
  for (const std::string& kv : front_end)
    if (!vio_images::ApplyFrontEnd(kv, &opt.front_end, &err)) Die(err, 2);
  if (std::string why; !opt.IsValid(&why)) Die("options: " + why, 2);
  camera::CameraParams cp;
  if (!dataset::ToCameraParams(data.info.forward.intrinsics, &cp, &err)) Die("dataset.yaml: forward camera: " + err);
  std::shared_ptr<const camera::CameraModel> model(camera::MakeCameraModel(cp, &err));
  if (!model) Die("dataset.yaml: forward camera: " + err);
  vio::VioEstimator est(opt, vio::MakeCameraProjection(model));

  const TimeNs t0 = data.imu.empty() ? 0 : data.imu.front().t_ns;
  const TimeNs t_end = max_seconds > 0 ? t0 + SecToNs(max_seconds) : INT64_MAX;
  std::vector<dataset::StampedPose> traj;
  std::vector<double> frame_cpu_ms, decode_ms;
  double init_time = -1, cpu_est = 0, cpu_decode = 0;
  int rejected = 0;
  std::string first_reject;
  TimeNs last_t = t0;
  const auto wall0 = std::chrono::steady_clock::now();
  auto fit = data.forward_images.begin();
  cv::Mat img;
  for (const auto& s : data.imu) {
    if (s.t_ns > t_end) break;
    double c = CpuSeconds();
    est.AddImu({s.t_ns, s.gyro_rad_s, s.accel_mps2});
    cpu_est += CpuSeconds() - c;
    last_t = s.t_ns;
    while (fit != data.forward_images.end() && fit->t_ns <= s.t_ns) {
      c = CpuSeconds();
      if (!dataset::ReadPng(fit->path, false, &img, &err)) Die(err);
      const double c1 = CpuSeconds();
      cpu_decode += c1 - c;
      decode_ms.push_back(1e3 * (c1 - c));
      const vio::GrayImageView view{img.cols, img.rows, static_cast<int>(img.step), img.ptr<uint8_t>(0)};
      const vio::InputStatus st = est.AddImage(fit->t_ns, view);
      const double c2 = CpuSeconds();
      cpu_est += c2 - c1;
      frame_cpu_ms.push_back(1e3 * (c2 - c1));
      if (!st.ok()) {
        if (rejected++ == 0) first_reject = fit->path + ": " + st.message;
      }
      ++fit;
      if (est.State() == vio::VioState::kTracking) {
        if (init_time < 0) init_time = NsToSec(s.t_ns - t0);
        const auto ns = est.NewestState();
        traj.push_back({ns->t_ns, ns->p_w_b, ns->q_w_b});
      }
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double data_s = NsToSec(last_t - t0);
  if (!out.empty() && !dataset::WriteTum(out, traj, &err)) Die(err);
  const auto& timings = est.SolveTimings();
  if (!timing_path.empty()) {
    std::ofstream t(timing_path);
    t << "t_ns,build_ms,solve_ms,marginalize_ms,total_ms,solve_cpu_ms,total_cpu_ms,iterations,usable,features\n";
    for (const auto& s : timings)
      t << s.t_ns << ',' << s.build_ms << ',' << s.solve_ms << ',' << s.marginalize_ms << ',' << s.total_ms << ','
        << s.solve_cpu_ms << ',' << s.total_cpu_ms << ',' << s.iterations << ',' << s.usable << ',' << s.num_features
        << '\n';
    if (!t) Die("cannot write " + timing_path);
  }
  // Score exactly as vio_run: newest-state positions against interpolated truth, Umeyama SE3 / Sim3.
  std::vector<Eigen::Vector3d> e, r;
  TimeNs prev = -1;
  for (const auto& p : traj) {
    Eigen::Vector3d g;
    if (p.t_ns == prev || !TruthPosition(data.groundtruth, p.t_ns, &g)) continue;
    prev = p.t_ns;
    e.push_back(p.p);
    r.push_back(g);
  }
  const vio::AteResult se3 = vio::AlignedAte(e, r, false), sim3 = vio::AlignedAte(e, r, true);
  const vio::VioHealth h = est.Health();
  std::vector<double> solve_cpu, total_cpu;
  for (const auto& s : timings) {
    solve_cpu.push_back(s.solve_cpu_ms);
    total_cpu.push_back(s.total_cpu_ms);
  }
  double m, p, x;
  std::printf("dataset %s (images): %.1f s of data, %zu images, %zu solves, init at %.2f s\n", dir.c_str(), data_s,
              frame_cpu_ms.size(), timings.size(), init_time);
  std::printf("ATE se3 %.3f m, sim3 %.3f m (scale %.4f), path %.1f m -> se3 %.3f %% of distance (%d poses)\n", se3.rmse,
              sim3.rmse, sim3.scale, se3.path_length, se3.path_length > 0 ? 100.0 * se3.rmse / se3.path_length : 0.0,
              se3.n);
  std::printf("resets %d%s%s, unusable solves %d, state %s\n", h.num_resets, h.num_resets ? ": " : "",
              h.last_reset_reason.c_str(), h.unusable_solves, vio::ToString(h.state));
  if (rejected) std::printf("rejected images %d, first: %s\n", rejected, first_reject.c_str());
  vio_bench::Percentiles(solve_cpu, &m, &p, &x);
  std::printf("solve cpu  ms: median %.2f p99 %.2f max %.2f\n", m, p, x);
  vio_bench::Percentiles(frame_cpu_ms, &m, &p, &x);
  std::printf("image cpu  ms (front end + estimator): median %.2f p99 %.2f max %.2f\n", m, p, x);
  vio_bench::Percentiles(decode_ms, &m, &p, &x);
  std::printf("png decode ms: median %.2f p99 %.2f (not counted in speed)\n", m, p);
  std::printf("speed: %.1fx real time by CPU time (%.2f s, PNG decoding excluded), wall %.2f s\n",
              data_s / std::max(cpu_est, 1e-9), cpu_est, wall);
  return 0;
}
