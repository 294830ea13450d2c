// front_end_accuracy: how far the image front end's tracks (estimator/vio/feature_tracker.h) are from
// the points they started on, on forward-camera frames rendered in memory (tools/sim/forward_scene.h)
// with their depth. At a track's first observation the pixel is back-projected with the rendered
// depth to a world point; at every later observation that point is projected with the true camera
// pose, and the tracked pixel's distance from it is the track's drift. The flow scale bias is the
// frame-to-frame tracking error along the true flow, relative to it (sum e.f / sum |f|^2; negative:
// the tracker under-estimates the image motion, which reads as a smaller translation -> VIO scale).
// Points are split by what they sit on: road patches, other (facade) patches, background, and corners
// on a depth discontinuity (occlusion edges, 4 neighbours' depths differ > 3 %: no start point).
// For every track of >= 5 frames, of any kind, the consistency is what the estimator can get from it
// at best: the RMS reprojection error of the one 3D point that fits its pixels best with the true
// poses (linear triangulation); a track that slides along an edge or jumps has no such point.
//   front_end_accuracy --scenario street01 --seed 1 --t0 30 --t1 60 [--front-end key=value]...
//   front_end_accuracy --dataset DIR [--t0 S] [--t1 S] [--tracks-out tracks.csv [--oracle-max-rms PX]
//                      [--truth-pixels SIGMA_PX [--truth-kinds rfbe]]]
// With --dataset the frames are the dataset's own images (cam0/data, `skygvins sim --forward-images`;
// scenario and seed from its dataset.yaml; only depth is rendered), and --tracks-out writes the front
// end's features in the cam0/tracks.csv format, optionally without the tracks whose consistency is
// worse than PX (an oracle, to measure what such tracks cost the estimator: bench/vio/vio_run on a
// copy of the dataset with this tracks.csv). With --truth-pixels the written tracks keep the front end's
// ids, births and deaths but every pixel is the true projection of the track's start point plus Gaussian
// noise of SIGMA_PX (tracks without a start point, on depth edges, are left out): it separates what the
// front end's pixel errors cost the estimator from what its choice and lifetime of tracks cost.
// --truth-kinds limits that to tracks on road (r), facade (f) and background (b); the others keep the
// front end's pixels; depth-edge tracks are left out only with e (default rfbe: all of them).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include "bench/vio_images/front_end_args.h"
#include "estimator/camera/camera_model.h"
#include "estimator/vio/camera_adapter.h"
#include "estimator/vio/feature_tracker.h"
#include "tools/dataset/camera_params.h"
#include "tools/dataset/dataset.h"
#include "tools/sim/forward_scene.h"

using namespace skygvins;

namespace {

[[noreturn]] void Die(const std::string& msg, int code = 1) {
  std::cerr << "front_end_accuracy: " << msg << "\n";
  std::exit(code);
}

enum Kind { kRoad = 0, kFacade, kBackground, kEdge, kKinds };
const char* kKindName[kKinds] = {"road patch", "facade patch", "background", "depth edge"};

struct Track {
  Eigen::Vector3d X_w = Eigen::Vector3d::Zero();
  Kind kind = kBackground;
  Eigen::Vector2d prev_obs = Eigen::Vector2d::Zero(), prev_pred = Eigen::Vector2d::Zero();
  int age = 0;
  std::vector<std::pair<int, Eigen::Vector2d>> obs;  // (frame, pixel)
};

struct Stats {
  int born = 0, edge_born = 0;
  std::vector<double> step_err;              // |frame-to-frame error|, px
  double ef = 0, ff = 0;                     // flow scale bias accumulators
  std::vector<double> rel;                   // e.f / |f|^2 per step with |f| > 3 px
  std::map<int, std::vector<double>> drift;  // age -> |drift|, px
  std::map<int, std::vector<double>> scale;  // age -> tracked / true displacement since birth - 1 (along it)
  std::vector<int> lifetime;
  std::vector<double> rms;  // per track of >= 5 frames: best 3D point's RMS reprojection error, px
  int obs_total = 0, obs_bad = 0;  // observations in those tracks, and in tracks with rms > 2 px
  int obs_all = 0;                 // observations in all tracks
  int epi_tested = 0, epi_rejected = 0;  // tracks that lived the epipolar test's span, and those it ended
};

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}
double Pct(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenario = "street01";
  uint64_t seed = 1;
  double t0 = 30, t1 = 60;
  vio::FrontEndOptions fe;
  std::string err, dataset_dir, tracks_out;
  double oracle_max_rms = 0, truth_sigma = -1;
  std::string truth_kinds = "rfbe";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) Die(a + " needs a value", 2);
      return argv[++i];
    };
    if (a == "--scenario") scenario = next();
    else if (a == "--seed") seed = std::strtoull(next().c_str(), nullptr, 10);
    else if (a == "--t0") t0 = std::atof(next().c_str());
    else if (a == "--t1") t1 = std::atof(next().c_str());
    else if (a == "--dataset") dataset_dir = next();
    else if (a == "--tracks-out") tracks_out = next();
    else if (a == "--oracle-max-rms") oracle_max_rms = std::atof(next().c_str());
    else if (a == "--truth-pixels") truth_sigma = std::atof(next().c_str());
    else if (a == "--truth-kinds") truth_kinds = next();
    else if (a == "--front-end") {
      if (!vio_images::ApplyFrontEnd(next(), &fe, &err)) Die(err, 2);
    } else
      Die("unknown argument '" + a + "'\nusage: front_end_accuracy [--scenario S] [--seed N] [--t0 S] [--t1 S] "
          "[--front-end key=value]...", 2);
  }
  {
    vio::VioOptions check;
    check.front_end = fe;
    if (std::string why; !check.IsValid(&why)) Die("options: " + why, 2);
  }
  dataset::Dataset ds;
  if (!dataset_dir.empty()) {
    if (!dataset::LoadDataset(dataset_dir, &ds, &err)) Die(err);
    if (ds.forward_images.empty()) Die(dataset_dir + ": no forward images");
    scenario = ds.info.scenario;
    seed = ds.info.seed;
    t1 = std::min(t1, NsToSec(ds.info.t_end_ns - ds.info.t_start_ns));
  }
  sim::ForwardScene scene(scenario, seed, dataset_dir.empty() ? t1 + 1 : NsToSec(ds.info.t_end_ns - ds.info.t_start_ns));
  if (!scene.renderer) Die(scene.why);
  const dataset::CameraIntrinsics& K = scene.info.forward.intrinsics;
  camera::CameraParams cp;
  if (!dataset::ToCameraParams(K, &cp, &err)) Die(err);
  std::shared_ptr<const camera::CameraModel> model(camera::MakeCameraModel(cp, &err));
  if (!model) Die(err);
  vio::FeatureTracker tracker(fe, vio::MakeCameraProjection(model));
  const double dt = 1.0 / scene.info.forward.rate_hz;
  std::map<uint64_t, Track> tracks;
  std::vector<Eigen::Isometry3d> poses_c_w;
  std::vector<TimeNs> frame_t;
  std::vector<dataset::FeatureObs> out_rows;
  std::map<int64_t, Eigen::Vector3d> normal;  // landmark (patch) id -> surface normal
  for (size_t k = 0; k < scene.cam->landmarks().size(); ++k) normal[scene.cam->landmarks()[k].id] = scene.cam->normals()[k];
  Stats st[kKinds];
  cv::Mat gray, depth, patch;
  auto project = [&](const Eigen::Isometry3d& T_c_w, const Eigen::Vector3d& X, Eigen::Vector2d* px) {
    const Eigen::Vector3d c = T_c_w * X;
    if (c.z() < 0.1) return false;
    *px = Eigen::Vector2d(K.fx * c.x() / c.z() + K.cx, K.fy * c.y() / c.z() + K.cy);
    return true;
  };
  // Linear triangulation with the true poses, then the RMS reprojection error.
  auto consistency = [&](const Track& tr) {
    Eigen::MatrixXd A(2 * tr.obs.size(), 4);
    for (size_t i = 0; i < tr.obs.size(); ++i) {
      const Eigen::Matrix<double, 3, 4> P = poses_c_w[tr.obs[i].first].matrix().topRows<3>();
      const double x = (tr.obs[i].second.x() - K.cx) / K.fx, y = (tr.obs[i].second.y() - K.cy) / K.fy;
      A.row(2 * i) = x * P.row(2) - P.row(0);
      A.row(2 * i + 1) = y * P.row(2) - P.row(1);
    }
    const Eigen::Vector4d h = Eigen::JacobiSVD<Eigen::MatrixXd>(A, Eigen::ComputeFullV).matrixV().col(3);
    if (std::abs(h.w()) < 1e-12) return 1e9;
    const Eigen::Vector3d X = h.head<3>() / h.w();
    double ss = 0;
    for (const auto& [f, z] : tr.obs) {
      Eigen::Vector2d px;
      if (!project(poses_c_w[f], X, &px)) return 1e9;
      ss += (px - z).squaredNorm();
    }
    return std::sqrt(ss / static_cast<double>(tr.obs.size()));
  };
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, std::max(truth_sigma, 0.0));
  auto finish = [&](uint64_t id, const Track& tr) {
    Stats& s = st[tr.kind];
    s.lifetime.push_back(tr.age);
    s.obs_all += static_cast<int>(tr.obs.size());
    if (fe.epipolar_span_frames > 0 && static_cast<int>(tr.obs.size()) >= fe.epipolar_span_frames) s.epi_tested++;
    const double r = tr.obs.size() >= 5 ? consistency(tr) : 0.0;
    if (!tracks_out.empty() && (oracle_max_rms <= 0 || r <= oracle_max_rms)) {
      for (const auto& [f, z] : tr.obs) {
        Eigen::Vector2d px = z;
        if (truth_sigma >= 0 && truth_kinds.find("rfbe"[tr.kind]) != std::string::npos) {
          if (tr.kind == kEdge || !project(poses_c_w[f], tr.X_w, &px)) continue;
          px += Eigen::Vector2d(noise(rng), noise(rng));
        }
        out_rows.push_back({frame_t[f], static_cast<int64_t>(id), px.x(), px.y()});
      }
    }
    if (tr.obs.size() < 5) return;
    s.rms.push_back(r);
    s.obs_total += static_cast<int>(tr.obs.size());
    if (r > 2.0) s.obs_bad += static_cast<int>(tr.obs.size());
  };
  int frames = 0;
  double features = 0, reanchored = 0;
  size_t next_image = 0;
  cv::Mat rendered;
  for (int k = 0;; ++k) {
    double t = t0 + k * dt;
    TimeNs t_ns = ds.info.t_start_ns + SecToNs(t);
    if (!dataset_dir.empty()) {
      while (next_image < ds.forward_images.size() && ds.forward_images[next_image].t_ns < ds.info.t_start_ns + SecToNs(t0))
        ++next_image;
      if (next_image >= ds.forward_images.size()) break;
      t_ns = ds.forward_images[next_image].t_ns;
      t = NsToSec(t_ns - ds.info.t_start_ns);
      if (!dataset::ReadPng(ds.forward_images[next_image++].path, false, &gray, &err)) Die(err);
    }
    if (t > t1) break;
    const Eigen::Isometry3d T_w_c = scene.T_w_c(t);
    const Eigen::Isometry3d T_c_w = T_w_c.inverse();
    poses_c_w.push_back(T_c_w);
    frame_t.push_back(t_ns);
    scene.renderer->Render(T_w_c, seed * 1000003ULL + static_cast<uint64_t>(k), dataset_dir.empty() ? &gray : &rendered,
                           &depth, &patch);
    const auto obs = tracker.Track({gray.cols, gray.rows, static_cast<int>(gray.step), gray.ptr<uint8_t>(0)});
    ++frames;
    features += static_cast<double>(obs.size());
    reanchored += tracker.last_reanchored();
    for (uint64_t id : tracker.last_epipolar_rejected()) {
      const auto it = tracks.find(id);
      if (it != tracks.end()) st[it->second.kind].epi_rejected++;
    }
    std::map<uint64_t, Track> alive;
    for (const auto& o : obs) {
      const Eigen::Vector2d z(o.u, o.v);
      auto it = tracks.find(o.id);
      if (it == tracks.end()) {
        // New corner: bilinear depth if the four neighbours agree, else an occlusion edge.
        const int x = static_cast<int>(std::floor(o.u)), y = static_cast<int>(std::floor(o.v));
        if (x < 0 || y < 0 || x + 1 >= depth.cols || y + 1 >= depth.rows) continue;
        const float d00 = depth.at<float>(y, x), d01 = depth.at<float>(y, x + 1), d10 = depth.at<float>(y + 1, x),
                    d11 = depth.at<float>(y + 1, x + 1);
        const float lo = std::min({d00, d01, d10, d11}), hi = std::max({d00, d01, d10, d11});
        const int pid = patch.at<int>(cvRound(o.v), cvRound(o.u));
        Track tr;
        tr.obs.push_back({k, z});
        if (!std::isfinite(hi) || hi > 1.03f * lo) {
          tr.kind = kEdge;  // no start point: only the consistency is measured
          st[kEdge].born++;
          st[pid >= 0 ? kFacade : kBackground].edge_born++;
          alive[o.id] = tr;
          continue;
        }
        const double ax = o.u - x, ay = o.v - y;
        const double d = (1 - ay) * ((1 - ax) * d00 + ax * d01) + ay * ((1 - ax) * d10 + ax * d11);
        tr.X_w = T_w_c * Eigen::Vector3d((o.u - K.cx) / K.fx * d, (o.v - K.cy) / K.fy * d, d);
        // Road patches face up (tools/sim/camera_sim.cc), facade patches sideways.
        const auto n = normal.find(pid);
        tr.kind = pid < 0 || n == normal.end() ? kBackground : (n->second.normalized().z() > 0.7 ? kRoad : kFacade);
        tr.prev_obs = z;
        tr.prev_pred = z;
        st[tr.kind].born++;
        alive[o.id] = tr;
        continue;
      }
      Track tr = it->second;
      tr.obs.push_back({k, z});
      if (tr.kind == kEdge) {
        ++tr.age;
        alive[o.id] = tr;
        continue;
      }
      Eigen::Vector2d pred;
      if (!project(T_c_w, tr.X_w, &pred)) continue;
      ++tr.age;
      Stats& s = st[tr.kind];
      const Eigen::Vector2d e = (z - tr.prev_obs) - (pred - tr.prev_pred), f = pred - tr.prev_pred;
      s.step_err.push_back(e.norm());
      s.ef += e.dot(f);
      s.ff += f.squaredNorm();
      if (f.norm() > 3) s.rel.push_back(e.dot(f) / f.squaredNorm());
      const Eigen::Vector2d total = pred - tr.obs.front().second;
      for (int a : {1, 3, 5, 10, 20, 40})
        if (tr.age == a) {
          s.drift[a].push_back((z - pred).norm());
          if (total.norm() > 5) s.scale[a].push_back((z - tr.obs.front().second).dot(total) / total.squaredNorm() - 1);
        }
      tr.prev_obs = z;
      tr.prev_pred = pred;
      alive[o.id] = tr;
    }
    for (const auto& [id, tr] : tracks)
      if (!alive.count(id)) finish(id, tr);
    tracks = std::move(alive);
  }
  for (const auto& [id, tr] : tracks) finish(id, tr);
  if (!tracks_out.empty()) {
    std::stable_sort(out_rows.begin(), out_rows.end(), [](const dataset::FeatureObs& a, const dataset::FeatureObs& b) {
      return a.t_ns < b.t_ns || (a.t_ns == b.t_ns && a.track_id < b.track_id);
    });
    std::ofstream f(tracks_out);
    dataset::WriteTracksCsvHeader(f);
    for (const auto& o : out_rows) dataset::WriteTracksCsvRow(f, o);
    if (!f) Die("cannot write " + tracks_out);
  }
  std::printf("front_end_accuracy %s seed %llu, t %.1f..%.1f s (%d frames, %.0f features/frame); options: "
              "max_features %d min_distance %.0f ransac %.2f klt_window %d levels %d quality %.3f subpixel %d; "
              "reference mode %d patch %d max_age %d max_scale %.2f min_zncc %.2f max_correction %.2f drop %d "
              "(%.1f re-anchored/frame)\n",
              scenario.c_str(), static_cast<unsigned long long>(seed), t0, t1, frames, features / frames, fe.max_features,
              fe.min_distance_px, fe.ransac_threshold_px, fe.klt_window, fe.klt_pyramid_levels, fe.corner_quality,
              fe.subpixel_corners ? 1 : 0, fe.reference_mode, fe.reference_patch_px, fe.reference_max_age,
              fe.reference_max_scale, fe.reference_min_zncc, fe.reference_max_correction_px, fe.reference_drop_failed ? 1 : 0,
              reanchored / frames);
  std::printf("%-13s %6s %5s %7s %8s %8s %9s %8s %6s %6s %6s %7s | drift median/p90 px at age 1 3 5 10 20 40\n",
              "on", "born", "edge", "life_md", "step_md", "step_p90", "flow_bias", "bias_md", "n>=5", "rms_md", "rms_90",
              "bad_obs");
  for (int k = 0; k < kKinds; ++k) {
    const Stats& s = st[k];
    std::vector<double> life(s.lifetime.begin(), s.lifetime.end());
    std::printf("%-13s %6d %5d %7.1f %8.3f %8.3f %8.2f%% %7.2f%% %6zu %6.2f %6.2f %6.1f%% |", kKindName[k], s.born,
                s.edge_born, Median(life), Median(s.step_err), Pct(s.step_err, 0.9), s.ff > 0 ? 100.0 * s.ef / s.ff : NAN,
                100.0 * Median(s.rel), s.rms.size(), Median(s.rms), Pct(s.rms, 0.9),
                s.obs_total ? 100.0 * s.obs_bad / s.obs_total : 0.0);
    for (int a : {1, 3, 5, 10, 20, 40}) {
      const auto it = s.drift.find(a);
      if (it == s.drift.end()) std::printf("   -/-  ");
      else std::printf(" %.2f/%.2f", Median(it->second), Pct(it->second, 0.9));
    }
    std::printf(" | disp. scale md/mean at 5 10 20:");
    for (int a : {5, 10, 20}) {
      const auto it = s.scale.find(a);
      if (it == s.scale.end() || it->second.empty()) std::printf("   -/-  ");
      else {
        double m = 0;
        for (double x : it->second) m += x;
        std::printf(" %.1f/%.1f%%", 100 * Median(it->second), 100 * m / static_cast<double>(it->second.size()));
      }
    }
    std::printf("\n");
  }
  std::printf("observations per kind (share):");
  int obs_sum = 0;
  for (const Stats& s : st) obs_sum += s.obs_all;
  for (int k = 0; k < kKinds; ++k)
    std::printf(" %s %d (%.1f%%)", kKindName[k], st[k].obs_all, obs_sum ? 100.0 * st[k].obs_all / obs_sum : 0.0);
  std::printf("\n");
  if (fe.epipolar_span_frames > 0) {
    std::printf("epipolar test (span %d frames, %.2f px), tracks lived the span / ended by it:",
                fe.epipolar_span_frames, fe.epipolar_threshold_px);
    for (int k = 0; k < kKinds; ++k)
      std::printf(" %s %d / %d (%.0f%%)", kKindName[k], st[k].epi_tested, st[k].epi_rejected,
                  st[k].epi_tested ? 100.0 * st[k].epi_rejected / st[k].epi_tested : 0.0);
    std::printf("\n");
  }
  return 0;
}
