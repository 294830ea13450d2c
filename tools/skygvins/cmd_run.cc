// `skygvins run`: runs the Sky-GVINS estimator over a dataset folder as fast as it can and writes
// the trajectory (TUM) plus a per-frame timing log. Global modes write ENU at the dataset anchor
// (unaligned); vio writes the local world frame.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "estimator/common/constants.h"
#include "estimator/common/geodesy.h"
#include "estimator/fusion/estimator.h"
#include "estimator/gnss/rinex_nav.h"
#include "estimator/gnss/rinex_obs.h"
#include "tools/dataset/camera_params.h"
#include "tools/dataset/dataset.h"
#include "tools/dataset/tum.h"
#include "tools/skygvins/command.h"

namespace {

using skygvins::TimeNs;
using skygvins::Lla;
namespace fusion = skygvins::fusion;
namespace dataset = skygvins::dataset;
namespace gnss = skygvins::gnss;

void Usage(FILE* out) {
  std::fprintf(out,
               "usage: skygvins run --dataset DIR --mode vio|gvins|skygvins-otsu|skygvins-local|skygvins-ours\n"
               "                    --out EST.tum [--timing FILE.csv] [--sats FILE.csv] [--gnss-outage T0 T1]\n"
               "                    [--states FILE.csv] [--set KEY=VALUE]... [--images] [--quiet]\n"
               "  Runs the estimator over a dataset folder (proto/dataset.md) as fast as possible.\n"
               "  Global modes write poses in ENU at the dataset anchor (no alignment needed); vio writes\n"
               "  its local world frame (evaluate with --align se3). --timing writes per-frame processing\n"
               "  time; --sats writes per-epoch satellite verdicts (t_ns,sat,verdict,reason,used,el,az,pixel,...);\n"
               "  --gnss-outage drops GNSS epochs between T0 and T1 seconds after the start; --states writes\n"
               "  per pose the estimator state and the global position, velocity and sigma (ENU at the\n"
               "  dataset anchor). --set overrides one estimator option (ablations, e.g.\n"
               "  --mode gvins --set gnss.fault_exclusion=true --set gnss.robust_loss=true); keys: see\n"
               "  estimator/fusion/options.h SetOption. --images feeds the rendered forward-camera images\n"
               "  (cam0/data.csv, `skygvins sim --forward-images`) through the estimator's own front end\n"
               "  (corners, KLT, F-RANSAC) instead of the dataset's feature tracks.\n");
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size() - 1) + 0.5));
  return v[i];
}

// Process CPU time in seconds (the estimator is single-threaded: this is time on one core,
// independent of how loaded the machine is).
double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

struct Event {
  TimeNs t;
  int kind;  // 0 imu, 1 frame (tracks), 2 gnss, 3 sky, 4 forward image
  size_t index;
};

int Run(int argc, char** argv) {
  std::string dir, mode_text, out_path, timing_path, sats_path, states_path;
  bool quiet = false, images = false;
  double outage_t0 = -1.0, outage_t1 = -1.0;
  std::vector<std::string> sets;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--help" || a == "-h") {
      Usage(stdout);
      return 0;
    } else if (a == "--dataset" && has_value) {
      dir = argv[++i];
    } else if (a == "--mode" && has_value) {
      mode_text = argv[++i];
    } else if (a == "--out" && has_value) {
      out_path = argv[++i];
    } else if (a == "--timing" && has_value) {
      timing_path = argv[++i];
    } else if (a == "--sats" && has_value) {
      sats_path = argv[++i];
    } else if (a == "--states" && has_value) {
      states_path = argv[++i];
    } else if (a == "--gnss-outage" && i + 2 < argc) {
      char* e1 = nullptr;
      char* e2 = nullptr;
      outage_t0 = std::strtod(argv[++i], &e1);
      outage_t1 = std::strtod(argv[++i], &e2);
      if (*e1 || *e2 || !(outage_t0 >= 0.0 && outage_t1 > outage_t0)) {
        std::fprintf(stderr, "skygvins run: --gnss-outage: expected T0 T1 seconds with 0 <= T0 < T1\n");
        return 2;
      }
    } else if (a == "--set" && has_value) {
      sets.push_back(argv[++i]);
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a == "--images") {
      images = true;
    } else {
      std::fprintf(stderr, "skygvins run: unknown option or missing value '%s'\n", a.c_str());
      Usage(stderr);
      return 2;
    }
  }
  if (dir.empty() || mode_text.empty() || out_path.empty()) {
    std::fprintf(stderr, "skygvins run: --dataset, --mode and --out are required\n");
    Usage(stderr);
    return 2;
  }
  fusion::EstimatorOptions opt;
  std::string why;
  if (!fusion::ParseMode(mode_text, &opt, &why)) {
    std::fprintf(stderr, "skygvins run: --mode: %s\n", why.c_str());
    return 2;
  }
  for (const std::string& kv : sets)
    if (!fusion::SetOption(kv, &opt, &why)) {
      std::fprintf(stderr, "skygvins run: --set: %s\n", why.c_str());
      return 2;
    }
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = CpuSeconds();
  dataset::Dataset ds;
  dataset::LoadOptions lo;
  lo.truth = false;  // an estimator must not read truth files
  if (!dataset::LoadDataset(dir, &ds, &why, lo)) {
    std::fprintf(stderr, "skygvins run: %s\n", why.c_str());
    return 1;
  }
  const dataset::DatasetInfo& info = ds.info;
  if (images && (!info.forward.enabled || !info.forward.images || ds.forward_images.empty())) {
    std::fprintf(stderr,
                 "skygvins run: --images: %s/dataset.yaml has no rendered forward-camera images "
                 "(cameras.forward.images; simulate with `skygvins sim --forward-images`)\n",
                 dir.c_str());
    return 1;
  }
  opt.imu.rate_hz = info.imu.rate_hz;
  opt.imu.gyro_noise = info.imu.gyroscope_noise_density;
  opt.imu.accel_noise = info.imu.accelerometer_noise_density;
  opt.imu.gyro_walk = info.imu.gyroscope_random_walk;
  opt.imu.accel_walk = info.imu.accelerometer_random_walk;
  opt.imu.gravity_m_s2 = info.imu.gravity_mps2;
  if (info.forward.enabled) {
    if (!dataset::ToCameraParams(info.forward.intrinsics, &opt.forward.camera, &why)) {
      std::fprintf(stderr, "skygvins run: %s/dataset.yaml: cameras.forward.intrinsics: %s\n", dir.c_str(), why.c_str());
      return 1;
    }
    const Eigen::Isometry3d T_b_c = info.forward.T_b_c;
    opt.forward.q_b_c = Eigen::Quaterniond(T_b_c.rotation()).normalized();
    opt.forward.p_b_c = T_b_c.translation();
    opt.forward.pixel_noise_px = info.forward.pixel_noise_px > 0 ? info.forward.pixel_noise_px : 1.0;
  }
  if (info.sky.enabled) {
    if (!dataset::ToCameraParams(info.sky.intrinsics, &opt.sky.camera, &why)) {
      std::fprintf(stderr, "skygvins run: %s/dataset.yaml: cameras.sky.intrinsics: %s\n", dir.c_str(), why.c_str());
      return 1;
    }
    opt.sky.q_b_sky = Eigen::Quaterniond(info.sky.T_b_c.rotation()).normalized();
  }
  opt.p_b_antenna = info.gnss.p_b_ant;
  std::unique_ptr<fusion::Estimator> est = fusion::Estimator::Create(opt, &why);
  if (!est) {
    std::fprintf(stderr, "skygvins run: options: %s\n", why.c_str());
    return 1;
  }
  const bool gnss_mode = opt.mode != fusion::EstimatorMode::kVio;
  const bool sky_mode = opt.mode == fusion::EstimatorMode::kSkyGvins;

  // GNSS: broadcast ephemerides up front, observation epochs streamed in time order below.
  std::vector<gnss::ObsEpoch> epochs;
  if (gnss_mode) {
    if (!info.gnss.enabled || ds.obs_path.empty()) {
      std::fprintf(stderr, "skygvins run: mode %s needs GNSS but %s/dataset.yaml has gnss disabled\n",
                   mode_text.c_str(), dir.c_str());
      return 1;
    }
    gnss::EphemerisStore store;
    gnss::ReadError err;
    std::ifstream nav(ds.nav_path);
    if (!nav || !gnss::ReadRinexNav(nav, ds.nav_path, &store, &err)) {
      std::fprintf(stderr, "skygvins run: %s\n", nav ? err.ToString().c_str() : (ds.nav_path + ": cannot open").c_str());
      return 1;
    }
    for (const auto& k : store.AllKepler()) est->AddEphemeris(k);
    for (const auto& g : store.AllGlonass()) est->AddEphemeris(g);
    if (store.iono_gps.valid) est->AddIonosphere(store.iono_gps);
    std::ifstream obs(ds.obs_path);
    gnss::RinexObsHeader hdr;
    if (!obs || !gnss::ReadRinexObs(obs, ds.obs_path, &hdr, &epochs, &err)) {
      std::fprintf(stderr, "skygvins run: %s\n", obs ? err.ToString().c_str() : (ds.obs_path + ": cannot open").c_str());
      return 1;
    }
  }

  // Merge every stream by time (stable: IMU first at equal times).
  std::vector<Event> events;
  events.reserve(ds.imu.size() + epochs.size() + ds.sky_images.size() + ds.tracks.size() / 50);
  for (size_t i = 0; i < ds.imu.size(); ++i) events.push_back({ds.imu[i].t_ns, 0, i});
  std::vector<std::pair<size_t, size_t>> frames;  // [begin, end) into ds.tracks
  if (images)
    for (size_t i = 0; i < ds.forward_images.size(); ++i) events.push_back({ds.forward_images[i].t_ns, 4, i});
  for (size_t i = 0; !images && i < ds.tracks.size();) {
    size_t j = i;
    while (j < ds.tracks.size() && ds.tracks[j].t_ns == ds.tracks[i].t_ns) ++j;
    events.push_back({ds.tracks[i].t_ns, 1, frames.size()});
    frames.push_back({i, j});
    i = j;
  }
  const TimeNs t_first = ds.imu.empty() ? info.t_start_ns : ds.imu.front().t_ns;
  for (size_t i = 0; i < epochs.size(); ++i) {
    const double rel = skygvins::NsToSec(epochs[i].time.ToTimeNs() - t_first);
    if (outage_t1 > 0.0 && rel >= outage_t0 && rel < outage_t1) continue;
    events.push_back({epochs[i].time.ToTimeNs(), 2, i});
  }
  if (sky_mode)
    for (size_t i = 0; i < ds.sky_images.size(); ++i) events.push_back({ds.sky_images[i].t_ns, 3, i});
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) { return a.t < b.t; });
  const bool has_camera = images ? !ds.forward_images.empty() : !frames.empty();

  const Eigen::Vector3d anchor_ecef = skygvins::LlaToEcef(
      {info.anchor_lat_deg * skygvins::kDegToRad, info.anchor_lon_deg * skygvins::kDegToRad, info.anchor_height_m});
  std::vector<dataset::StampedPose> traj;
  std::vector<double> frame_ms;
  std::vector<std::pair<TimeNs, double>> timing;
  std::ofstream sats_out;
  if (!sats_path.empty()) {
    sats_out.open(sats_path);
    if (!sats_out) {
      std::fprintf(stderr, "skygvins run: cannot write %s\n", sats_path.c_str());
      return 1;
    }
    sats_out << "timestamp [ns],sat,verdict,reason,used,el_deg,az_deg,u_px,v_px,cn0_dbhz,sky_image_dt_s,detail\n";
  }
  // Per published pose: estimator state and the global position with its claimed uncertainty, in
  // ENU at the dataset anchor (outage / re-anchoring checks in bench/table3/outage.py).
  std::ofstream states_out;
  if (!states_path.empty()) {
    states_out.open(states_path);
    if (!states_out) {
      std::fprintf(stderr, "skygvins run: cannot write %s\n", states_path.c_str());
      return 1;
    }
    states_out << "timestamp [ns],state,global_valid,e,n,u,ve,vn,vu,sigma_e,sigma_n,sigma_u\n";
    states_out.precision(10);
  }
  TimeNs last_sat_epoch = 0;
  int64_t rejected = 0;
  std::string first_rejection;
  auto collect = [&]() {
    std::vector<fusion::PoseEstimate> poses = est->TakeNewPoses();
    if (states_out.is_open() && !poses.empty()) {
      const fusion::EstimatorSnapshot snap = est->Snapshot();
      const Lla a = skygvins::EcefToLla(anchor_ecef);
      const Eigen::Matrix3d R = skygvins::RotEnuFromEcef(a.lat_rad, a.lon_rad);
      for (const fusion::PoseEstimate& p : poses) {
        const Eigen::Vector3d e = p.global_valid ? skygvins::EcefToEnu(p.p_ecef, anchor_ecef) : Eigen::Vector3d::Zero();
        // cov_p_enu is in the ENU frame at the estimate's own anchor; rotate it to the dataset's.
        const Lla pa = skygvins::EcefToLla(p.anchor_ecef);
        const Eigen::Matrix3d Rr = R * skygvins::RotEnuFromEcef(pa.lat_rad, pa.lon_rad).transpose();
        const Eigen::Matrix3d C = Rr * p.cov_p_enu * Rr.transpose();
        const Eigen::Vector3d v = Rr * p.v_enu;
        states_out << p.t_ns << ',' << fusion::EstimatorStateName(snap.state) << ',' << (p.global_valid ? 1 : 0) << ','
                   << e.x() << ',' << e.y() << ',' << e.z() << ',' << v.x() << ',' << v.y() << ',' << v.z() << ','
                   << std::sqrt(C(0, 0)) << ',' << std::sqrt(C(1, 1)) << ',' << std::sqrt(C(2, 2)) << '\n';
      }
    }
    for (const fusion::PoseEstimate& p : poses) {
      dataset::StampedPose sp;
      sp.t_ns = p.t_ns;
      if (gnss_mode) {
        if (!p.global_valid) continue;
        sp.p = skygvins::EcefToEnu(p.p_ecef, anchor_ecef);
        sp.q = p.q_enu_b;
      } else {
        if (!p.valid) continue;
        sp.p = p.p_w;
        sp.q = p.q_w_b;
      }
      if (!traj.empty() && sp.t_ns <= traj.back().t_ns) continue;
      traj.push_back(sp);
    }
  };
  for (const Event& ev : events) {
    const auto t0 = std::chrono::steady_clock::now();
    fusion::InputStatus st;
    switch (ev.kind) {
      case 0: {
        const dataset::ImuSample& s = ds.imu[ev.index];
        st = est->AddImu({s.t_ns, s.gyro_rad_s, s.accel_mps2});
        break;
      }
      case 1: {
        fusion::FeatureFrame f;
        f.t_ns = ev.t;
        for (size_t k = frames[ev.index].first; k < frames[ev.index].second; ++k)
          f.features.push_back({static_cast<uint64_t>(ds.tracks[k].track_id), ds.tracks[k].u, ds.tracks[k].v});
        st = est->AddFeatureFrame(f);
        break;
      }
      case 2: st = est->AddGnssEpoch(epochs[ev.index]); break;
      case 3:
      case 4: {
        const bool sky = ev.kind == 3;
        cv::Mat img;
        if (!dataset::ReadPng(sky ? ds.sky_images[ev.index].path : ds.forward_images[ev.index].path, sky, &img, &why)) {
          std::fprintf(stderr, "skygvins run: %s\n", why.c_str());
          return 1;
        }
        fusion::ImageView v;
        v.t_ns = ev.t;
        v.width = img.cols;
        v.height = img.rows;
        v.stride_bytes = static_cast<int>(img.step[0]);
        v.format = img.channels() == 1 ? fusion::PixelFormat::kGray8 : fusion::PixelFormat::kBgr8;
        v.data = img.data;
        st = sky ? est->AddSkyImage(v) : est->AddImage(v);
        break;
      }
    }
    if (!st.ok()) {
      if (rejected++ == 0) first_rejection = std::string(fusion::InputReasonName(st.reason)) + ": " + st.message;
    }
    {
      // Inputs are processed once they leave the reorder window, i.e. during later calls: every
      // call's time is charged to the newest frame (or GNSS epoch without a camera) since.
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (ev.kind == 1 || ev.kind == 4 || (!has_camera && ev.kind == 2)) {
        frame_ms.push_back(0.0);
        timing.push_back({ev.t, 0.0});
      }
      if (!frame_ms.empty()) {
        frame_ms.back() += ms;
        timing.back().second += ms;
      }
    }
    collect();
    if (sats_out.is_open() && ev.kind == 2) {
      const fusion::EstimatorSnapshot snap = est->Snapshot();
      if (snap.gnss_epoch_t_ns != last_sat_epoch) {
        last_sat_epoch = snap.gnss_epoch_t_ns;
        // Sky image used for the verdicts relative to the epoch (s; empty without one).
        const std::string image_dt =
            snap.sky_image_t_ns ? std::to_string(skygvins::NsToSec(snap.gnss_epoch_t_ns - snap.sky_image_t_ns)) : "";
        for (const fusion::SatelliteRecord& r : snap.satellites) {
          std::string detail = r.verdict_reason;
          std::replace(detail.begin(), detail.end(), ',', ';');
          sats_out << snap.gnss_epoch_t_ns << ',' << r.id.ToString() << ',' << fusion::SkyVerdictName(r.verdict) << ','
                   << fusion::SatReasonName(r.reason) << ',' << (r.used ? 1 : 0) << ','
                   << r.el_rad * skygvins::kRadToDeg << ',' << r.az_rad * skygvins::kRadToDeg << ','
                   << (r.has_pixel ? r.pixel.x() : -1.0) << ',' << (r.has_pixel ? r.pixel.y() : -1.0) << ','
                   << r.cn0_dbhz << ',' << image_dt << ',' << detail << '\n';
        }
      }
    }
  }
  est->Flush();
  collect();
  if (!dataset::WriteTum(out_path, traj, &why)) {
    std::fprintf(stderr, "skygvins run: %s\n", why.c_str());
    return 1;
  }
  if (!timing_path.empty()) {
    std::ofstream t(timing_path);
    if (!t) {
      std::fprintf(stderr, "skygvins run: cannot write %s\n", timing_path.c_str());
      return 1;
    }
    t << "timestamp [ns],process_ms\n";
    for (const auto& [tt, ms] : timing) t << tt << ',' << ms << '\n';
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double cpu_s = CpuSeconds() - cpu0;
  const double data_s = ds.imu.empty() ? 0.0 : skygvins::NsToSec(ds.imu.back().t_ns - ds.imu.front().t_ns);
  const fusion::EstimatorSnapshot snap = est->Snapshot();
  if (!quiet) {
    std::printf("mode %s: %zu poses written to %s\n", mode_text.c_str(), traj.size(), out_path.c_str());
    std::printf("final state %s: %s\n", fusion::EstimatorStateName(snap.state), snap.state_reason.c_str());
    std::printf("resets %lld%s%s\n", static_cast<long long>(snap.resets), snap.resets ? ", last: " : "",
                snap.last_reset_reason.c_str());
    if (rejected) std::printf("rejected inputs %lld, first: %s\n", static_cast<long long>(rejected), first_rejection.c_str());
  }
  std::printf("per-frame processing time (wall): median %.3f ms, p99 %.3f ms over %zu frames\n",
              Percentile(frame_ms, 0.5), Percentile(frame_ms, 0.99), frame_ms.size());
  {
    // The window solve alone (thread CPU time of ceres::Solve, robust to a loaded machine).
    const std::vector<skygvins::vio::SolveTiming> solves = est->SolveTimings();
    std::vector<double> solve_ms, marg_ms;
    double iterations = 0;
    for (const skygvins::vio::SolveTiming& s : solves) {
      solve_ms.push_back(s.solve_cpu_ms);
      marg_ms.push_back(s.marginalize_ms);
      iterations += s.iterations;
    }
    if (!solves.empty())
      std::printf("window solve (cpu): median %.3f ms, p99 %.3f ms, %.1f iterations on average over %zu solves; "
                  "marginalization median %.3f ms\n",
                  Percentile(solve_ms, 0.5), Percentile(solve_ms, 0.99), iterations / solves.size(), solves.size(),
                  Percentile(marg_ms, 0.5));
  }
  std::printf("wall %.2f s for %.1f s of data: %.1fx real time\n", wall_s, data_s, wall_s > 0 ? data_s / wall_s : 0.0);
  std::printf("cpu %.2f s (one core, includes loading the dataset): %.1fx real time on one core\n", cpu_s,
              cpu_s > 0 ? data_s / cpu_s : 0.0);
  return traj.empty() ? 1 : 0;
}

}  // namespace

SKYGVINS_REGISTER_COMMAND(run, "run the estimator over a dataset folder, write a TUM trajectory", Run);
