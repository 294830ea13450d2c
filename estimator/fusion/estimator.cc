#include "estimator/fusion/estimator.h"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <variant>

#include "estimator/common/constants.h"
#include "estimator/common/geodesy.h"
#include "estimator/fusion/gnss_frontend.h"
#include "estimator/fusion/health.h"
#include "estimator/fusion/imu_attitude.h"
#include "estimator/fusion/reorder_buffer.h"
#include "estimator/fusion/sky_gate.h"

namespace skygvins::fusion {
namespace {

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

}  // namespace

struct Estimator::Impl {
  explicit Impl(const EstimatorOptions& o)
      : opt(o),
        buffer(o.reorder_window_ns, static_cast<size_t>(o.max_buffered_inputs)),
        attitude(o.imu.gravity_m_s2, o.imu.max_gap_s),
        gnss_fe(o),
        sky(o) {}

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
  Eigen::Vector3d last_fix_ecef = Eigen::Vector3d::Zero();
  TimeNs last_epoch_t = 0;
  std::string gnss_wait_reason = "no GNSS epoch received yet";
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
    gnss_fe.ResetTracking();
    sky.Reset();
    has_anchor = false;
    has_fix = false;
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
        case 0: attitude.Add(std::get<0>(it.payload)); break;
        case 1: OnCameraFrame(it.t_ns); break;
        case 2: OnCameraFrame(it.t_ns); break;
        case 3: OnGnss(std::get<3>(it.payload).epoch, it.t_ns); break;
        case 4: sky.AddImage(std::move(std::get<4>(it.payload))); break;
      }
      if (it.payload.index() == 1 || it.payload.index() == 2 || it.payload.index() == 3)
        snap.last_solve_ms = Elapsed(t0);
    }
  }

  std::optional<SkyGate::Attitude> SkyAttitudeEnu() const {
    if (!heading_ok || !has_anchor || !attitude.ready()) return std::nullopt;
    return SkyGate::Attitude{anchor_ecef, psi_heading, attitude.q_w_b()};
  }

  void OnGnss(const gnss::ObsEpoch& epoch, TimeNs t) {
    if (opt.mode == EstimatorMode::kVio) return;
    std::optional<Eigen::Vector3d> prior;
    if (has_fix && NsToSec(t - fix_t) < opt.gnss.stale_after_s) prior = last_fix_ecef;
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
      has_fix = true;
      fix_t = t;
      last_fix_ecef = r.p_ecef;
      fix_p_enu = R_enu_ecef * (r.p_ecef - anchor_ecef);
      fix_cov_p = R_enu_ecef * r.cov_p_ecef * R_enu_ecef.transpose();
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
      gnss_wait_reason.clear();
    }
    snap.gnss_epoch_t_ns = t;
    snap.satellites = r.sats;
    snap.num_used_satellites = 0;
    for (const SatelliteRecord& s : r.sats) snap.num_used_satellites += s.used ? 1 : 0;
    snap.sky_image_t_ns = r.sky_used ? sky.last_image_t_ns() : 0;
    last_epoch = std::move(r);
    // Without a camera stream, publish one pose per GNSS epoch.
    if (last_camera_t == 0 || NsToSec(t - last_camera_t) > 1.0) EmitPose(t);
  }

  void OnCameraFrame(TimeNs t) {
    last_camera_t = t;
    EmitPose(t);
  }

  void EmitPose(TimeNs t) {
    PoseEstimate p;
    p.t_ns = t;
    p.q_w_b = attitude.ready() ? attitude.q_w_b() : Eigen::Quaterniond::Identity();
    // Yaw is unobserved by the IMU attitude alone.
    p.cov_rot = Eigen::Vector3d(1e-3, 1e-3, kPi * kPi).asDiagonal();
    const bool fresh = has_fix && NsToSec(t - fix_t) < opt.gnss.stale_after_s && t >= fix_t - opt.reorder_window_ns;
    if (fresh) {
      const double dt = NsToSec(t - fix_t);
      p.valid = true;
      p.global_valid = true;
      p.anchor_ecef = anchor_ecef;
      p.yaw_offset_rad = 0.0;
      p.p_enu = fix_p_enu + fix_v_enu * dt;
      p.v_enu = fix_v_enu;
      p.cov_p_enu = fix_cov_p + fix_cov_v * dt * dt;
      p.cov_v_enu = fix_cov_v;
      p.p_w = p.p_enu;
      p.v_w = p.v_enu;
      p.cov_p_w = p.cov_p_enu;
      p.q_enu_b = heading_ok ? Eigen::Quaterniond(Eigen::AngleAxisd(psi_heading, Eigen::Vector3d::UnitZ())) * p.q_w_b
                             : p.q_w_b;
      p.yaw_offset_rad = heading_ok ? psi_heading : 0.0;
      p.p_ecef = anchor_ecef + R_enu_ecef.transpose() * p.p_enu;
      p.lla = EcefToLla(p.p_ecef);
    }
    snap.pose = p;
    new_poses.push_back(p);
  }

  void UpdateState() {
    if (opt.mode == EstimatorMode::kVio) {
      snap.state = EstimatorState::kInitializing;
      snap.state_reason = "vio mode: visual-inertial odometry is not yet fused in this build (IMU attitude only)";
      return;
    }
    const TimeNs now = newest_input;
    if (!has_fix) {
      snap.state = EstimatorState::kInitializing;
      snap.state_reason = "waiting for GNSS: " + gnss_wait_reason;
      return;
    }
    const double age = NsToSec(now - fix_t);
    if (age >= opt.gnss.stale_after_s) {
      std::ostringstream os;
      os << "GNSS absent or unusable for " << age << " s (" << (gnss_wait_reason.empty() ? "no epochs" : gnss_wait_reason)
         << "); no VIO in this build to bridge it";
      snap.state = EstimatorState::kDegraded;
      snap.state_reason = os.str();
      return;
    }
    snap.state = EstimatorState::kGnssVio;
    snap.state_reason = "first implementation: per-epoch GNSS fix + IMU attitude (VIO not yet fused)";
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
      h.message = std::string(EstimatorStateName(s.state)) + ": " + s.state_reason;
      switch (s.state) {
        case EstimatorState::kGnssVio: h.level = HealthLevel::kOk; break;
        case EstimatorState::kVio: h.level = gnss_mode ? HealthLevel::kWarn : HealthLevel::kOk; break;
        case EstimatorState::kInitializing: h.level = HealthLevel::kWarn; break;
        case EstimatorState::kDegraded: {
          const double age = has_fix ? NsToSec(now - fix_t) : 1e9;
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

}  // namespace skygvins::fusion
