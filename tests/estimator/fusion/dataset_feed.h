#pragma once
// Test helper: feeds a simulated dataset folder (fixture SIM_DATA, proto/dataset.md) through the
// real Estimator facade in time order, like `skygvins run`, and records what a consumer sees.
#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "estimator/common/geodesy.h"
#include "estimator/fusion/estimator.h"
#include "estimator/gnss/rinex_nav.h"
#include "estimator/gnss/rinex_obs.h"
#include "tools/dataset/camera_params.h"
#include "tools/dataset/dataset.h"
#include "tools/dataset/sky_images.h"

namespace skygvins::fusion::testing {

inline std::string FixtureDir(const std::string& scenario) {
  return std::string(SKYGVINS_BINARY_DIR) + "/testdata/" + scenario;
}

inline EstimatorOptions OptionsFor(const dataset::DatasetInfo& info, const std::string& mode) {
  EstimatorOptions o;
  std::string why;
  EXPECT_TRUE(ParseMode(mode, &o, &why)) << why;
  o.imu.rate_hz = info.imu.rate_hz;
  o.imu.gyro_noise = info.imu.gyroscope_noise_density;
  o.imu.accel_noise = info.imu.accelerometer_noise_density;
  o.imu.gyro_walk = info.imu.gyroscope_random_walk;
  o.imu.accel_walk = info.imu.accelerometer_random_walk;
  o.imu.gravity_m_s2 = info.imu.gravity_mps2;
  EXPECT_TRUE(dataset::ToCameraParams(info.forward.intrinsics, &o.forward.camera, &why)) << why;
  o.forward.q_b_c = Eigen::Quaterniond(info.forward.T_b_c.rotation()).normalized();
  o.forward.p_b_c = info.forward.T_b_c.translation();
  o.forward.pixel_noise_px = info.forward.pixel_noise_px > 0 ? info.forward.pixel_noise_px : 1.0;
  EXPECT_TRUE(dataset::ToCameraParams(info.sky.intrinsics, &o.sky.camera, &why)) << why;
  o.sky.q_b_sky = Eigen::Quaterniond(info.sky.T_b_c.rotation()).normalized();
  o.p_b_antenna = info.gnss.p_b_ant;
  return o;
}

// A health value of the snapshot (component `name`, key `key`), or `absent` if it has none.
inline double HealthValue(const EstimatorSnapshot& s, const std::string& name, const std::string& key,
                          double absent = -1.0) {
  for (const ComponentHealth& h : s.health)
    for (const auto& [k, value] : h.values)
      if (h.name == name && k == key) return value;
  return absent;
}

struct FeedConfig {
  double max_seconds = 1e9;
  double outage_t0 = -1.0, outage_t1 = -1.0;  // GNSS epochs dropped in [t0, t1) s after the start
};

struct EpochView {  // what a consumer sees right after a GNSS epoch (or a frame) was processed
  TimeNs t_ns = 0;
  EstimatorState state = EstimatorState::kInitializing;
  std::string reason;
  std::vector<SatelliteRecord> sats;
  TimeNs sats_t_ns = 0;
  bool after_frame = false;     // taken after a camera frame (and its solve), else after a GNSS epoch
  int window_gnss_epochs = -1;  // estimator health value (GNSS epochs the tight window holds); -1: absent
};

struct FeedResult {
  bool ok = false;
  std::string error;
  TimeNs t0 = 0;
  std::vector<PoseEstimate> poses;
  std::vector<EpochView> views;
  EstimatorSnapshot final_snapshot;
};

inline FeedResult FeedDataset(const dataset::Dataset& ds, const EstimatorOptions& opt, const FeedConfig& cfg) {
  FeedResult res;
  std::string why;
  auto est = Estimator::Create(opt, &why);
  if (!est) {
    res.error = why;
    return res;
  }
  std::vector<gnss::ObsEpoch> epochs;
  const bool gnss_mode = opt.mode != EstimatorMode::kVio;
  if (gnss_mode) {
    gnss::EphemerisStore store;
    gnss::ReadError err;
    std::ifstream nav(ds.nav_path);
    if (!gnss::ReadRinexNav(nav, ds.nav_path, &store, &err)) {
      res.error = err.ToString();
      return res;
    }
    for (const auto& k : store.AllKepler()) est->AddEphemeris(k);
    for (const auto& g : store.AllGlonass()) est->AddEphemeris(g);
    if (store.iono_gps.valid) est->AddIonosphere(store.iono_gps);
    std::ifstream obs(ds.obs_path);
    gnss::RinexObsHeader hdr;
    if (!gnss::ReadRinexObs(obs, ds.obs_path, &hdr, &epochs, &err)) {
      res.error = err.ToString();
      return res;
    }
  }
  struct Ev {
    TimeNs t;
    int kind;
    size_t i;
  };
  std::vector<Ev> evs;
  const TimeNs t0 = ds.imu.front().t_ns;
  const TimeNs t_end = t0 + SecToNs(std::min(cfg.max_seconds, 1e6));
  res.t0 = t0;
  for (size_t i = 0; i < ds.imu.size(); ++i) evs.push_back({ds.imu[i].t_ns, 0, i});
  std::vector<std::pair<size_t, size_t>> frames;
  for (size_t i = 0; i < ds.tracks.size();) {
    size_t j = i;
    while (j < ds.tracks.size() && ds.tracks[j].t_ns == ds.tracks[i].t_ns) ++j;
    evs.push_back({ds.tracks[i].t_ns, 1, frames.size()});
    frames.push_back({i, j});
    i = j;
  }
  for (size_t i = 0; i < epochs.size(); ++i) {
    const double rel = NsToSec(epochs[i].time.ToTimeNs() - t0);
    if (rel >= cfg.outage_t0 && rel < cfg.outage_t1) continue;
    evs.push_back({epochs[i].time.ToTimeNs(), 2, i});
  }
  if (opt.mode == EstimatorMode::kSkyGvins)
    for (size_t i = 0; i < ds.sky_images.size(); ++i) evs.push_back({ds.sky_images[i].t_ns, 3, i});
  std::stable_sort(evs.begin(), evs.end(), [](const Ev& a, const Ev& b) { return a.t < b.t; });
  TimeNs last_view_epoch = -1;
  for (const Ev& ev : evs) {
    if (ev.t > t_end) break;
    switch (ev.kind) {
      case 0: est->AddImu({ds.imu[ev.i].t_ns, ds.imu[ev.i].gyro_rad_s, ds.imu[ev.i].accel_mps2}); break;
      case 1: {
        FeatureFrame f;
        f.t_ns = ev.t;
        for (size_t k = frames[ev.i].first; k < frames[ev.i].second; ++k)
          f.features.push_back({static_cast<uint64_t>(ds.tracks[k].track_id), ds.tracks[k].u, ds.tracks[k].v});
        est->AddFeatureFrame(f);
        break;
      }
      case 2: est->AddGnssEpoch(epochs[ev.i]); break;
      case 3: {
        cv::Mat img;
        if (!dataset::ReadPng(ds.sky_images[ev.i].path, true, &img, &why)) {
          res.error = why;
          return res;
        }
        ImageView v{ev.t, img.cols, img.rows, static_cast<int>(img.step[0]),
                    img.channels() == 1 ? PixelFormat::kGray8 : PixelFormat::kBgr8, img.data};
        est->AddSkyImage(v);
        break;
      }
    }
    if (ev.kind == 1 || ev.kind == 2) {
      const EstimatorSnapshot s = est->Snapshot();
      EpochView v;
      v.t_ns = ev.t;
      v.state = s.state;
      v.reason = s.state_reason;
      v.after_frame = ev.kind == 1;
      v.window_gnss_epochs = static_cast<int>(HealthValue(s, "estimator", "window_gnss_epochs"));
      if (s.gnss_epoch_t_ns != last_view_epoch && ev.kind == 1) {
        // Satellites after the solve that fused them (residuals come from the window).
        last_view_epoch = s.gnss_epoch_t_ns;
        v.sats = s.satellites;
        v.sats_t_ns = s.gnss_epoch_t_ns;
      }
      res.views.push_back(std::move(v));
    }
    for (PoseEstimate& p : est->TakeNewPoses()) res.poses.push_back(p);
  }
  est->Flush();
  for (PoseEstimate& p : est->TakeNewPoses()) res.poses.push_back(p);
  res.final_snapshot = est->Snapshot();
  res.ok = true;
  return res;
}

// Ground truth (ENU at the dataset anchor) at t by linear interpolation; false outside.
inline bool TruthAt(const std::vector<dataset::StampedPose>& gt, TimeNs t, dataset::StampedPose* out) {
  auto it = std::lower_bound(gt.begin(), gt.end(), t, [](const dataset::StampedPose& a, TimeNs b) { return a.t_ns < b; });
  if (it == gt.end() || it == gt.begin()) return false;
  const auto& a = *(it - 1);
  const double r = static_cast<double>(t - a.t_ns) / static_cast<double>(it->t_ns - a.t_ns);
  out->t_ns = t;
  out->p = (1 - r) * a.p + r * it->p;
  out->q = a.q.slerp(r, it->q);
  return true;
}

}  // namespace skygvins::fusion::testing
