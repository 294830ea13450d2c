#include "estimator/fusion/estimator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <limits>
#include <sstream>
#include <variant>

#include "estimator/common/constants.h"
#include "estimator/common/geodesy.h"
#include "estimator/camera/camera_model.h"
#include "estimator/fusion/global_aligner.h"
#include "estimator/fusion/gnss_frontend.h"
#include "estimator/fusion/gnss_window_provider.h"
#include "estimator/fusion/health.h"
#include "estimator/fusion/imu_attitude.h"
#include "estimator/fusion/reorder_buffer.h"
#include "estimator/fusion/sky_gate.h"
#include "estimator/vio/camera_adapter.h"
#include "estimator/vio/vio_estimator.h"

namespace skygvins::fusion {
namespace {

// The window's marginal covariance is recomputed about once a second of data
// (VioOptions::provider_covariance_period_s); older than this, the fallback applies.
constexpr double kMaxWindowCovarianceAgeS = 2.5;

enum Sensor : int { kSensorImu = 0, kSensorFeatures, kSensorImage, kSensorGnss, kSensorSky, kNumSensors };
const char* const kSensorNames[kNumSensors] = {"imu", "camera", "camera_image", "gnss", "sky"};

struct GnssItem {
  gnss::ObsEpoch epoch;
};
using Payload = std::variant<ImuSample, FeatureFrame, OwnedImage, GnssItem, OwnedImage>;

InputStatus Status(InputReason r, std::string msg) { return InputStatus{r, std::move(msg)}; }

std::string Where(const char* what, TimeNs t) {
  std::ostringstream os;
  os << what << " t_ns=" << t;
  return os.str();
}

double Elapsed(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

Eigen::Matrix3d RotZ(double psi) { return Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

// What each mode turns on. gvins reproduces GVINS: elevation mask only, no fault exclusion and
// no robust loss on GNSS factors (GVINS has neither). skygvins adds the sky mask, the
// chi-square / leave-one-out pass after it, and a Huber loss on GNSS factors. Options set
// explicitly (ablations) win over the mode's defaults.
EstimatorOptions EffectiveOptions(EstimatorOptions o) { return ResolveModeDefaults(std::move(o)); }

GnssWindowOptions MakeWindowOptions(const EstimatorOptions& o) {
  GnssWindowOptions w;
  w.robust = o.gnss.robust_loss.value_or(o.mode == EstimatorMode::kSkyGvins);
  w.huber_whitened = o.gnss.huber_whitened;
  w.chain_all_clocks = o.gnss.chain_all_clocks;
  // The window fuses an epoch with any number of satellites (GVINS gains from even one: the VIO
  // holds the position, clock factors tie the receiver clocks across epochs).
  w.min_satellites = 1;
  w.lever_arm_b = o.p_b_antenna;
  return w;
}

vio::VioOptions MakeVioOptions(const EstimatorOptions& o) {
  vio::VioOptions v;
  v.window_size = o.window_size;
  // `o` has its mode defaults resolved (EffectiveOptions); unset would keep the VIO's own.
  if (o.window_max_iterations) v.max_iterations = *o.window_max_iterations;
  if (o.window_function_tolerance) v.function_tolerance = *o.window_function_tolerance;
  v.first_estimate_jacobians = o.window_first_estimates;
  v.first_estimate_delay_s = o.window_first_estimate_delay_s;
  v.q_b_c = o.forward.q_b_c;
  v.p_b_c = o.forward.p_b_c;
  v.imu.acc_n = o.imu.accel_noise;
  v.imu.gyr_n = o.imu.gyro_noise;
  v.imu.acc_w = o.imu.accel_walk;
  v.imu.gyr_w = o.imu.gyro_walk;
  v.imu.gravity = o.imu.gravity_m_s2;
  // Track noise below 1 px is not trusted (KLT quantization); same floor as bench/vio. The key
  // window_reprojection_sigma_px overrides it (2 px measured and not kept: bench/vio/README.md,
  // session 14).
  v.reprojection_sigma_px = o.window_reprojection_sigma_px > 0.0 ? o.window_reprojection_sigma_px
                                                                  : std::max(1.0, o.forward.pixel_noise_px);
  return v;
}

}  // namespace

struct Estimator::Impl {
  explicit Impl(const EstimatorOptions& options)
      : opt(EffectiveOptions(options)),
        buffer(options.reorder_window_ns, static_cast<size_t>(options.max_buffered_inputs)),
        attitude(options.imu.gravity_m_s2, options.imu.max_gap_s),
        gnss_fe(opt),
        sky(opt),
        aligner(opt) {
    if (opt.forward.camera.width > 0) {
      std::string why;
      std::shared_ptr<const camera::CameraModel> model(camera::MakeCameraModel(opt.forward.camera, &why));
      if (model) {
        vio_ = std::make_unique<vio::VioEstimator>(MakeVioOptions(opt), vio::MakeCameraProjection(model));
        if (!vio_->ValidOptions()) {
          vio_error = "VIO options invalid: " + vio_->OptionsError();
          vio_.reset();
        } else if (opt.mode != EstimatorMode::kVio && opt.gnss.tight_coupling) {
          gnss_win = std::make_unique<GnssWindowProvider>(MakeWindowOptions(opt));
          vio_->AddFactorProvider(gnss_win.get());
        }
      } else {
        vio_error = "forward camera unusable: " + why;
      }
    } else {
      vio_error = "no forward camera configured: VIO disabled";
    }
  }

  EstimatorOptions opt;
  ReorderBuffer<Payload> buffer;
  InputCounters counters;
  RateMeter rate[kNumSensors];
  TimeNs last_accepted[kNumSensors] = {};
  TimeNs last_reject_t[kNumSensors] = {};
  std::string last_reject_msg[kNumSensors];
  TimeNs newest_input = 0;

  ImuAttitude attitude;
  GnssFrontEnd gnss_fe;
  SkyGate sky;
  GlobalAligner aligner;
  std::unique_ptr<GnssWindowProvider> gnss_win;  // declared before vio_: outlives it
  std::unique_ptr<vio::VioEstimator> vio_;
  std::string vio_error;
  int vio_resets_seen = 0;
  // The VIO failed (its failure detection reset it) and has not re-initialized yet: with no fresh
  // GNSS fix the estimator is LOST, with one DEGRADED (GNSS fix only).
  bool vio_failed = false;
  std::string vio_failure_reason;
  TimeNs last_gnss_seen_t = 0;  // latest GNSS epoch processed (usable or not)

  // Global state of the first implementation: SPP fix + Doppler velocity, IMU attitude.
  bool has_anchor = false;
  Eigen::Vector3d anchor_ecef = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_enu_ecef = Eigen::Matrix3d::Identity();
  bool has_fix = false;
  TimeNs fix_t = 0;
  Eigen::Vector3d fix_p_enu = Eigen::Vector3d::Zero();
  Eigen::Vector3d fix_v_enu = Eigen::Vector3d::Zero();
  Eigen::Matrix3d fix_cov_p = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d fix_cov_v = Eigen::Matrix3d::Identity();
  bool has_velocity_fix = false;  // fix_v_enu / fix_cov_v are from the latest fix's Doppler
  // The fixes smoothed by their Doppler velocities (output before the GNSS-VI alignment and
  // without VIO; the raw fix stays the WLS prior and the tight window's covariance floor).
  bool has_smooth = false;
  Eigen::Vector3d smooth_p_enu = Eigen::Vector3d::Zero();
  Eigen::Matrix3d smooth_cov_p = Eigen::Matrix3d::Identity();
  Eigen::Vector3d last_fix_ecef = Eigen::Vector3d::Zero();
  TimeNs last_epoch_t = 0;
  std::string gnss_wait_reason = "no GNSS epoch received yet";
  // The last second of gyro samples: the body rate at a GNSS epoch, for the antenna's lever-arm
  // velocity in the Doppler factors (GnssMeasurement::omega_b).
  std::deque<std::pair<TimeNs, Eigen::Vector3d>> recent_gyro;
  GnssEpochResult last_epoch;
  bool fault_unresolved = false;
  // Without VIO: yaw of the IMU attitude frame in ENU from the Doppler velocity heading, assuming a
  // ground vehicle moving along its body x axis (non-holonomic; the dataset body frame is FLU).
  bool heading_ok = false;
  double psi_heading = 0.0;

  EstimatorSnapshot snap;
  std::vector<PoseEstimate> new_poses;
  TimeNs last_camera_t = 0;
  Estimator::SkyMask sky_mask;

  // ------------------------------------------------------------------ input side
  InputStatus Reject(Sensor s, InputReason r, std::string msg) {
    PerSensor(s).rejected[static_cast<int>(r)]++;
    last_reject_t[s] = newest_input;
    last_reject_msg[s] = std::string(InputReasonName(r)) + ": " + msg;
    return Status(r, std::move(msg));
  }
  InputCounters::PerSensor& PerSensor(Sensor s) {
    switch (s) {
      case kSensorImu: return counters.imu;
      case kSensorFeatures: return counters.features;
      case kSensorImage: return counters.image;
      case kSensorGnss: return counters.gnss;
      default: return counters.sky;
    }
  }

  // Common timestamp checks, clock-jump reset, buffering and processing.
  InputStatus Enqueue(Sensor s, TimeNs t, Payload payload) {
    if (t <= 0) return Reject(s, InputReason::kBadTimestamp, Where(kSensorNames[s], t) + ": timestamp must be > 0");
    InputReason result = InputReason::kAccepted;
    std::string msg;
    if (newest_input > 0 && (t > newest_input + opt.max_clock_jump_ns || t < buffer.watermark() - opt.max_clock_jump_ns)) {
      std::ostringstream os;
      os << "clock jump of " << NsToSec(t - newest_input) << " s on " << kSensorNames[s] << ": estimator reset";
      ResetAll(os.str());
      result = InputReason::kClockJump;
      msg = os.str();
      PerSensor(s).rejected[static_cast<int>(InputReason::kClockJump)]++;
    }
    const InputReason chk = buffer.Check(s, t);
    if (chk != InputReason::kAccepted) {
      std::ostringstream os;
      os << kSensorNames[s] << " t_ns=" << t
         << (chk == InputReason::kLate ? " is older than the reorder window (processed up to t_ns=" : " seen before (")
         << buffer.watermark() << ")";
      return Reject(s, chk, os.str());
    }
    if (buffer.Push(s, t, std::move(payload))) PerSensor(s).rejected[static_cast<int>(InputReason::kBufferFull)]++;
    if (t > newest_input) newest_input = t;
    PerSensor(s).accepted++;
    rate[s].Add(t);
    if (t > last_accepted[s]) last_accepted[s] = t;
    Process(buffer.Release(false));
    return Status(result, msg);
  }

  void ResetAll(const std::string& why) {
    buffer.Reset();
    attitude.Reset();
    recent_gyro.clear();
    gnss_fe.ResetTracking();
    sky.Reset();
    aligner.Reset(why);
    pre_tight.clear();
    if (vio_) {
      vio_->Reset(why);
      vio_resets_seen = vio_->Health().num_resets;
    }
    has_anchor = false;
    has_fix = false;
    has_smooth = false;
    fix_t = 0;
    last_epoch_t = 0;
    newest_input = 0;
    for (auto& r : rate) r.Reset();
    for (auto& t : last_accepted) t = 0;
    snap.resets++;
    snap.last_reset_reason = why;
    gnss_wait_reason = "re-initializing after reset: " + why;
  }

  // ------------------------------------------------------------------ processing side
  void Process(std::vector<ReorderBuffer<Payload>::Item> items) {
    for (auto& it : items) {
      const auto t0 = std::chrono::steady_clock::now();
      switch (it.payload.index()) {
        case 0: {
          const ImuSample& m = std::get<0>(it.payload);
          attitude.Add(m);
          recent_gyro.emplace_back(m.t_ns, m.gyro_rad_s);
          while (recent_gyro.size() > 1 && recent_gyro.back().first - recent_gyro.front().first > kNsPerSec)
            recent_gyro.pop_front();
          if (vio_) {
            vio_->AddImu(vio::ImuSample{m.t_ns, m.gyro_rad_s, m.accel_m_s2});
            EmitVioPose(m.t_ns, false);  // IMU-rate pose in the snapshot between solves
          }
          break;
        }
        case 1: {
          if (vio_) {
            const FeatureFrame& f = std::get<1>(it.payload);
            vio::FeatureFrame vf;
            vf.t_ns = f.t_ns;
            vf.features.reserve(f.features.size());
            for (const FeatureObservation& o : f.features) vf.features.push_back({o.id, o.u, o.v});
            vio_->AddFeatureFrame(vf);
          }
          OnCameraFrame(it.t_ns);
          break;
        }
        case 2: {
          if (vio_) {
            const OwnedImage& im = std::get<2>(it.payload);
            vio_->AddImage(im.t_ns, vio::GrayImageView{im.width, im.height, im.width, im.data.data()});
          }
          OnCameraFrame(it.t_ns);
          break;
        }
        case 3: OnGnss(std::get<3>(it.payload).epoch, it.t_ns); break;
        case 4: {
          // Inputs leave the reorder buffer in time order: the attitude now is the one at the
          // image's time (IMU-propagated to the newest sample before it).
          CheckVioResets();
          sky.AddImage(std::move(std::get<4>(it.payload)), BodyAttitudeNow(Aligned()));
          break;
        }
      }
      if (it.payload.index() == 1 || it.payload.index() == 2 || it.payload.index() == 3)
        snap.last_solve_ms = Elapsed(t0);
    }
  }

  bool VioValid() const { return vio_ && vio_->LatestPose().valid; }

  // The local-world -> ECEF mapping in use: the tightly-coupled window's psi/anchor once it runs,
  // else the loosely-coupled aligner (three-step initialization, or tight coupling disabled).
  bool Tight() const { return gnss_win && gnss_win->initialized(); }
  bool Aligned() const { return Tight() || aligner.aligned(); }
  double Psi() const { return Tight() ? gnss_win->psi() : aligner.psi(); }
  Eigen::Vector3d AnchorEcef() const { return Tight() ? gnss_win->anchor_ecef() : aligner.anchor_ecef(); }
  Eigen::Vector3d ToEcef(const Eigen::Vector3d& p_w) const {
    return Tight() ? gnss_win->ToEcef(p_w) : aligner.ToEcef(p_w);
  }
  // Latest time GNSS corrected the global estimate.
  TimeNs LastGnssUpdate() const {
    if (Tight()) return std::max(gnss_win->last_fused_t_ns(), tight_since_t);
    return aligner.last_update_t_ns();
  }
  TimeNs tight_since_t = 0;
  // Epochs processed before the window fuses tightly (the last kPreTightKeepS): handed to the
  // window when the alignment is done, so its first solves hold every epoch its keyframes span
  // (the window drops the ones older than its oldest keyframe), not just the newest one.
  std::deque<GnssEpochResult> pre_tight;
  static constexpr double kPreTightKeepS = 10.0;

  // Local state at time t from the VIO (propagated pose, corrected to t by its velocity).
  std::optional<LocalState> LocalAt(TimeNs t) const {
    if (!VioValid()) return std::nullopt;
    const vio::PoseEstimate p = vio_->LatestPose();
    LocalState s;
    s.t_ns = t;
    s.p_w = p.p_w_b + p.v_w * NsToSec(t - p.t_ns);
    s.q_w_b = p.q_w_b;
    s.v_w = p.v_w;
    return s;
  }

  // The body attitude now (the newest processed input's time), in the VIO world frame (numbered
  // by VIO resets) or the IMU-only attitude's (frame -1); the same source as SkyAttitudeEnu uses.
  // With the VIO's rotation covariance (its window's, with the b_a prior: large roll/pitch
  // uncertainty until a turn separates tilt from accelerometer bias); the IMU-only attitude has none.
  std::optional<SkyGate::BodyAttitude> BodyAttitudeNow(bool aligned) const {
    if (vio_ && aligned && VioValid()) {
      const vio::PoseEstimate p = vio_->LatestPose();
      return SkyGate::BodyAttitude{p.q_w_b, 1 + vio_resets_seen, p.cov.bottomRightCorner<3, 3>()};
    }
    if (!attitude.ready()) return std::nullopt;
    return SkyGate::BodyAttitude{attitude.q_w_b(), -1, Eigen::Matrix3d::Zero()};
  }

  std::optional<SkyGate::Attitude> SkyAttitudeEnu() const {
    if (vio_ && Aligned() && VioValid()) {
      const SkyGate::BodyAttitude b = *BodyAttitudeNow(true);
      // psi variance of the GNSS-VI alignment (the tight window refines psi from the same Doppler
      // and more, and keeps no covariance: the alignment's is the conservative figure).
      return SkyGate::Attitude{AnchorEcef(), Psi(), b.q_w_b, b.frame, b.cov_rot_b, aligner.covariance()(3, 3)};
    }
    // Before alignment (or without VIO): IMU attitude with the Doppler heading, whose variance is
    // the cross-track velocity variance over speed^2.
    if (!heading_ok || !has_anchor || !attitude.ready()) return std::nullopt;
    const Eigen::Vector2d v = fix_v_enu.head<2>();
    const Eigen::Vector2d cross(-v.y(), v.x());
    const double heading_var = cross.dot(fix_cov_v.topLeftCorner<2, 2>() * cross) / std::max(1e-6, v.squaredNorm() * v.squaredNorm());
    return SkyGate::Attitude{anchor_ecef, psi_heading, attitude.q_w_b(), -1, Eigen::Matrix3d::Zero(), heading_var};
  }

  void CheckVioResets() {
    if (!vio_) return;
    const vio::VioHealth h = vio_->Health();
    if (h.num_resets > vio_resets_seen) {
      vio_resets_seen = h.num_resets;
      vio_failed = true;  // cleared once the VIO is valid again
      vio_failure_reason = h.last_reset_reason;
      snap.resets++;
      snap.last_reset_reason = "VIO reset: " + h.last_reset_reason;
      aligner.Reset("VIO reset");
      pre_tight.clear();
    }
  }

  // The gyro sample nearest to t within 50 ms (10 samples at 200 Hz), or null.
  const Eigen::Vector3d* GyroNear(TimeNs t) const {
    const Eigen::Vector3d* best = nullptr;
    TimeNs best_dt = 50'000'000;
    for (const auto& [ts, w] : recent_gyro) {
      const TimeNs dt = ts > t ? ts - t : t - ts;
      if (dt <= best_dt) {
        best_dt = dt;
        best = &w;
      }
    }
    return best;
  }

  // The window innovation test (GnssOptions::innovation_gate_sigma): each pseudorange against
  // the window's prediction, the antenna from the VIO state and the clocks from the newest fused
  // epoch. A common offset (the clock prediction's error, shared by every satellite) is removed
  // with the median, so the test needs 3 predicted satellites. NLOS delays the sky mask let
  // through are metres; the prediction is good to decimetres.
  void GateByInnovation(TimeNs t, const Eigen::Vector3d& p_ant, GnssEpochResult* r) const {
    double clk[4];
    bool has[4];
    if (!gnss_win->PredictClocks(t, opt.gnss.innovation_max_clock_age_s, clk, has)) return;
    std::vector<double> innov(r->meas.size(), std::numeric_limits<double>::quiet_NaN());
    std::vector<double> sorted;
    for (size_t i = 0; i < r->meas.size(); ++i) {
      const GnssMeasurement& m = r->meas[i];
      if (!has[m.clock_index]) continue;
      innov[i] = m.pseudorange_m - (m.sat_p_ecef - p_ant).norm() - clk[m.clock_index];
      sorted.push_back(innov[i]);
    }
    if (sorted.size() < 3) return;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double offset = sorted[sorted.size() / 2];
    const bool have_cov = gnss_win->covariance_t_ns() != 0;
    std::vector<GnssMeasurement> kept;
    kept.reserve(r->meas.size());
    for (size_t i = 0; i < r->meas.size(); ++i) {
      const GnssMeasurement& m = r->meas[i];
      if (std::isfinite(innov[i])) {
        const Eigen::Vector3d e = (m.sat_p_ecef - p_ant).normalized();
        const double var_p = have_cov ? e.dot(gnss_win->cov_p_ecef() * e) : 0.0;
        const double d = innov[i] - offset;
        const double sigma = std::sqrt(m.pr_sigma_m * m.pr_sigma_m + var_p);
        if (std::abs(d) > opt.gnss.innovation_gate_sigma * sigma) {
          SatelliteRecord& rec = r->sats[m.record_index];
          rec.reason = SatReason::kInnovation;
          rec.used = false;
          rec.has_residual = true;
          rec.pr_residual_m = d;  // the innovation: this satellite was not in the solve
          char why[96];
          std::snprintf(why, sizeof(why), "; innovation %+.1f m > %.1f sigma (%.2f m)", d,
                        opt.gnss.innovation_gate_sigma, sigma);
          rec.verdict_reason += why;
          ++r->innovation_excluded;
          continue;
        }
      }
      kept.push_back(m);
    }
    r->meas = std::move(kept);
  }

  void OnGnss(const gnss::ObsEpoch& epoch, TimeNs t) {
    if (opt.mode == EstimatorMode::kVio) return;
    CheckVioResets();
    last_gnss_seen_t = t;
    std::optional<Eigen::Vector3d> prior;
    const std::optional<LocalState> local = LocalAt(t);
    if (Aligned() && local) {
      prior = ToEcef(local->p_w + local->q_w_b * opt.p_b_antenna);
    } else if (has_fix && NsToSec(t - fix_t) < opt.gnss.stale_after_s) {
      prior = last_fix_ecef;
    }
    SkyQuery q;
    if (opt.mode == EstimatorMode::kSkyGvins) {
      q = sky.Query(t, SkyAttitudeEnu());
      const SkyGate::Mask& m = sky.last_mask();
      if (m.t_ns != sky_mask.t_ns) {
        sky_mask.t_ns = m.t_ns;
        sky_mask.width = m.width;
        sky_mask.height = m.height;
        sky_mask.data = m.data;
        sky_mask.valid = m.valid;
        sky_mask.reason = m.reason;
      }
    }
    GnssEpochResult r = gnss_fe.Process(epoch, t, prior, q);
    last_epoch_t = t;
    // Raw gyro: its bias (mrad/s) moves the antenna by under 1 mm/s at a 0.7 m lever arm.
    if (const Eigen::Vector3d* w = GyroNear(t))
      for (GnssMeasurement& m : r.meas) m.omega_b = *w;
    if (Tight()) {
      if (prior && opt.gnss.fault_exclusion.value_or(false) && opt.gnss.innovation_gate_sigma > 0.0)
        GateByInnovation(t, *prior, &r);
      gnss_win->AddEpoch(r);  // factors enter the window at the next solve
      if (!r.has_fix && r.meas_without_fix)
        for (const GnssMeasurement& m : r.meas) {
          r.sats[m.record_index].reason = SatReason::kUsed;
          r.sats[m.record_index].used = true;
        }
    } else if (local) {
      aligner.AddEpoch(r, *local);
      if (gnss_win && aligner.aligned()) {
        // Three-step initialization done: hand psi/anchor to the window and fuse tightly.
        gnss_win->Initialize(aligner.psi(), aligner.anchor_ecef(), aligner.R_ecef_enu());
        for (const GnssEpochResult& old : pre_tight) gnss_win->AddEpoch(old);
        pre_tight.clear();
        gnss_win->AddEpoch(r);
        tight_since_t = t;
      } else if (gnss_win) {
        while (!pre_tight.empty() && NsToSec(t - pre_tight.front().t_ns) > kPreTightKeepS) pre_tight.pop_front();
        pre_tight.push_back(r);
      }
      if (aligner.aligned() && aligner.last_update_t_ns() == t) {
        snap.last_solve_ms = aligner.last_solve_ms();
        for (const GlobalAligner::Residual& res : aligner.newest_residuals())
          for (SatelliteRecord& rec : r.sats)
            if (rec.id == res.sat) {
              rec.pr_residual_m = res.pr_m;
              rec.doppler_residual_mps = res.rr_mps;
              rec.has_residual = true;
            }
      }
    }
    fault_unresolved = false;
    if (!r.has_fix) {
      gnss_wait_reason = "no GNSS fix at the latest epoch: " + r.why_no_fix;
    } else {
      if (!has_anchor) {
        has_anchor = true;
        anchor_ecef = r.p_ecef;
        const Lla a = EcefToLla(anchor_ecef);
        R_enu_ecef = RotEnuFromEcef(a.lat_rad, a.lon_rad);
      }
      const bool had_velocity = has_fix && has_velocity_fix;
      const double dt_fix = has_fix ? NsToSec(t - fix_t) : 1e9;
      const Eigen::Vector3d v_prev = fix_v_enu;
      const Eigen::Matrix3d cov_v_prev = fix_cov_v;
      has_fix = true;
      fix_t = t;
      last_fix_ecef = r.p_ecef;
      fix_p_enu = R_enu_ecef * (r.p_ecef - anchor_ecef);
      fix_cov_p = R_enu_ecef * r.cov_p_ecef * R_enu_ecef.transpose();
      has_velocity_fix = r.has_velocity;
      if (r.has_velocity) {
        fix_v_enu = R_enu_ecef * r.v_ecef;
        fix_cov_v = R_enu_ecef * r.cov_v_ecef * R_enu_ecef.transpose();
        if (attitude.ready() && fix_v_enu.head<2>().norm() > 0.5) {
          const Eigen::Vector3d x_w = attitude.q_w_b() * Eigen::Vector3d::UnitX();
          const double psi_new = std::atan2(fix_v_enu.y(), fix_v_enu.x()) - std::atan2(x_w.y(), x_w.x());
          psi_heading = heading_ok ? psi_heading + 0.3 * std::remainder(psi_new - psi_heading, 2.0 * kPi)
                                   : std::remainder(psi_new, 2.0 * kPi);
          heading_ok = true;
        }
      }
      SmoothFix(had_velocity && r.has_velocity, dt_fix, v_prev, cov_v_prev);
      gnss_wait_reason.clear();
    }
    snap.gnss_epoch_t_ns = t;
    snap.satellites = r.sats;
    snap.num_used_satellites = 0;
    for (const SatelliteRecord& s : r.sats) snap.num_used_satellites += s.used ? 1 : 0;
    snap.sky_image_t_ns = r.sky_used ? sky.last_mask().t_ns : 0;  // the image the verdicts came from
    last_epoch = std::move(r);
    // Without a camera stream, publish one pose per GNSS epoch.
    if (last_camera_t == 0 || NsToSec(t - last_camera_t) > 1.0) EmitPose(t);
  }

  // Window residuals of the newest fused epoch onto the satellite records of the latest epoch.
  void UpdateWindowResiduals() {
    if (!Tight() || gnss_win->residual_epoch_t_ns() == residual_shown_t) return;
    residual_shown_t = gnss_win->residual_epoch_t_ns();
    if (NsToSec(snap.gnss_epoch_t_ns - residual_shown_t) > 1.0) return;
    for (const GnssWindowProvider::Residual& res : gnss_win->residuals())
      for (SatelliteRecord& rec : snap.satellites)
        if (rec.id == res.sat && rec.used) {
          rec.pr_residual_m = res.pr_m;
          rec.doppler_residual_mps = res.rr_mps;
          rec.has_residual = true;
        }
  }
  TimeNs residual_shown_t = 0;

  void OnCameraFrame(TimeNs t) {
    UpdateWindowResiduals();
    last_camera_t = t;
    EmitPose(t);
  }

  // Position-only Kalman filter on the fixes, propagated by the mean Doppler velocity of the two
  // epochs (a Hatch-style smoother with Doppler in place of carrier phase). Restarts from the raw
  // fix across a gap, without velocities, or when the fix departs from the prediction beyond
  // chi2(3 dof, 99.9 %) = 16.27.
  void SmoothFix(bool propagate, double dt, const Eigen::Vector3d& v_prev, const Eigen::Matrix3d& cov_v_prev) {
    const bool restart = !has_smooth || !propagate || !(dt > 0.0) || dt > opt.gnss.stale_after_s;
    if (!restart) {
      const Eigen::Vector3d x = smooth_p_enu + 0.5 * (v_prev + fix_v_enu) * dt;
      // Velocity error integrated over the step, plus 0.1 m/s/sqrt(s) for what a constant mean
      // velocity over the step does not model (accelerating vehicle).
      const Eigen::Matrix3d P =
          smooth_cov_p + 0.25 * (cov_v_prev + fix_cov_v) * dt * dt + Eigen::Matrix3d::Identity() * 0.01 * dt;
      const Eigen::Vector3d innov = fix_p_enu - x;
      const Eigen::Matrix3d S = P + fix_cov_p;
      const Eigen::Matrix3d S_inv = S.inverse();
      if (innov.dot(S_inv * innov) <= 16.27 && S_inv.allFinite()) {
        const Eigen::Matrix3d K = P * S_inv;
        smooth_p_enu = x + K * innov;
        smooth_cov_p = (Eigen::Matrix3d::Identity() - K) * P;
        smooth_cov_p = 0.5 * (smooth_cov_p + smooth_cov_p.transpose());
        return;
      }
    }
    has_smooth = true;
    smooth_p_enu = fix_p_enu;
    smooth_cov_p = fix_cov_p;
  }

  // Global pose from the latest per-epoch GNSS fix (no VIO, or VIO before GNSS-VI alignment).
  // Attitude from the IMU attitude filter (or VIO), yaw from the Doppler heading when known.
  bool FillFromFix(TimeNs t, const Eigen::Quaterniond& q_w_b, PoseEstimate* p) const {
    const bool fresh = has_fix && NsToSec(t - fix_t) < opt.gnss.stale_after_s && t >= fix_t - opt.reorder_window_ns;
    if (!fresh) return false;
    const double dt = NsToSec(t - fix_t);
    p->global_valid = true;
    p->anchor_ecef = anchor_ecef;
    // The smoothed position; the reported covariance stays the single fix's, because fix errors
    // in a canyon are correlated over seconds and the filter's own covariance assumes them white.
    p->p_enu = (has_smooth ? smooth_p_enu : fix_p_enu) + fix_v_enu * dt;
    p->v_enu = fix_v_enu;
    p->cov_p_enu = fix_cov_p + fix_cov_v * dt * dt;
    p->cov_v_enu = fix_cov_v;
    // The fix is the antenna's; the pose is the body's: p_b = p_ant - R_enu_b l (and v_b = v_ant -
    // R_enu_b (w x l)). Without a heading only the vertical part of R l is known (the attitude
    // filter's tilt); its horizontal part, of unknown direction, goes into the covariance.
    const Eigen::Vector3d lever_w = q_w_b * opt.p_b_antenna;
    if (heading_ok) {
      const Eigen::Matrix3d Rz = RotZ(psi_heading);
      p->p_enu -= Rz * lever_w;
      if (const Eigen::Vector3d* w = GyroNear(t)) p->v_enu -= Rz * (q_w_b * w->cross(opt.p_b_antenna));
    } else {
      p->p_enu.z() -= lever_w.z();
      p->cov_p_enu.topLeftCorner<2, 2>() += Eigen::Matrix2d::Identity() * 0.5 * lever_w.head<2>().squaredNorm();
    }
    p->q_enu_b = heading_ok ? Eigen::Quaterniond(Eigen::AngleAxisd(psi_heading, Eigen::Vector3d::UnitZ())) * q_w_b : q_w_b;
    p->yaw_offset_rad = heading_ok ? psi_heading : 0.0;
    p->p_ecef = anchor_ecef + R_enu_ecef.transpose() * p->p_enu;
    p->lla = EcefToLla(p->p_ecef);
    return true;
  }

  void EmitPose(TimeNs t) {
    if (vio_) {
      EmitVioPose(t, true);
      return;
    }
    PoseEstimate p;
    p.t_ns = t;
    p.q_w_b = attitude.ready() ? attitude.q_w_b() : Eigen::Quaterniond::Identity();
    // Yaw is unobserved by the IMU attitude alone.
    p.cov_rot = Eigen::Vector3d(1e-3, 1e-3, kPi * kPi).asDiagonal();
    if (FillFromFix(t, p.q_w_b, &p)) {
      p.valid = true;
      p.p_w = p.p_enu;
      p.v_w = p.v_enu;
      p.cov_p_w = p.cov_p_enu;
    }
    snap.pose = p;
    new_poses.push_back(p);
  }

  // VIO pose at t (the IMU-propagated latest pose, shifted to t by its velocity), mapped to
  // ENU/ECEF by the GNSS-VI alignment once it exists. publish=false only refreshes the snapshot
  // (IMU-rate propagation between solves).
  void EmitVioPose(TimeNs t, bool publish) {
    if (publish) CheckVioResets();
    PoseEstimate p;
    p.t_ns = t;
    const std::optional<LocalState> local = LocalAt(t);
    if (!local) {
      // VIO still initializing: never block on it. In GNSS modes publish the per-epoch fix (as
      // without a camera) so consumers keep a fresh global pose; the state stays INITIALIZING.
      if (opt.mode != EstimatorMode::kVio && attitude.ready() && FillFromFix(t, attitude.q_w_b(), &p)) {
        p.valid = true;
        p.p_w = p.p_enu;
        p.v_w = p.v_enu;
        p.cov_p_w = p.cov_p_enu;
        p.q_w_b = attitude.q_w_b();
        p.cov_rot = Eigen::Vector3d(1e-3, 1e-3, kPi * kPi).asDiagonal();
        snap.pose = p;
        if (publish) new_poses.push_back(p);
        return;
      }
      if (publish) snap.pose = p;
      return;  // nothing trustworthy to publish yet
    }
    const vio::PoseEstimate vp = vio_->LatestPose();
    p.valid = true;
    p.p_w = local->p_w;
    p.q_w_b = local->q_w_b;
    p.v_w = local->v_w;
    p.cov_p_w = vp.cov.topLeftCorner<3, 3>();
    p.cov_rot = vp.cov.bottomRightCorner<3, 3>();
    if (opt.mode != EstimatorMode::kVio) FillGlobal(t, *local, &p);
    snap.pose = p;
    if (!publish) return;
    new_poses.push_back(p);
    if (new_poses.size() > 100000) new_poses.erase(new_poses.begin(), new_poses.begin() + 50000);
  }

  void FillGlobal(TimeNs t, const LocalState& local, PoseEstimate* p) const {
    if (!Aligned()) {
      // psi_heading is relative to the IMU attitude filter's frame, not VIO's.
      FillFromFix(t, attitude.ready() ? attitude.q_w_b() : local.q_w_b, p);
      return;
    }
    const Eigen::Matrix3d Rz = RotZ(Psi());
    p->global_valid = true;
    p->anchor_ecef = AnchorEcef();
    p->yaw_offset_rad = Psi();
    p->p_ecef = ToEcef(local.p_w);
    const Lla a = EcefToLla(p->anchor_ecef);
    const Eigen::Matrix3d R_enu_ecef_a = RotEnuFromEcef(a.lat_rad, a.lon_rad);
    p->p_enu = R_enu_ecef_a * (p->p_ecef - p->anchor_ecef);
    p->lla = EcefToLla(p->p_ecef);
    p->q_enu_b = Eigen::Quaterniond(Rz) * local.q_w_b;
    p->v_enu = Rz * local.v_w;
    // Global covariance: anchor + yaw (lever of the yaw error through the local position) +
    // local VIO uncertainty, grown while GNSS is absent (VIO drift; issue 5 designs for <= 1 % of
    // the distance, here 0.05 m/s per second of outage as a bound).
    const double outage = std::max(0.0, NsToSec(t - LastGnssUpdate()) - 1.0);
    const Eigen::Matrix3d growth = Eigen::Matrix3d::Identity() * (0.05 * outage) * (0.05 * outage);
    const TimeNs cov_t = Tight() ? gnss_win->covariance_t_ns() : 0;
    if (cov_t > 0 && std::abs(NsToSec(t - cov_t)) <= kMaxWindowCovarianceAgeS) {
      // The window's marginal of the newest state (GnssWindowProvider::OnCovariance): all fused
      // epochs, the prior, the VIO terms; in an outage it grows with the VIO's drift by itself.
      p->cov_p_enu = R_enu_ecef_a * gnss_win->cov_p_ecef() * R_enu_ecef_a.transpose();
      p->cov_v_enu = gnss_win->cov_v_enu();
      return;
    }
    if (Tight()) {
      // No window marginal yet: the single-epoch fix covariance of the latest epoch (conservative:
      // the window averages many epochs).
      p->cov_p_enu = fix_cov_p + Rz * p->cov_p_w * Rz.transpose() + growth;
    } else {
      const Eigen::Matrix4d& C = aligner.covariance();
      Eigen::Matrix<double, 3, 4> J;
      J.leftCols<3>() = R_enu_ecef_a;
      J.col(3) = Rz * Eigen::Vector3d(-local.p_w.y(), local.p_w.x(), 0.0);
      p->cov_p_enu = J * C * J.transpose() + Rz * p->cov_p_w * Rz.transpose() + growth;
    }
    p->cov_v_enu = Eigen::Matrix3d::Identity() * 0.01;
  }

  void UpdateState() {
    if (vio_) {
      UpdateVioState();
      return;
    }
    if (opt.mode == EstimatorMode::kVio) {
      snap.state = EstimatorState::kInitializing;
      snap.state_reason = "vio mode needs the forward camera: " + vio_error;
      return;
    }
    const TimeNs now = newest_input;
    if (!has_fix) {
      snap.state = EstimatorState::kInitializing;
      snap.state_reason = "waiting for GNSS (" + vio_error + "): " + gnss_wait_reason;
      return;
    }
    const double age = NsToSec(now - fix_t);
    snap.state = EstimatorState::kDegraded;
    std::ostringstream os;
    if (age >= opt.gnss.stale_after_s) {
      // Nothing holds the position any more: no fresh GNSS and no VIO to bridge the gap.
      snap.state = EstimatorState::kLost;
      os << "LOST: GNSS absent or unusable for " << age << " s ("
         << (gnss_wait_reason.empty() ? "no epochs" : gnss_wait_reason) << "); no VIO to bridge it (" << vio_error << ")";
    } else {
      // Not GNSS_VIO: nothing visual-inertial is fused without a forward camera.
      os << "GNSS only (per-epoch fix + IMU attitude): " << vio_error;
    }
    snap.state_reason = os.str();
  }

  void UpdateVioState() {
    const TimeNs now = newest_input;
    if (!VioValid()) {
      snap.state = EstimatorState::kInitializing;
      const vio::VioHealth h = vio_->Health();
      std::string reasons;
      for (const std::string& r : h.reasons) reasons += (reasons.empty() ? "" : "; ") + r;
      snap.state_reason = "VIO initializing: " + (reasons.empty() ? std::string("waiting for camera and IMU") : reasons);
      if (vio_failed) {
        // Tracking was lost (VIO failure detection reset it). A fresh per-epoch GNSS fix still
        // gives a global position (DEGRADED); without one nothing holds the pose: LOST.
        const bool fix_fresh = opt.mode != EstimatorMode::kVio && has_fix && NsToSec(now - fix_t) < opt.gnss.stale_after_s;
        snap.state = fix_fresh ? EstimatorState::kDegraded : EstimatorState::kLost;
        snap.state_reason = std::string(fix_fresh ? "VIO failed, per-epoch GNSS fix only" : "LOST: VIO failed and no fresh GNSS fix") +
                            " (" + vio_failure_reason + "); re-initializing: " + snap.state_reason;
      }
      return;
    }
    vio_failed = false;
    if (opt.mode == EstimatorMode::kVio) {
      snap.state = EstimatorState::kVio;
      snap.state_reason = "visual-inertial odometry (vio mode)";
      return;
    }
    if (!Aligned()) {
      snap.state = EstimatorState::kVio;
      snap.state_reason = "VIO running, GNSS not fused yet: " + aligner.wait_reason() +
                          (has_fix ? "; global pose from the per-epoch GNSS fix meanwhile" : "");
      return;
    }
    const double age = NsToSec(now - LastGnssUpdate());
    if (age >= opt.gnss.stale_after_s) {
      std::ostringstream os;
      os << "GNSS absent or unusable for " << age << " s: VIO with the last alignment, global uncertainty growing";
      if (!gnss_wait_reason.empty()) os << " (" << gnss_wait_reason << ")";
      snap.state = EstimatorState::kDegraded;
      snap.state_reason = os.str();
      return;
    }
    snap.state = EstimatorState::kGnssVio;
    const std::string how = Tight() ? "GNSS factors in the VIO window" : "GNSS-VI alignment of the VIO trajectory";
    snap.state_reason = opt.mode == EstimatorMode::kSkyGvins
                            ? how + ", sky mask: " + (last_epoch.sky_status.empty() ? std::string("in use") : last_epoch.sky_status)
                            : how + ", elevation mask only (gvins)";
  }
  ComponentHealth Stream(Sensor s, bool expected, double nominal_hz, double stale_s, TimeNs now) const {
    StreamHealthInput in;
    in.name = kSensorNames[s];
    in.expected = expected;
    in.seen = last_accepted[s] > 0;
    in.age_s = NsToSec(now - last_accepted[s]);
    in.rate_hz = rate[s].RateHz();
    in.nominal_rate_hz = nominal_hz;
    in.stale_after_s = stale_s;
    const InputCounters::PerSensor& c = const_cast<Impl*>(this)->PerSensor(s);
    for (int64_t v : c.rejected) in.rejected += v;
    in.accepted = c.accepted;
    in.last_rejection = last_reject_msg[s];
    in.last_rejection_age_s = last_reject_t[s] > 0 ? NsToSec(now - last_reject_t[s]) : -1.0;
    return StreamHealth(in);
  }

  EstimatorSnapshot Build(TimeNs now) const {
    EstimatorSnapshot s = snap;
    const_cast<Impl*>(this)->UpdateState();
    s.state = snap.state;
    s.state_reason = snap.state_reason;
    s.health.clear();
    s.health.push_back(Stream(kSensorImu, true, opt.imu.rate_hz, 1.0, now));
    const bool images = last_accepted[kSensorImage] > 0;
    s.health.push_back(Stream(images ? kSensorImage : kSensorFeatures, opt.forward.camera.width > 0, 0.0, 2.0, now));
    const bool gnss_mode = opt.mode != EstimatorMode::kVio;
    s.health.push_back(Stream(kSensorGnss, gnss_mode, 0.0, opt.gnss.stale_after_s, now));
    s.health.push_back(Stream(kSensorSky, opt.mode == EstimatorMode::kSkyGvins, 0.0, 2.0, now));
    {
      ComponentHealth h;
      h.name = "ephemeris";
      h.values = {{"kepler", static_cast<double>(gnss_fe.store().NumKepler())},
                  {"glonass", static_cast<double>(gnss_fe.store().NumGlonass())}};
      int no_eph = 0;
      for (const SatelliteRecord& r : snap.satellites)
        no_eph += (r.reason == SatReason::kNoEphemeris || r.reason == SatReason::kStaleEphemeris) ? 1 : 0;
      h.values.push_back({"satellites_without_ephemeris", static_cast<double>(no_eph)});
      if (!gnss_mode) {
        h.message = "not used in vio mode";
      } else if (gnss_fe.store().NumKepler() + gnss_fe.store().NumGlonass() == 0) {
        h.level = HealthLevel::kError;
        h.message = "no broadcast ephemeris received";
      } else if (no_eph > 0) {
        h.level = HealthLevel::kWarn;
        h.message = std::to_string(no_eph) + " satellites of the latest epoch lack a valid ephemeris";
      } else if (!gnss_fe.has_broadcast_iono()) {
        h.level = HealthLevel::kWarn;
        h.message = "no broadcast Klobuchar coefficients: using documented defaults";
      } else {
        h.message = "ok";
      }
      s.health.push_back(h);
    }
    {
      ComponentHealth h;
      h.name = "gnss_solution";
      h.values = {{"used_satellites", static_cast<double>(snap.num_used_satellites)},
                  {"fde_excluded", static_cast<double>(last_epoch.fde_excluded)},
                  {"innovation_excluded", static_cast<double>(last_epoch.innovation_excluded)},
                  {"gdop", last_epoch.gdop}};
      if (!gnss_mode) {
        h.message = "not used in vio mode";
      } else if (!last_epoch.has_fix) {
        h.level = HealthLevel::kWarn;
        h.message = last_epoch_t == 0 ? "no epoch yet" : "no fix: " + last_epoch.why_no_fix;
      } else {
        h.message = "ok; sky: " + (last_epoch.sky_status.empty() ? std::string("not used") : last_epoch.sky_status);
      }
      s.health.push_back(h);
    }
    {
      ComponentHealth h;
      h.name = "estimator";
      h.values = {{"resets", static_cast<double>(snap.resets)}, {"solve_ms", snap.last_solve_ms}};
      if (Tight()) h.values.push_back({"window_gnss_epochs", static_cast<double>(gnss_win->num_epochs())});
      // Priors the VIO dropped because a block was no longer alive (0 unless a provider is faulty).
      if (vio_) h.values.push_back({"stale_priors_dropped", static_cast<double>(vio_->Health().stale_priors_dropped)});
      h.message = std::string(EstimatorStateName(s.state)) + ": " + s.state_reason;
      switch (s.state) {
        case EstimatorState::kGnssVio: h.level = HealthLevel::kOk; break;
        case EstimatorState::kVio: h.level = gnss_mode ? HealthLevel::kWarn : HealthLevel::kOk; break;
        case EstimatorState::kInitializing: h.level = HealthLevel::kWarn; break;
        case EstimatorState::kDegraded: {
          const double age = vio_ ? NsToSec(now - LastGnssUpdate()) : has_fix ? NsToSec(now - fix_t) : 1e9;
          h.level = age < 30.0 ? HealthLevel::kWarn : HealthLevel::kError;
          h.values.push_back({"gnss_age_s", age});
          break;
        }
        case EstimatorState::kLost: h.level = HealthLevel::kError; break;
      }
      s.health.push_back(h);
    }
    s.overall = HealthLevel::kOk;
    for (const ComponentHealth& h : s.health) s.overall = WorstLevel(s.overall, h.level);
    return s;
  }
};

// ==================================================================== facade

Estimator::Estimator(const EstimatorOptions& options) : impl_(std::make_unique<Impl>(options)) {}
Estimator::~Estimator() = default;

std::unique_ptr<Estimator> Estimator::Create(const EstimatorOptions& options, std::string* why) {
  if (!options.Validate(why)) return nullptr;
  return std::make_unique<Estimator>(options);
}

InputStatus Estimator::AddImu(const ImuSample& s) {
  if (!s.gyro_rad_s.allFinite() || !s.accel_m_s2.allFinite())
    return impl_->Reject(kSensorImu, InputReason::kNonFinite, Where("imu", s.t_ns) + ": gyro/accel not finite");
  // Beyond any MEMS IMU range (+-2000 deg/s, +-16 g is typical; 4x margin).
  if (s.gyro_rad_s.cwiseAbs().maxCoeff() > 140.0 || s.accel_m_s2.cwiseAbs().maxCoeff() > 640.0)
    return impl_->Reject(kSensorImu, InputReason::kInvalidValue, Where("imu", s.t_ns) + ": gyro/accel beyond sensor range");
  return impl_->Enqueue(kSensorImu, s.t_ns, Payload(std::in_place_index<0>, s));
}

InputStatus Estimator::AddFeatureFrame(const FeatureFrame& f) {
  if (f.features.size() > 10000)
    return impl_->Reject(kSensorFeatures, InputReason::kInvalidSize, Where("features", f.t_ns) + ": more than 10000 features");
  for (size_t i = 0; i < f.features.size(); ++i)
    if (!std::isfinite(f.features[i].u) || !std::isfinite(f.features[i].v))
      return impl_->Reject(kSensorFeatures, InputReason::kNonFinite,
                           Where("features", f.t_ns) + ": feature #" + std::to_string(i) + " (id " +
                               std::to_string(f.features[i].id) + ") pixel not finite");
  return impl_->Enqueue(kSensorFeatures, f.t_ns, Payload(std::in_place_index<1>, f));
}

InputStatus Estimator::AddImage(const ImageView& v) {
  OwnedImage img;
  if (v.format != PixelFormat::kGray8)
    return impl_->Reject(kSensorImage, InputReason::kInvalidValue, Where("image", v.t_ns) + ": forward image must be grey");
  if (!CopyImage(v, &img)) {
    std::ostringstream os;
    os << Where("image", v.t_ns) << ": unusable view " << v.width << "x" << v.height << " stride " << v.stride_bytes
       << (v.data ? "" : " (null data)");
    return impl_->Reject(kSensorImage, InputReason::kInvalidSize, os.str());
  }
  return impl_->Enqueue(kSensorImage, v.t_ns, Payload(std::in_place_index<2>, std::move(img)));
}

InputStatus Estimator::AddSkyImage(const ImageView& v) {
  if (impl_->opt.mode != EstimatorMode::kSkyGvins) {
    impl_->counters.sky.rejected[static_cast<int>(InputReason::kIgnoredByMode)]++;
    return Status(InputReason::kIgnoredByMode, std::string("sky image unused in mode ") + EstimatorModeName(impl_->opt.mode));
  }
  OwnedImage img;
  if (!CopyImage(v, &img)) {
    std::ostringstream os;
    os << Where("sky", v.t_ns) << ": unusable view " << v.width << "x" << v.height << " stride " << v.stride_bytes
       << (v.data ? "" : " (null data)");
    return impl_->Reject(kSensorSky, InputReason::kInvalidSize, os.str());
  }
  return impl_->Enqueue(kSensorSky, v.t_ns, Payload(std::in_place_index<4>, std::move(img)));
}

InputStatus Estimator::AddGnssEpoch(const gnss::ObsEpoch& e) {
  const TimeNs t = e.time.ToTimeNs();
  if (impl_->opt.mode == EstimatorMode::kVio) {
    impl_->counters.gnss.rejected[static_cast<int>(InputReason::kIgnoredByMode)]++;
    return Status(InputReason::kIgnoredByMode, "GNSS epoch unused in vio mode");
  }
  if (e.sats.empty()) return impl_->Reject(kSensorGnss, InputReason::kInvalidSize, Where("gnss", t) + ": no satellites");
  if (e.sats.size() > 256)
    return impl_->Reject(kSensorGnss, InputReason::kInvalidSize, Where("gnss", t) + ": more than 256 satellites");
  for (const gnss::SatObs& s : e.sats) {
    if (s.sat.prn < 1 || s.sat.prn > 63)
      return impl_->Reject(kSensorGnss, InputReason::kInvalidValue, Where("gnss", t) + ": PRN " + std::to_string(s.sat.prn));
    if (s.signals.size() > 16)
      return impl_->Reject(kSensorGnss, InputReason::kInvalidSize,
                           Where("gnss", t) + ": " + s.sat.ToString() + " has more than 16 signals");
    for (const gnss::SignalObs& o : s.signals) {
      // NaN means "absent" in the GNSS module's convention; infinities are corrupt input.
      const double f[] = {o.pseudorange_m, o.carrier_cycles, o.doppler_hz, o.cn0_dbhz, o.pseudorange_std_m,
                          o.doppler_std_hz, o.lock_time_s};
      const char* n[] = {"pseudorange_m", "carrier_cycles", "doppler_hz", "cn0_dbhz", "pseudorange_std_m",
                         "doppler_std_hz", "lock_time_s"};
      for (int i = 0; i < 7; ++i)
        if (std::isinf(f[i]))
          return impl_->Reject(kSensorGnss, InputReason::kNonFinite,
                               Where("gnss", t) + ": " + s.sat.ToString() + " " + o.Code() + " " + n[i] + " is infinite");
      if (o.pseudorange_std_m < 0 || o.doppler_std_hz < 0)
        return impl_->Reject(kSensorGnss, InputReason::kInvalidValue,
                             Where("gnss", t) + ": " + s.sat.ToString() + " negative standard deviation");
    }
  }
  return impl_->Enqueue(kSensorGnss, t, Payload(std::in_place_index<3>, GnssItem{e}));
}

InputStatus Estimator::AddEphemeris(const gnss::KeplerEphemeris& eph) {
  InputStatus s = impl_->gnss_fe.AddEphemeris(eph);
  if (s.ok()) impl_->counters.ephemeris.accepted++;
  else impl_->counters.ephemeris.rejected[static_cast<int>(s.reason)]++;
  return s;
}

InputStatus Estimator::AddEphemeris(const gnss::GlonassEphemeris& eph) {
  InputStatus s = impl_->gnss_fe.AddEphemeris(eph);
  if (s.ok()) impl_->counters.ephemeris.accepted++;
  else impl_->counters.ephemeris.rejected[static_cast<int>(s.reason)]++;
  return s;
}

InputStatus Estimator::AddIonosphere(const gnss::KlobucharParams& k) {
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(k.alpha[i]) || !std::isfinite(k.beta[i]))
      return Status(InputReason::kNonFinite, "Klobuchar coefficient " + std::to_string(i) + " not finite");
  if (!k.valid) return Status(InputReason::kInvalidValue, "Klobuchar parameters flagged invalid");
  impl_->gnss_fe.SetIonosphere(k);
  return {};
}

void Estimator::Flush() { impl_->Process(impl_->buffer.Release(true)); }

EstimatorSnapshot Estimator::Snapshot() const { return impl_->Build(impl_->newest_input); }
EstimatorSnapshot Estimator::Snapshot(TimeNs now_ns) const { return impl_->Build(now_ns); }

std::vector<PoseEstimate> Estimator::TakeNewPoses() {
  std::vector<PoseEstimate> out;
  out.swap(impl_->new_poses);
  return out;
}

const Estimator::SkyMask& Estimator::LastSkyMask() const { return impl_->sky_mask; }
const InputCounters& Estimator::counters() const { return impl_->counters; }
const EstimatorOptions& Estimator::options() const { return impl_->opt; }
std::vector<vio::SolveTiming> Estimator::SolveTimings() const {
  return impl_->vio_ ? impl_->vio_->SolveTimings() : std::vector<vio::SolveTiming>{};
}

}  // namespace skygvins::fusion
