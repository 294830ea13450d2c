// Rendered forward-camera images (tools/sim/forward_render.h):
// - geometry: each visible, unoccluded landmark's patch is drawn at its true projection, at its depth;
// - `--forward-images` is deterministic and leaves every other simulator output byte-identical;
// - the image front end (estimator/vio/feature_tracker) run on a rendered sequence tracks points whose
//   positions agree with the ground-truth projections of the 3-D points they started on.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <opencv2/core.hpp>

#include "estimator/camera/camera_model.h"
#include "estimator/vio/camera_adapter.h"
#include "estimator/vio/feature_tracker.h"
#include "tools/dataset/camera_params.h"
#include "tools/dataset/dataset.h"
#include "tools/sim/camera_sim.h"
#include "tools/sim/forward_render.h"
#include "tools/sim/forward_scene.h"
#include "tools/sim/scenario.h"
#include "tools/sim/simulator.h"

namespace skygvins::sim {
namespace {

// The simulator's world, trajectory and landmarks for a scenario, in memory.
struct Scene : ForwardScene {
  Scene(const std::string& scenario, uint64_t seed, double duration_s) : ForwardScene(scenario, seed, duration_s) {
    EXPECT_TRUE(renderer) << why;
  }
};

TEST(ForwardRender, RejectsModelsItCannotDraw) {
  Scene s("street03", 1, 20);
  auto K = s.info.forward.intrinsics;
  K.k[0] = 0.1;
  std::string err;
  EXPECT_FALSE(ForwardRenderer::Create(s.world, *s.traj, *s.cam, K, ForwardLook{}, &err));
  EXPECT_NE(err.find("k:"), std::string::npos) << err;
  K = s.info.forward.intrinsics;
  K.model = "kannala_brandt";
  EXPECT_FALSE(ForwardRenderer::Create(s.world, *s.traj, *s.cam, K, ForwardLook{}, &err));
  EXPECT_NE(err.find("model:"), std::string::npos) << err;
}

TEST(ForwardRender, PatchesAreDrawnAtTheTrueProjectionAndDepth) {
  Scene s("street01", 1, 60);
  const auto& K = s.info.forward.intrinsics;
  int checked = 0, hit = 0, sky = 0, ground_ok = 0, ground = 0;
  for (double t : {5.0, 25.0, 40.0, 55.0}) {
    const Eigen::Isometry3d T_w_c = s.T_w_c(t);
    cv::Mat img, depth, ids;
    ForwardRenderStats st;
    s.renderer->Render(T_w_c, 42, &img, &depth, &ids, &st);
    ASSERT_EQ(img.type(), CV_8UC1);
    ASSERT_EQ(img.cols, K.width);
    ASSERT_EQ(img.rows, K.height);
    EXPECT_GT(st.patches, 20) << "t=" << t;
    const Eigen::Vector3d c = T_w_c.translation();
    for (size_t k = 0; k < s.cam->landmarks().size(); ++k) {
      const Eigen::Vector3d p = s.cam->landmarks()[k].p_w;
      const Eigen::Vector3d d = p - c;
      const double dist = d.norm();
      if (dist > 30 || dist < 2 || s.cam->normals()[k].dot(d) > -0.3 * dist) continue;  // well facing
      const Eigen::Vector3d p_c = T_w_c.inverse() * p;
      Eigen::Vector2d uv;
      if (!ProjectPinhole(K, p_c, &uv) || uv.x() < 2 || uv.y() < 2 || uv.x() > K.width - 3 || uv.y() > K.height - 3)
        continue;
      if (s.world.Occluded(c, d / dist, dist - 0.05)) continue;
      const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
      ++checked;
      // Another, nearer patch may cover this one; otherwise it must be this landmark at its depth.
      const int32_t id = ids.at<int32_t>(v, u);
      if (id == s.cam->landmarks()[k].id) {
        ++hit;
        EXPECT_NEAR(depth.at<float>(v, u), p_c.z(), 0.03 + 0.02 * p_c.z()) << "landmark " << id;
      }
    }
    // Upper image rows in open street: sky at infinite depth; lower rows: surfaces at finite depth.
    for (int u = 0; u < K.width; u += 16) {
      if (std::isinf(depth.at<float>(0, u))) ++sky;
      const float z = depth.at<float>(K.height - 1, u);
      ++ground;
      // Bottom row: the road/ground 0.8 m below the camera (sway aside): z = 0.8 fy / (v - cy).
      if (ids.at<int32_t>(K.height - 1, u) < 0 && std::abs(z - 0.8 * K.fy / (K.height - 1 - K.cy)) < 0.25) ++ground_ok;
    }
  }
  EXPECT_GT(checked, 100);
  EXPECT_GT(hit, 0.9 * checked) << hit << " of " << checked;
  EXPECT_GT(sky, 10);
  EXPECT_GT(ground_ok, 0.6 * ground);
}

std::map<std::string, std::string> Files(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::ifstream f(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    out[std::filesystem::relative(e.path(), dir).string()] = ss.str();
  }
  return out;
}

TEST(ForwardRender, DeterministicAndLeavesOtherOutputsUnchanged) {
  const std::string base = std::string(SKYGVINS_BINARY_DIR) + "/tests/tools/forward_images_";
  std::map<std::string, std::string> f[4];
  const bool images[4] = {true, true, false, true};
  const uint64_t seeds[4] = {5, 5, 5, 6};
  for (int k = 0; k < 4; ++k) {
    SimOptions o;
    o.scenario = "street01";
    o.seed = seeds[k];
    o.duration_s = 2;
    o.write_gnss = false;
    o.write_sky = false;
    o.forward_images = images[k];
    o.out_dir = base + std::to_string(k);
    std::filesystem::remove_all(o.out_dir);
    std::string err;
    ASSERT_TRUE(RunSimulation(o, &err)) << err;
    f[k] = Files(o.out_dir);
    std::filesystem::remove_all(o.out_dir);
  }
  EXPECT_EQ(f[0], f[1]);
  ASSERT_EQ(f[0].count("cam0/data.csv"), 1u);
  const std::string first = "cam0/data/1401415200000000000.png";
  ASSERT_EQ(f[0].count(first), 1u);
  EXPECT_EQ(f[0].size(), f[2].size() + 21u + 1u);  // 21 frames + their list
  EXPECT_NE(f[0].at(first), f[3].at(first));       // another seed: other landmarks and noise
  for (const auto& [name, bytes] : f[2]) {
    if (name == "dataset.yaml") continue;
    EXPECT_EQ(f[0].at(name), bytes) << name << " changed by --forward-images";
  }
  std::string yaml = f[0].at("dataset.yaml");
  const std::string line = "    images: true  # cam0/data/<t_ns>.png, listed in cam0/data.csv\n";
  ASSERT_NE(yaml.find(line), std::string::npos);
  yaml.erase(yaml.find(line), line.size());
  EXPECT_EQ(yaml, f[2].at("dataset.yaml"));
}

// The image front end on a rendered sequence: every tracked point whose first pixel lies on a
// landmark patch is a known 3-D point (ray through the pixel intersected with the patch plane); its
// later tracked positions must agree with that point's ground-truth projections.
struct FrontEndStats {
  double median = 0, p95 = 0, outliers = 0, median_far = 0;
};

void RunFrontEnd(const vio::FrontEndOptions& fe, FrontEndStats* out) {
  Scene s("street01", 1, 60);
  const auto& K = s.info.forward.intrinsics;
  camera::CameraParams cp;
  std::string err;
  ASSERT_TRUE(dataset::ToCameraParams(K, &cp, &err)) << err;
  std::shared_ptr<const camera::CameraModel> model(camera::MakeCameraModel(cp, &err));
  ASSERT_TRUE(model) << err;
  vio::FeatureTracker tracker(fe, vio::MakeCameraProjection(model));
  struct Start {
    Eigen::Vector3d p_w;
    bool on_patch;
    double start_depth = 0;  // camera z when first seen, m
  };
  std::map<uint64_t, Start> start;
  std::vector<double> err_px, err_far;
  int frames = 0, total_features = 0, long_tracks = 0;
  std::map<uint64_t, int> len;
  const double rate = 10, t0 = 30;  // in the city
  for (int f = 0; f < 40; ++f) {
    const double t = t0 + f / rate;
    const Eigen::Isometry3d T_w_c = s.T_w_c(t);
    cv::Mat img, depth, ids;
    s.renderer->Render(T_w_c, 1000 + f, &img, &depth, &ids);
    const vio::GrayImageView view{img.cols, img.rows, static_cast<int>(img.step), img.ptr<uint8_t>(0)};
    const auto feats = tracker.Track(view);
    ++frames;
    total_features += static_cast<int>(feats.size());
    for (const auto& o : feats) {
      ++len[o.id];
      auto it = start.find(o.id);
      if (it == start.end()) {
        const int u = std::clamp(static_cast<int>(std::lround(o.u)), 0, K.width - 1);
        const int v = std::clamp(static_cast<int>(std::lround(o.v)), 0, K.height - 1);
        const int32_t lid = ids.at<int32_t>(v, u);
        Start st{Eigen::Vector3d::Zero(), lid >= 0};
        if (st.on_patch) {
          // Patch plane: the landmark's plane, 2 cm in front (forward_render.cc).
          const Eigen::Vector3d n = s.cam->normals()[static_cast<size_t>(lid)].normalized();
          const Eigen::Vector3d q = s.cam->landmarks()[static_cast<size_t>(lid)].p_w + 0.02 * n;
          const Eigen::Vector3d ray = T_w_c.linear() * Eigen::Vector3d((o.u - K.cx) / K.fx, (o.v - K.cy) / K.fy, 1);
          const Eigen::Vector3d c = T_w_c.translation();
          st.p_w = c + ray * (n.dot(q - c) / n.dot(ray));
          st.start_depth = (T_w_c.inverse() * st.p_w).z();
        }
        start.emplace(o.id, st);
        continue;
      }
      if (!it->second.on_patch) continue;
      Eigen::Vector2d uv;
      ASSERT_TRUE(ProjectPinhole(K, T_w_c.inverse() * it->second.p_w, &uv));
      err_px.push_back((uv - Eigen::Vector2d(o.u, o.v)).norm());
      if (it->second.start_depth >= 10) err_far.push_back(err_px.back());
    }
  }
  for (const auto& [id, n] : len) long_tracks += n >= 10;
  ASSERT_GT(err_px.size(), 1000u);
  ASSERT_GT(err_far.size(), 300u);
  std::sort(err_px.begin(), err_px.end());
  std::sort(err_far.begin(), err_far.end());
  const double med_far = err_far[err_far.size() / 2];
  const double med = err_px[err_px.size() / 2], p95 = err_px[err_px.size() * 95 / 100];
  const double outliers = static_cast<double>(std::count_if(err_px.begin(), err_px.end(), [](double e) { return e > 3; })) / err_px.size();
  int on_patch = 0;
  for (const auto& [id, st] : start) on_patch += st.on_patch;
  std::printf("front end (KLT window %d) on rendered street01: %.1f features/frame, %zu starts (%d on patches), %d tracks >= 10 frames,\n"
              "  error vs truth over %zu observations: median %.3f px, p95 %.3f px, > 3 px %.2f %%;"
              " points first seen >= 10 m away: median %.3f px\n",
              fe.klt_window, static_cast<double>(total_features) / frames, start.size(), on_patch, long_tracks, err_px.size(), med, p95,
              100 * outliers, med_far);
  EXPECT_GT(static_cast<double>(total_features) / frames, 80);
  EXPECT_GT(on_patch, 0.6 * start.size());  // corners come from the landmark patches, not the background
  EXPECT_GT(long_tracks, 50);
  *out = {med, p95, outliers, med_far};
}

TEST(ForwardRender, FrontEndTracksMatchGroundTruthProjections) {
  FrontEndStats st;
  RunFrontEnd(vio::FrontEndOptions{}, &st);
  // Measured with the default front end (VINS-Mono 21 px window, forward-backward check): median 0.65 px,
  // p95 5.0 px, 10.9 % above 3 px; points first seen >= 10 m away 0.49 px (frame-to-frame KLT, about
  // 0.1 px per step, accumulates along the track). Most of the error is KLT drift on near road patches,
  // whose perspective changes 5-10 % per frame: the translation-only window follows the deformed texture
  // off the point (smaller windows drift less: 15 px gives median 0.53 px, 7.4 % above 3 px).
  EXPECT_LT(st.median, 0.8);
  EXPECT_LT(st.median_far, 0.6);
  EXPECT_LT(st.outliers, 0.15);
}

// The window the image benches use (bench/vio_images): a 15 px window drifts less on the deforming road
// patches than the 21 px default, here and in the VIO runs (street03: ATE 2.2 % -> 0.8 %).
TEST(ForwardRender, SmallerKltWindowDriftsLessOnRenderedRoad) {
  vio::FrontEndOptions fe;
  FrontEndStats def, small;
  RunFrontEnd(fe, &def);
  fe.klt_window = 15;
  RunFrontEnd(fe, &small);
  EXPECT_LT(small.median, def.median);
  EXPECT_LT(small.outliers, def.outliers);
  EXPECT_LT(small.median, 0.6);
  EXPECT_LT(small.outliers, 0.09);
}

}  // namespace
}  // namespace skygvins::sim
