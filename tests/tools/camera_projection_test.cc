// Forward-camera tracks: with the true pose the landmark projections have zero residual (noiseless
// run), the noisy run has the configured pixel noise, and track lifetimes are realistic.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "tools/dataset/dataset.h"
#include "tools/sim/camera_sim.h"
#include "tools/sim/simulator.h"

namespace skygvins::sim {
namespace {

struct Residuals {
  double rms = 0, max = 0;
  size_t n = 0;
  double mean_track_len = 0, mean_per_frame = 0;
};

Residuals Check(const std::string& dir) {
  dataset::Dataset d;
  std::string err;
  EXPECT_TRUE(dataset::LoadDataset(dir, &d, &err)) << err;
  std::vector<dataset::Landmark> lms;
  std::vector<dataset::TrackLandmark> tl;
  EXPECT_TRUE(dataset::ReadLandmarksCsv(dir + "/cam0/landmarks.csv", &lms, &err)) << err;
  EXPECT_TRUE(dataset::ReadTrackLandmarksCsv(dir + "/cam0/track_landmarks.csv", &tl, &err)) << err;
  std::map<int64_t, Eigen::Vector3d> lm_pos;
  for (const auto& l : lms) lm_pos[l.id] = l.p_w;
  std::map<int64_t, int64_t> track_lm;
  for (const auto& t : tl) track_lm[t.track_id] = t.landmark_id;
  std::map<TimeNs, const dataset::StampedPose*> gt;
  for (const auto& p : d.groundtruth) gt[p.t_ns] = &p;
  Residuals r;
  double sq = 0;
  std::map<int64_t, int> lens;
  std::map<TimeNs, int> frames;
  for (const auto& o : d.tracks) {
    const auto* pose = gt.at(o.t_ns);
    Eigen::Isometry3d T_w_b = Eigen::Isometry3d::Identity();
    T_w_b.linear() = pose->q.toRotationMatrix();
    T_w_b.translation() = pose->p;
    const Eigen::Vector3d p_c = (T_w_b * d.info.forward.T_b_c).inverse() * lm_pos.at(track_lm.at(o.track_id));
    Eigen::Vector2d uv;
    EXPECT_TRUE(ProjectPinhole(d.info.forward.intrinsics, p_c, &uv));
    const double e = (uv - Eigen::Vector2d(o.u, o.v)).norm();
    sq += e * e;
    r.max = std::max(r.max, e);
    ++r.n;
    ++lens[o.track_id];
    ++frames[o.t_ns];
  }
  r.rms = std::sqrt(sq / std::max<size_t>(1, r.n));
  r.mean_track_len = static_cast<double>(r.n) / std::max<size_t>(1, lens.size());
  r.mean_per_frame = static_cast<double>(r.n) / std::max<size_t>(1, frames.size());
  return r;
}

TEST(CameraProjection, TruePoseGivesZeroResidualAndNoiseHasItsSigma) {
  const std::string base = std::string(SKYGVINS_BINARY_DIR) + "/tests/tools/camera_projection_";
  SimOptions o;
  o.scenario = "street01";
  o.seed = 2;
  o.duration_s = 40;
  o.write_gnss = o.write_sky = false;
  o.noiseless = true;
  o.out_dir = base + "clean";
  std::string err;
  ASSERT_TRUE(RunSimulation(o, &err)) << err;
  const Residuals clean = Check(o.out_dir);
  EXPECT_GT(clean.n, 10000u);
  // Only the text rounding of the files remains (u,v 1e-4 px, poses 1e-6 m / 1e-9).
  EXPECT_LT(clean.max, 0.01);
  o.noiseless = false;
  o.out_dir = base + "noisy";
  ASSERT_TRUE(RunSimulation(o, &err)) << err;
  const Residuals noisy = Check(o.out_dir);
  // 2-D residual of N(0, 0.5 px) per axis: rms = 0.5 * sqrt(2).
  EXPECT_NEAR(noisy.rms, 0.5 * std::sqrt(2.0), 0.03);
  // Realistic tracker: tens of features per frame, tracks of several frames but not forever.
  EXPECT_GT(noisy.mean_per_frame, 60);
  EXPECT_LE(noisy.mean_per_frame, 150);
  EXPECT_GT(noisy.mean_track_len, 5);
  EXPECT_LT(noisy.mean_track_len, 60);
  std::filesystem::remove_all(base + "clean");
  std::filesystem::remove_all(base + "noisy");
}

}  // namespace
}  // namespace skygvins::sim
