#include "tools/sim/simulator.h"

#include <algorithm>
#include <ctime>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>

#include <opencv2/core.hpp>

#include "estimator/gnss/ephemeris.h"
#include "tools/dataset/dataset.h"
#include "tools/sim/camera_sim.h"
#include "tools/sim/forward_render.h"
#include "tools/sim/imu_sim.h"
#include "tools/sim/scenario.h"
#include "tools/sim/sensor_hooks.h"
#include "tools/sim/trajectory.h"
#include "tools/sim/world.h"

namespace skygvins::sim {
namespace {

Eigen::Isometry3d MakePose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

bool Fail(std::string* error, const std::string& msg) {
  if (error) *error = msg;
  return false;
}

}  // namespace

dataset::DatasetInfo MakeDatasetInfo(const SimOptions& opt) {
  dataset::DatasetInfo d;
  d.scenario = opt.scenario;
  d.seed = opt.seed;
  d.duration_s = opt.duration_s;
  d.t_start_ns = opt.t_start_ns;
  d.t_end_ns = opt.t_start_ns + SecToNs(opt.duration_s);
  d.anchor_lat_deg = opt.anchor_lat_deg;
  d.anchor_lon_deg = opt.anchor_lon_deg;
  d.anchor_height_m = opt.anchor_height_m;
  d.generator = "skygvins sim";
  d.imu.rate_hz = opt.imu_rate_hz;
  if (opt.noiseless) {
    d.imu.accelerometer_noise_density = d.imu.accelerometer_random_walk = 0;
    d.imu.gyroscope_noise_density = d.imu.gyroscope_random_walk = 0;
  }
  // Forward camera: 752x480 global-shutter pinhole (EuRoC-like), 0.25 m ahead, 0.3 m up, looking along +x_b.
  d.forward.enabled = opt.camera_rate_hz > 0;
  d.forward.rate_hz = opt.camera_rate_hz;
  d.forward.pixel_noise_px = opt.noiseless ? 0.0 : 0.5;
  d.forward.images = d.forward.enabled && opt.forward_images;
  d.forward.intrinsics = {"pinhole", 752, 480, 420.0, 420.0, 375.5, 239.5, 0.0, {0, 0, 0, 0}, 0.0};
  Eigen::Matrix3d R_b_fc;
  R_b_fc << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // columns: camera x = -y_b, y = -z_b, z = +x_b
  d.forward.T_b_c = MakePose(R_b_fc, {0.25, 0, 0.3});
  // Sky camera: the reference 190 deg fisheye of ALGORITHMS.md (M2DGR), looking up, image "down" = forward.
  d.sky.enabled = opt.write_sky && opt.sky_rate_hz > 0;
  d.sky.rate_hz = opt.sky_rate_hz;
  d.sky.intrinsics = {"kannala_brandt", 1280, 1024, 542.993, 541.388, 629.003, 503.718, 0.0,
                      {-0.057964, -0.026466, 0.011980, -0.003041}, 190.0};
  Eigen::Matrix3d R_b_sc;
  R_b_sc << 0, 1, 0, -1, 0, 0, 0, 0, 1;  // columns: camera x = -y_b, y = +x_b, z = +z_b
  d.sky.T_b_c = MakePose(R_b_sc, {0, 0, 0.6});
  d.gnss.enabled = opt.write_gnss && opt.gnss_rate_hz > 0;
  d.gnss.rate_hz = opt.gnss_rate_hz;
  d.gnss.p_b_ant = Eigen::Vector3d(-0.2, 0, 0.7);
  d.gnss.orbit_source = opt.nav_file.empty() ? "nominal" : std::filesystem::path(opt.nav_file).filename().string();
  if (opt.noiseless) d.gnss.code_noise_m = d.gnss.doppler_noise_hz = 0;
  return d;
}

bool RunSimulation(const SimOptions& options, std::string* error) {
  namespace fs = std::filesystem;
  SimOptions opt = options;
  ScenarioParams sp;
  if (!GetScenario(opt.scenario, &sp)) {
    std::string names;
    for (const auto& n : ScenarioNames()) names += (names.empty() ? "" : ", ") + n;
    return Fail(error, "--scenario: unknown '" + opt.scenario + "' (known: " + names + ")");
  }
  if (!(opt.duration_s > 0 && opt.duration_s <= 6 * 3600)) return Fail(error, "--duration: must be in (0, 21600] s");
  if (opt.out_dir.empty()) return Fail(error, "--out: missing");
  for (double r : {opt.camera_rate_hz, opt.sky_rate_hz, opt.gnss_rate_hz}) {
    if (r < 0 || r > opt.imu_rate_hz) return Fail(error, "sensor rates must be in [0, imu rate]");
  }
  std::error_code ec;
  fs::create_directories(fs::path(opt.out_dir) / "cam0", ec);
  if (ec) return Fail(error, opt.out_dir + ": cannot create: " + ec.message());
  // Broadcast orbits first: with --nav the start time moves into the file's coverage.
  std::unique_ptr<gnss::EphemerisStore> nav;
  if (opt.write_gnss && opt.gnss_rate_hz > 0 && !PrepareGnssNav(&opt, &nav, error)) return false;
  const dataset::DatasetInfo info = MakeDatasetInfo(opt);
  if (std::string why; !dataset::ValidateDatasetInfo(info, &why)) return Fail(error, "dataset.yaml: " + why);
  const auto P = [&](const char* f) { return (fs::path(opt.out_dir) / f).string(); };

  World world;
  Route route;
  BuildScenario(sp, opt.seed, opt.duration_s * sp.speed_mps + 100, &world, &route);
  TrajectoryOptions topt;
  topt.speed_mps = sp.speed_mps;
  topt.seed = opt.seed;
  const Trajectory traj(route, opt.duration_s, topt);

  ImuSim imu(info.imu, opt.seed, opt.noiseless);
  CameraSimOptions copt;
  copt.noiseless = opt.noiseless;
  std::unique_ptr<ForwardCameraSim> cam;
  if (info.forward.enabled) cam = std::make_unique<ForwardCameraSim>(world, traj, info.forward, opt.seed, copt);

  std::unique_ptr<ForwardRenderer> fwd;
  std::ofstream img_list;
  if (info.forward.images) {
    std::string why;
    fwd = ForwardRenderer::Create(world, traj, *cam, info.forward.intrinsics, ForwardLook{}, &why);
    if (!fwd) return Fail(error, "cameras.forward.intrinsics: " + why);
    // A fresh image folder: stale images of an earlier run would mix with this one.
    const fs::path dir = fs::path(opt.out_dir) / dataset::kForwardImagesDir;
    if (fs::exists(dir, ec))
      for (const auto& e : fs::directory_iterator(dir, ec))
        if (e.path().extension() == ".png") fs::remove(e.path(), ec);
    fs::create_directories(dir, ec);
    if (ec) return Fail(error, dir.string() + ": cannot create: " + ec.message());
    img_list.open(P(dataset::kForwardImagesCsv), std::ios::binary);
    dataset::WriteImageListHeader(img_list);
  }
  double render_s = 0, png_s = 0;
  int64_t rendered = 0;
  cv::Mat fwd_img;

  SensorContext ctx{opt, info, world, traj, nav.get()};
  std::unique_ptr<SensorHook> gnss, sky;
  if (info.gnss.enabled) {
    gnss = MakeGnssHook(ctx, error);
    if (!gnss) return false;
  }
  if (info.sky.enabled) {
    sky = MakeSkyHook(ctx, error);
    if (!sky) return false;
  }

  std::ofstream imu_f(P(dataset::kImuFile), std::ios::binary);
  std::ofstream gt_f(P(dataset::kGroundTruthFile), std::ios::binary);
  std::ofstream tr_f(P(dataset::kTracksFile), std::ios::binary);
  std::ofstream bias_f(P("imu_bias_truth.csv"), std::ios::binary);
  dataset::WriteImuCsvHeader(imu_f);
  gt_f << "# timestamp tx ty tz qx qy qz qw  (T_w_b, ENU at the anchor of dataset.yaml)\n";
  dataset::WriteTracksCsvHeader(tr_f);
  bias_f << "#timestamp [ns],bg_x,bg_y,bg_z [rad/s],ba_x,ba_y,ba_z [m/s^2]\n";

  const TimeNs t0 = opt.t_start_ns;
  const TimeNs t_end = t0 + SecToNs(opt.duration_s);
  struct Stream {
    double rate;
    int64_t k = 0;
    TimeNs Next(TimeNs start) const { return start + static_cast<TimeNs>(std::llround(k * 1e9 / rate)); }
  };
  Stream s_imu{opt.imu_rate_hz}, s_cam{opt.camera_rate_hz}, s_sky{opt.sky_rate_hz}, s_gnss{opt.gnss_rate_hz};
  std::vector<dataset::FeatureObs> obs;
  double next_report = 0.0;
  char buf[256];
  while (true) {
    const TimeNs t_imu = s_imu.Next(t0);
    const TimeNs t_cam = cam ? s_cam.Next(t0) : t_end + 1;
    const TimeNs t_sky = sky ? s_sky.Next(t0) : t_end + 1;
    const TimeNs t_gnss = gnss ? s_gnss.Next(t0) : t_end + 1;
    const TimeNs t = std::min({t_imu, t_cam, t_sky, t_gnss});
    if (t > t_end) break;
    const double ts = NsToSec(t - t0);
    if (t == t_imu) {
      const TrajectoryState st = traj.At(ts);
      dataset::WriteImuCsvRow(imu_f, imu.Sample(traj, ts, t));
      dataset::WriteTumRow(gt_f, {t, st.p_w, st.q_w_b});
      if (s_imu.k % 20 == 0) {
        std::snprintf(buf, sizeof(buf), "%lld,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f\n", static_cast<long long>(t),
                      imu.gyro_bias().x(), imu.gyro_bias().y(), imu.gyro_bias().z(), imu.accel_bias().x(),
                      imu.accel_bias().y(), imu.accel_bias().z());
        bias_f << buf;
      }
      ++s_imu.k;
    }
    if (t == t_cam) {
      const TrajectoryState st = traj.At(ts);
      Eigen::Isometry3d T_w_b = Eigen::Isometry3d::Identity();
      T_w_b.linear() = st.q_w_b.toRotationMatrix();
      T_w_b.translation() = st.p_w;
      obs.clear();
      cam->Frame(t, T_w_b, &obs);
      for (const auto& o : obs) dataset::WriteTracksCsvRow(tr_f, o);
      if (fwd) {
        const double c0 = ThreadCpuSeconds();
        fwd->Render(T_w_b * info.forward.T_b_c, opt.seed * 1000003ULL + static_cast<uint64_t>(t), &fwd_img);
        const double c1 = ThreadCpuSeconds();
        const std::string png = (fs::path(opt.out_dir) / dataset::kForwardImagesDir / dataset::StampedPngName(t)).string();
        if (!dataset::WritePng(png, fwd_img, error)) return false;
        render_s += c1 - c0;
        png_s += ThreadCpuSeconds() - c1;
        ++rendered;
        dataset::WriteImageListRow(img_list, t);
      }
      ++s_cam.k;
    }
    if (t == t_sky) {
      if (!sky->Step(t, error)) return false;
      ++s_sky.k;
    }
    if (t == t_gnss) {
      if (!gnss->Step(t, error)) return false;
      ++s_gnss.k;
    }
    const double frac = ts / opt.duration_s;
    if (opt.progress && frac >= next_report) {
      opt.progress(frac, "simulated " + std::to_string(static_cast<int>(ts)) + " s");
      next_report += 0.05;
    }
  }
  if (gnss && !gnss->Finish(error)) return false;
  if (sky && !sky->Finish(error)) return false;
  if (cam) {
    // Truth: only landmarks that some track observed.
    std::set<int64_t> used;
    for (const auto& tl : cam->track_landmarks()) used.insert(tl.landmark_id);
    std::vector<dataset::Landmark> lms;
    for (const auto& l : cam->landmarks())
      if (used.count(l.id)) lms.push_back(l);
    if (!dataset::WriteLandmarksCsv(P(dataset::kLandmarksFile), lms, error)) return false;
    if (!dataset::WriteTrackLandmarksCsv(P(dataset::kTrackLandmarksFile), cam->track_landmarks(), error)) return false;
  }
  for (auto* f : {&imu_f, &gt_f, &tr_f, &bias_f}) {
    f->flush();
    if (!*f) return Fail(error, opt.out_dir + ": write failed (disk full?)");
  }
  if (fwd) {
    img_list.flush();
    if (!img_list) return Fail(error, P(dataset::kForwardImagesCsv) + ": write failed (disk full?)");
    if (opt.progress && rendered > 0) {
      std::snprintf(buf, sizeof(buf), "forward images: %lld frames, render %.2f ms/frame, PNG %.2f ms/frame (CPU)",
                    static_cast<long long>(rendered), 1e3 * render_s / rendered, 1e3 * png_s / rendered);
      opt.progress(1.0, buf);
    }
  }
  if (!dataset::WriteDatasetInfo(P(dataset::kInfoFile), info, error)) return false;
  if (opt.progress) opt.progress(1.0, "done");
  return true;
}

}  // namespace skygvins::sim
