// vio_run: runs the VIO estimator over a dataset folder as fast as it can.
//   vio_run --dataset DIR --out est.tum [--timing timing.csv] [--states states.csv] [--max-seconds S]
//           [--set key=value]...
// Prints ATE (SE3/Sim3, and as % of distance), resets, and per-frame time median/p99.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

#include "bench/vio/vio_dataset_run.h"

using namespace skygvins;

int main(int argc, char** argv) {
  std::string dir, out, timing_path, states_path;
  vio_bench::RunConfig cfg;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "vio_run: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--dataset") dir = next();
    else if (a == "--out") out = next();
    else if (a == "--timing") timing_path = next();
    else if (a == "--max-seconds") cfg.max_seconds = std::atof(next().c_str());
    else if (a == "--images") cfg.use_images = true;
    else if (a == "--set") cfg.overrides.push_back(next());
    else if (a == "--states") states_path = next();
    else {
      std::cerr << "vio_run: unknown argument '" << a << "'\nusage: vio_run --dataset DIR --out est.tum "
                   "[--timing timing.csv] [--states states.csv] [--max-seconds S] [--images] [--set key=value]...\n";
      return 2;
    }
  }
  if (dir.empty()) {
    std::cerr << "vio_run: --dataset DIR is required\n";
    return 2;
  }
  dataset::Dataset data;
  std::string err;
  if (!dataset::LoadDataset(dir, &data, &err)) {
    std::cerr << "vio_run: " << err << "\n";
    return 1;
  }
  const vio_bench::RunReport rep = vio_bench::RunVio(data, cfg);
  if (!rep.ok) {
    std::cerr << "vio_run: " << rep.error << "\n";
    return 1;
  }
  if (!out.empty() && !dataset::WriteTum(out, rep.trajectory, &err)) {
    std::cerr << "vio_run: " << err << "\n";
    return 1;
  }
  if (!states_path.empty()) {
    // Newest state after every frame: velocity and biases, to compare with imu_bias_truth.csv.
    std::ofstream f(states_path);
    f << "t_ns,vx,vy,vz,ba_x,ba_y,ba_z,bg_x,bg_y,bg_z,tilt_sigma_deg\n";
    for (size_t i = 0; i < rep.states.size(); ++i) {
      const auto& s = rep.states[i];
      f << s.t_ns << ',' << s.v_w.x() << ',' << s.v_w.y() << ',' << s.v_w.z() << ',' << s.ba.x() << ',' << s.ba.y()
        << ',' << s.ba.z() << ',' << s.bg.x() << ',' << s.bg.y() << ',' << s.bg.z() << ',' << rep.tilt_sigma_deg[i]
        << '\n';
    }
    if (!f) {
      std::cerr << "vio_run: cannot write " << states_path << "\n";
      return 1;
    }
  }
  if (!timing_path.empty()) {
    std::ofstream t(timing_path);
    t << "t_ns,build_ms,solve_ms,marginalize_ms,total_ms,solve_cpu_ms,total_cpu_ms,iterations,usable,features,"
         "visual_inlier_ratio,prior_gauge_leak\n";
    for (const auto& s : rep.timings)
      t << s.t_ns << ',' << s.build_ms << ',' << s.solve_ms << ',' << s.marginalize_ms << ',' << s.total_ms << ','
        << s.solve_cpu_ms << ',' << s.total_cpu_ms << ',' << s.iterations << ',' << s.usable << ','
        << s.num_features << ',' << s.visual_inlier_ratio << ',' << s.prior_gauge_leak << '\n';
  }
  std::vector<double> solve, total, solve_cpu, total_cpu, inlier, leak;
  for (const auto& s : rep.timings) {
    inlier.push_back(-s.visual_inlier_ratio);
    leak.push_back(s.prior_gauge_leak);
    solve.push_back(s.solve_ms);
    total.push_back(s.total_ms);
    solve_cpu.push_back(s.solve_cpu_ms);
    total_cpu.push_back(s.total_cpu_ms);
  }
  double m, p, x;
  std::printf("dataset %s: %.1f s of data, %zu solves, init at %.2f s (window of %.2f s)\n", dir.c_str(),
              rep.data_seconds, rep.timings.size(), rep.init_time_s, rep.init_window_s);
  std::printf("ATE se3 %.3f m, sim3 %.3f m (scale %.4f), path %.1f m -> se3 %.3f %% of distance (%d poses)\n",
              rep.ate_se3, rep.ate_sim3, rep.sim3_scale, rep.path_length,
              rep.path_length > 0 ? 100.0 * rep.ate_se3 / rep.path_length : 0.0, rep.matched);
  std::printf("resets %d%s%s, unusable solves %d, state %s\n", rep.health.num_resets,
              rep.health.num_resets ? ": " : "", rep.health.last_reset_reason.c_str(), rep.health.unusable_solves,
              vio::ToString(rep.health.state));
  vio_bench::Percentiles(inlier, &m, &p, &x);
  std::printf("visual inliers (3 sigma): median %.3f p1 %.3f min %.3f\n", -m, -p, -x);
  vio_bench::Percentiles(leak, &m, &p, &x);
  std::printf("prior gauge leak |H U|/|H|: median %.2e p99 %.2e max %.2e\n", m, p, x);
  vio_bench::Percentiles(solve, &m, &p, &x);
  std::printf("solve wall ms: median %.2f p99 %.2f max %.2f\n", m, p, x);
  vio_bench::Percentiles(solve_cpu, &m, &p, &x);
  std::printf("solve cpu  ms: median %.2f p99 %.2f max %.2f\n", m, p, x);
  vio_bench::Percentiles(total, &m, &p, &x);
  std::printf("frame wall ms: median %.2f p99 %.2f max %.2f\n", m, p, x);
  vio_bench::Percentiles(total_cpu, &m, &p, &x);
  std::printf("frame cpu  ms: median %.2f p99 %.2f max %.2f\n", m, p, x);
  std::printf("speed: %.1fx real time by CPU time (%.2f s), %.1fx by wall time (%.2f s)\n",
              rep.data_seconds / std::max(rep.cpu_seconds, 1e-9), rep.cpu_seconds,
              rep.data_seconds / std::max(rep.wall_seconds, 1e-9), rep.wall_seconds);
  return 0;
}
