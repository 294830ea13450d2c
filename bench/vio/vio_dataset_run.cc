#include "bench/vio/vio_dataset_run.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <chrono>
#include <ctime>
#include <map>
#include <stdexcept>

#include "estimator/camera/camera_model.h"
#include "estimator/vio/camera_adapter.h"
#include "estimator/vio/trajectory_metrics.h"
#include "tools/dataset/camera_params.h"

namespace skygvins::vio_bench {
namespace {

double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

// Ground-truth position at t by linear interpolation (false outside the range).
bool TruthAt(const std::vector<dataset::StampedPose>& gt, TimeNs t, Eigen::Vector3d* p) {
  auto it = std::lower_bound(gt.begin(), gt.end(), t,
                             [](const dataset::StampedPose& a, TimeNs b) { return a.t_ns < b; });
  if (it == gt.end()) return false;
  if (it->t_ns == t) {
    *p = it->p;
    return true;
  }
  if (it == gt.begin()) return false;
  const auto& a = *(it - 1);
  const double r = static_cast<double>(t - a.t_ns) / static_cast<double>(it->t_ns - a.t_ns);
  *p = (1 - r) * a.p + r * it->p;
  return true;
}

// Largest 1-sigma (deg) of the rotation covariance (body tangent, rows 3..5 of a pose covariance)
// across the directions that tilt the body against gravity, i.e. orthogonal to the body's up axis.
double TiltSigmaDeg(const Eigen::Quaterniond& q_w_b, const Eigen::Matrix<double, 6, 6>& cov) {
  const Eigen::Vector3d u = q_w_b.conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - u * u.transpose();
  const Eigen::Matrix3d C = P * cov.bottomRightCorner<3, 3>() * P;
  const double max_var = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(0.5 * (C + C.transpose())).eigenvalues()(2);
  return std::sqrt(std::max(max_var, 0.0)) * 180.0 / M_PI;
}

}  // namespace

bool OptionsFromDataset(const dataset::DatasetInfo& info, vio::VioOptions* o, std::string* error) {
  if (!info.forward.enabled) {
    *error = "dataset.yaml: forward camera (cam0) is disabled";
    return false;
  }
  const Eigen::Isometry3d& T = info.forward.T_b_c;
  o->q_b_c = Eigen::Quaterniond(T.rotation()).normalized();
  o->p_b_c = T.translation();
  o->imu.acc_n = info.imu.accelerometer_noise_density;
  o->imu.gyr_n = info.imu.gyroscope_noise_density;
  o->imu.acc_w = info.imu.accelerometer_random_walk;
  o->imu.gyr_w = info.imu.gyroscope_random_walk;
  o->imu.gravity = info.imu.gravity_mps2;
  if (info.forward.pixel_noise_px > 0) o->reprojection_sigma_px = std::max(1.0, info.forward.pixel_noise_px);
  std::string why;
  if (!o->IsValid(&why)) {
    *error = "options from dataset.yaml: " + why;
    return false;
  }
  return true;
}

bool ApplyOverride(const std::string& kv, vio::VioOptions* o, std::string* error) {
  const size_t eq = kv.find('=');
  const std::string key = kv.substr(0, eq);
  double v = 0.0;
  try {
    size_t used = 0;
    if (eq == std::string::npos) throw std::invalid_argument("no '='");
    v = std::stod(kv.substr(eq + 1), &used);
    if (used != kv.size() - eq - 1) throw std::invalid_argument("trailing characters");
  } catch (const std::exception&) {
    *error = "--set '" + kv + "': expected key=number";
    return false;
  }
  const std::map<std::string, double*> dbl = {
      {"keyframe_parallax_px", &o->keyframe_parallax_px}, {"focal_for_info", &o->focal_for_info},
      {"reprojection_sigma_px", &o->reprojection_sigma_px}, {"cauchy_scale", &o->cauchy_scale},
      {"outlier_reprojection_px", &o->outlier_reprojection_px},
      {"max_solver_time_s", &o->max_solver_time_s}, {"acc_n", &o->imu.acc_n}, {"gyr_n", &o->imu.gyr_n},
      {"acc_w", &o->imu.acc_w}, {"gyr_w", &o->imu.gyr_w}, {"init_acc_bias_sigma", &o->init_acc_bias_sigma},
      {"init_max_scale_rel_sigma", &o->init_max_scale_rel_sigma}, {"init_max_speed", &o->init_max_speed},
      {"init_keyframe_parallax_px", &o->init_keyframe_parallax_px},
      {"function_tolerance", &o->function_tolerance},
      {"first_estimate_delay_s", &o->first_estimate_delay_s},
      {"first_estimate_max_rotation_deg", &o->first_estimate_max_rotation_deg},
      {"first_estimate_max_velocity", &o->first_estimate_max_velocity}};
  const std::map<std::string, int*> ints = {{"window_size", &o->window_size},
                                            {"keyframe_min_tracks", &o->keyframe_min_tracks},
                                            {"max_iterations", &o->max_iterations}};
  const std::map<std::string, bool*> flags = {{"first_estimate_jacobians", &o->first_estimate_jacobians}};
  if (auto it = dbl.find(key); it != dbl.end()) *it->second = v;
  else if (auto ft = flags.find(key); ft != flags.end()) *ft->second = v != 0.0;
  else if (auto jt = ints.find(key); jt != ints.end()) *jt->second = static_cast<int>(v);
  else {
    *error = "--set: unknown key '" + key + "'";
    return false;
  }
  std::string why;
  if (!o->IsValid(&why)) {
    *error = "--set '" + kv + "': " + why;
    return false;
  }
  return true;
}

void Percentiles(std::vector<double> v, double* median, double* p99, double* max) {
  *median = *p99 = *max = 0;
  if (v.empty()) return;
  std::sort(v.begin(), v.end());
  *median = v[v.size() / 2];
  *p99 = v[std::min(v.size() - 1, static_cast<size_t>(0.99 * v.size()))];
  *max = v.back();
}

RunReport RunVio(const dataset::Dataset& data, const RunConfig& config) {
  RunReport rep;
  vio::VioOptions opt;
  if (!OptionsFromDataset(data.info, &opt, &rep.error)) return rep;
  for (const std::string& kv : config.overrides)
    if (!ApplyOverride(kv, &opt, &rep.error)) return rep;
  if (config.use_images) {
    rep.error = "image input: the simulator writes no forward-camera images (cam0/tracks.csv only)";
    return rep;
  }
  camera::CameraParams cp;
  if (!dataset::ToCameraParams(data.info.forward.intrinsics, &cp, &rep.error)) {
    rep.error = "dataset.yaml: forward camera: " + rep.error;
    return rep;
  }
  std::string err;
  std::shared_ptr<const camera::CameraModel> model(camera::MakeCameraModel(cp, &err));
  if (!model) {
    rep.error = "dataset.yaml: forward camera: " + err;
    return rep;
  }
  vio::VioEstimator est(opt, vio::MakeCameraProjection(model));
  // Group tracks by frame time.
  std::map<TimeNs, vio::FeatureFrame> frames;
  for (const auto& o : data.tracks) {
    auto& f = frames[o.t_ns];
    f.t_ns = o.t_ns;
    f.features.push_back({static_cast<uint64_t>(o.track_id), o.u, o.v});
  }
  const TimeNs t0 = data.imu.empty() ? 0 : data.imu.front().t_ns;
  const TimeNs t_end = config.max_seconds > 0 ? t0 + SecToNs(config.max_seconds) : INT64_MAX;
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = CpuSeconds();
  auto fit = frames.begin();
  TimeNs last_t = t0;
  for (const auto& s : data.imu) {
    if (s.t_ns > t_end) break;
    // Frames at or before this IMU sample go first only once IMU has reached them.
    est.AddImu({s.t_ns, s.gyro_rad_s, s.accel_mps2});
    last_t = s.t_ns;
    while (fit != frames.end() && fit->first <= s.t_ns) {
      est.AddFeatureFrame(fit->second);
      ++fit;
      if (est.State() == vio::VioState::kTracking) {
        if (rep.init_time_s < 0) {
          rep.init_time_s = NsToSec(s.t_ns - t0);
          const auto w = est.WindowStates();
          if (!w.empty()) rep.init_window_s = NsToSec(est.NewestState()->t_ns - w.front().t_ns);
        }
        const auto st = est.NewestState();
        rep.trajectory.push_back({st->t_ns, st->p_w_b, st->q_w_b});
        rep.states.push_back(*st);
        rep.tilt_sigma_deg.push_back(TiltSigmaDeg(st->q_w_b, est.LatestPose().cov));
      }
    }
  }
  rep.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  rep.cpu_seconds = CpuSeconds() - cpu0;
  rep.data_seconds = NsToSec(last_t - t0);
  rep.timings = est.SolveTimings();
  rep.health = est.Health();
  // Score: newest-state positions against interpolated truth (evo-style Umeyama).
  std::vector<Eigen::Vector3d> e, r;
  TimeNs prev = -1;
  for (const auto& p : rep.trajectory) {
    Eigen::Vector3d g;
    if (p.t_ns == prev || !TruthAt(data.groundtruth, p.t_ns, &g)) continue;
    prev = p.t_ns;
    e.push_back(p.p);
    r.push_back(g);
  }
  const vio::AteResult se3 = vio::AlignedAte(e, r, false);
  const vio::AteResult sim3 = vio::AlignedAte(e, r, true);
  rep.ate_se3 = se3.rmse;
  rep.ate_sim3 = sim3.rmse;
  rep.sim3_scale = sim3.scale;
  rep.path_length = se3.path_length;
  rep.matched = se3.n;
  rep.ok = true;
  return rep;
}

}  // namespace skygvins::vio_bench
