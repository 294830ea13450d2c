#include "estimator/vio/vio_estimator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <set>

#include "estimator/vio/initial_alignment.h"
#include "estimator/vio/initial_sfm.h"
#include "estimator/vio/vio_estimator_impl.h"

namespace skygvins::vio {
namespace {

constexpr size_t kMaxTimings = 100000;

std::string Fmt(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), fmt, a, b, c);
  return buf;
}

double Yaw(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

// Mid-point propagation of a state with one IMU step (same scheme as Preintegration).
void MidpointStep(double dt, const ImuSample& s0, const ImuSample& s1, const Eigen::Vector3d& ba,
                  const Eigen::Vector3d& bg, const Eigen::Vector3d& G, Eigen::Vector3d* P,
                  Eigen::Quaterniond* Q, Eigen::Vector3d* V) {
  const Eigen::Vector3d a0 = *Q * (s0.acc_b - ba) - G;
  const Eigen::Vector3d w = 0.5 * (s0.gyr_b + s1.gyr_b) - bg;
  *Q = (*Q * QuatExp(w * dt)).normalized();
  const Eigen::Vector3d a1 = *Q * (s1.acc_b - ba) - G;
  const Eigen::Vector3d a = 0.5 * (a0 + a1);
  *P += dt * *V + 0.5 * dt * dt * a;
  *V += dt * a;
}

ImuSample Interpolate(const ImuSample& a, const ImuSample& b, TimeNs t) {
  const double r = static_cast<double>(t - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  ImuSample s;
  s.t_ns = t;
  s.acc_b = (1 - r) * a.acc_b + r * b.acc_b;
  s.gyr_b = (1 - r) * a.gyr_b + r * b.gyr_b;
  return s;
}

}  // namespace

double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

// Pixels per unit of the normalized plane at the image centre (x direction), from the model
// itself so that every camera model works; VINS-Mono's nominal 460 px without a usable model.
static double CameraFocalPx(const CameraProjection* cam) {
  constexpr double kVinsFocal = 460.0;  // VINS-Mono FOCAL_LENGTH
  if (!cam || cam->width() < 2 || cam->height() < 2) return kVinsFocal;
  const Eigen::Vector2d c(0.5 * cam->width(), 0.5 * cam->height());
  Eigen::Vector3d a, b;
  if (!cam->Lift(c, &a) || !cam->Lift(c + Eigen::Vector2d(1.0, 0.0), &b) || !(a.z() > 0) || !(b.z() > 0))
    return kVinsFocal;
  const double d = (b.head<2>() / b.z() - a.head<2>() / a.z()).norm();
  return (std::isfinite(d) && d > 1e-6) ? 1.0 / d : kVinsFocal;
}

VioEstimator::Impl::Impl(const VioOptions& options, std::shared_ptr<const CameraProjection> camera)
    : opt_(options), camera_(std::move(camera)), fm_(options.window_size) {
  options_ok_ = opt_.IsValid(&options_error_);
  if (!(opt_.focal_for_info > 0.0)) opt_.focal_for_info = CameraFocalPx(camera_.get());
  N_ = opt_.window_size;
  R_b_c_ = opt_.q_b_c.normalized().toRotationMatrix();
  p_b_c_ = opt_.p_b_c;
  G_ = Eigen::Vector3d(0, 0, opt_.imu.gravity);
  t_.assign(N_ + 1, 0);
  P_.assign(N_ + 1, Eigen::Vector3d::Zero());
  V_ = Ba_ = Bg_ = P_;
  Q_.assign(N_ + 1, Eigen::Quaterniond::Identity());
  pre_.resize(N_ + 1);
  pose_par_.assign(N_ + 1, {});
  sb_par_.assign(N_ + 1, {});
  if (camera_) tracker_ = std::make_unique<FeatureTracker>(opt_.front_end, camera_);
  if (!options_ok_) health_.reasons = {"invalid options: " + options_error_};
}

InputStatus VioEstimator::Impl::Reject(InputError e, const std::string& msg, bool imu) {
  (imu ? health_.rejected_imu : health_.rejected_frames)++;
  health_.last_rejection = std::string(ToString(e)) + ": " + msg;
  return {e, msg};
}

InputStatus VioEstimator::Impl::AddImu(const ImuSample& s) {
  if (!options_ok_) return Reject(InputError::kInvalidField, "invalid options: " + options_error_, true);
  if (!s.gyr_b.allFinite() || !s.acc_b.allFinite())
    return Reject(InputError::kNonFinite, "imu t=" + std::to_string(s.t_ns) + ": non-finite gyr/acc", true);
  if (s.t_ns <= 0) return Reject(InputError::kBadTime, "imu t=" + std::to_string(s.t_ns) + " <= 0", true);
  if (have_imu_in_ && s.t_ns == last_imu_in_.t_ns)
    return Reject(InputError::kDuplicate, "imu t=" + std::to_string(s.t_ns) + " equals the previous sample", true);
  if (have_imu_in_ && s.t_ns < last_imu_in_.t_ns)
    return Reject(InputError::kOutOfOrder, "imu t=" + std::to_string(s.t_ns) + " before previous " +
                                               std::to_string(last_imu_in_.t_ns), true);
  if (have_imu_in_ && initialized_ && NsToSec(s.t_ns - last_imu_in_.t_ns) > opt_.max_imu_gap_s &&
      pending_.empty()) {
    // A clock jump or outage: never integrate across it; restart cleanly and say why.
    Reset(Fmt("IMU gap of %.3f s > max_imu_gap_s %.3f s", NsToSec(s.t_ns - last_imu_in_.t_ns),
              opt_.max_imu_gap_s), true);
    have_prev_ = false;
    imu_.clear();
  }
  have_imu_in_ = true;
  last_imu_in_ = s;
  imu_.push_back(s);
  if (initialized_ && pending_.empty()) PropagateLatest(s);
  TryProcess();
  return {};
}

InputStatus VioEstimator::Impl::AddPoints(TimeNs t, const std::vector<FeatureObservation>& features) {
  if (!options_ok_) return Reject(InputError::kInvalidField, "invalid options: " + options_error_, false);
  if (!camera_) return Reject(InputError::kNoCamera, "frame t=" + std::to_string(t) + ": no camera model", false);
  if (t <= 0) return Reject(InputError::kBadTime, "frame t=" + std::to_string(t) + " <= 0", false);
  if (have_frame_in_ && t == last_frame_in_)
    return Reject(InputError::kDuplicate, "frame t=" + std::to_string(t) + " equals the previous frame", false);
  if (have_frame_in_ && t < last_frame_in_)
    return Reject(InputError::kOutOfOrder, "frame t=" + std::to_string(t) + " before previous " +
                                               std::to_string(last_frame_in_), false);
  Frame f;
  f.t = t;
  std::set<uint64_t> ids;
  for (size_t i = 0; i < features.size(); ++i) {
    const FeatureObservation& o = features[i];
    if (!std::isfinite(o.u) || !std::isfinite(o.v))
      return Reject(InputError::kNonFinite, "frame t=" + std::to_string(t) + " feature " +
                                                std::to_string(o.id) + ": non-finite u/v", false);
    if (!ids.insert(o.id).second)
      return Reject(InputError::kInvalidField, "frame t=" + std::to_string(t) + ": duplicate feature id " +
                                                   std::to_string(o.id), false);
    Eigen::Vector3d ray;
    if (!camera_->Lift(Eigen::Vector2d(o.u, o.v), &ray) || !ray.allFinite() || ray.z() <= 1e-6)
      continue;  // outside the model's forward hemisphere: not usable for this pinhole-style VIO
    f.pts.emplace_back(o.id, ray / ray.z());
  }
  // Cap the features per frame like the image front end does (GVINS max_cnt): continuing
  // tracks first, then new ones in id order, so the solve cost stays bounded.
  const size_t cap = static_cast<size_t>(opt_.front_end.max_features);
  if (f.pts.size() > cap) {
    std::stable_partition(f.pts.begin(), f.pts.end(), [&](const auto& p) {
      return fm_.features().count(p.first) > 0;
    });
    f.pts.resize(cap);
  }
  have_frame_in_ = true;
  last_frame_in_ = t;
  InputStatus status;
  if (static_cast<int>(pending_.size()) >= opt_.max_pending_frames) {
    status = Reject(InputError::kQueueFull, "frame t=" + std::to_string(pending_.front().t) +
                                                " dropped: no IMU data up to its time", false);
  }
  while (static_cast<int>(pending_.size()) >= opt_.max_pending_frames) pending_.pop_front();
  pending_.push_back(std::move(f));
  TryProcess();
  return status;
}

void VioEstimator::Impl::TryProcess() {
  while (!pending_.empty() && have_imu_in_ && last_imu_in_.t_ns >= pending_.front().t) {
    Frame f = std::move(pending_.front());
    pending_.pop_front();
    if (have_prev_ && have_first_frame_ && f.t <= prev_.t_ns) continue;  // cannot happen: ordered input
    ProcessFrame(f);
  }
}

void VioEstimator::Impl::Reset(const std::string& reason, bool count_as_failure) {
  if (count_as_failure) {
    health_.num_resets++;
    health_.last_reset_reason = reason;
  }
  frame_count_ = 0;
  have_first_frame_ = false;
  initialized_ = false;
  fm_.Clear();
  prior_.reset();
  prior_blocks_.clear();
  fej_.Clear();
  bias_prior_pending_ = false;
  low_inlier_solves_ = 0;
  for (auto& p : pre_) p.reset();
  for (int i = 0; i <= N_; ++i) {
    P_[i].setZero();
    V_[i].setZero();
    Ba_[i].setZero();
    Bg_[i].setZero();
    Q_[i].setIdentity();
    t_[i] = 0;
  }
  have_last_ = false;
  latest_.valid = false;
  prop_pre_.reset();
  if (tracker_) tracker_->Reset();
  health_.state = VioState::kInitializing;
  health_.reasons = {"re-initializing after reset: " + reason};
  for (WindowFactorProvider* p : providers_) p->OnReset();
}

bool VioEstimator::Impl::IntegrateTo(TimeNs t) {
  if (!have_first_frame_) {
    while (!imu_.empty() && imu_.front().t_ns <= t) {
      prev_ = imu_.front();
      have_prev_ = true;
      imu_.pop_front();
    }
    if (!have_prev_) {
      prev_ = imu_.front();  // frame before the first IMU sample: hold the first sample
      have_prev_ = true;
    } else if (prev_.t_ns < t && !imu_.empty()) {
      prev_ = Interpolate(prev_, imu_.front(), t);
    }
    prev_.t_ns = t;
    return true;
  }
  const int k = frame_count_;
  while (prev_.t_ns < t) {
    if (imu_.empty()) break;
    ImuSample s = imu_.front();
    if (s.t_ns > t) s = Interpolate(prev_, imu_.front(), t);
    else imu_.pop_front();
    const double dt = NsToSec(s.t_ns - prev_.t_ns);
    if (dt > opt_.max_imu_gap_s) {
      Reset(Fmt("IMU gap of %.3f s > max_imu_gap_s %.3f s", dt, opt_.max_imu_gap_s), true);
      prev_ = s;
      return false;
    }
    pre_[k]->Push(dt, s.acc_b, s.gyr_b);
    MidpointStep(dt, prev_, s, Ba_[k], Bg_[k], G_, &P_[k], &Q_[k], &V_[k]);
    prev_ = s;
  }
  return true;
}

void VioEstimator::Impl::NewSlot(int k) {
  t_[k] = t_[k - 1];
  P_[k] = P_[k - 1];
  V_[k] = V_[k - 1];
  Q_[k] = Q_[k - 1];
  Ba_[k] = Ba_[k - 1];
  Bg_[k] = Bg_[k - 1];
  pre_[k] = std::make_unique<Preintegration>(prev_.acc_b, prev_.gyr_b, Ba_[k], Bg_[k], opt_.imu);
}

std::vector<Eigen::Matrix3d> VioEstimator::Impl::Rotations() const {
  std::vector<Eigen::Matrix3d> R;
  for (const auto& q : Q_) R.push_back(q.toRotationMatrix());
  return R;
}

void VioEstimator::Impl::ProcessFrame(const Frame& f) {
  const auto t_start = std::chrono::steady_clock::now();
  const double cpu_start = ThreadCpuMs();
  if (!IntegrateTo(f.t)) {
    // A reset happened; this frame starts the new window.
    IntegrateTo(f.t);
  }
  ++frames_processed_;
  if (!have_first_frame_) {
    have_first_frame_ = true;
    frame_count_ = 0;
    t_[0] = f.t;
    health_.state = VioState::kInitializing;
  }
  const int k = frame_count_;
  t_[k] = f.t;
  double parallax = 0;
  int tracked = 0;
  const double kf_parallax_px = !initialized_ && opt_.init_keyframe_parallax_px > 0.0
                                    ? opt_.init_keyframe_parallax_px : opt_.keyframe_parallax_px;
  const bool keyframe = fm_.AddFrame(k, f.pts, kf_parallax_px / opt_.focal_for_info,
                                     opt_.keyframe_min_tracks, &parallax, &tracked);
  last_tracked_count_ = static_cast<int>(f.pts.size());
  health_.tracked_features = static_cast<int>(f.pts.size());
  if (keyframe) ++keyframes_;
  const MarginalizationKind kind = keyframe ? MarginalizationKind::kOldest : MarginalizationKind::kSecondNewest;
  SolveTiming timing;
  timing.t_ns = f.t;
  if (!initialized_) {
    if (k < N_) {
      health_.reasons = {Fmt("window filling: %.0f of %.0f frames", k + 1, N_ + 1)};
      frame_count_ = k + 1;
      NewSlot(k + 1);
      return;
    }
    if (!TryInitialize()) {
      Slide(kind);
      return;
    }
    initialized_ = true;
    fej_from_ns_ = f.t + SecToNs(opt_.first_estimate_delay_s);
    health_.state = VioState::kTracking;
    health_.reasons.clear();
  } else {
    fm_.Triangulate(P_, Rotations(), R_b_c_, p_b_c_);
  }
  if (!Optimize(&timing)) {
    health_.unusable_solves++;
    health_.reasons = {"last solve unusable: previous estimate kept"};
  } else if (!health_.reasons.empty() && health_.reasons[0].rfind("last solve", 0) == 0) {
    health_.reasons.clear();
  }
  std::string why;
  health_.visual_inlier_ratio = timing.visual_inlier_ratio;
  low_inlier_solves_ = timing.visual_inlier_ratio < opt_.failure.min_visual_inlier_ratio ? low_inlier_solves_ + 1 : 0;
  if (DetectFailure(&why)) {
    Reset("failure detected: " + why, true);
    return;
  }
  have_last_ = true;
  last_P_ = P_[N_];
  last_Q_ = Q_[N_];
  const auto t_marg = std::chrono::steady_clock::now();
  Marginalize(kind);
  Slide(kind);
  fm_.RemoveNegativeDepth();
  ReintegrateIfBiasMoved();
  timing.prior_gauge_leak = health_.prior_gauge_leak;
  timing.marginalize_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_marg).count();
  if (opt_.compute_covariance) ComputeNewestCovariance();
  UpdateLatest();
  timing.total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start).count();
  timing.total_cpu_ms = ThreadCpuMs() - cpu_start;
  if (timings_.size() < kMaxTimings) timings_.push_back(timing);
}

void VioEstimator::Impl::Slide(MarginalizationKind kind) {
  if (kind == MarginalizationKind::kOldest) {
    const Eigen::Matrix3d R_c_old = Q_[0].toRotationMatrix() * R_b_c_;
    const Eigen::Vector3d p_c_old = P_[0] + Q_[0] * p_b_c_;
    for (int i = 0; i < N_; ++i) {
      t_[i] = t_[i + 1];
      P_[i] = P_[i + 1];
      V_[i] = V_[i + 1];
      Q_[i] = Q_[i + 1];
      Ba_[i] = Ba_[i + 1];
      Bg_[i] = Bg_[i + 1];
      pre_[i] = std::move(pre_[i + 1]);
    }
    pre_[0].reset();
    const Eigen::Matrix3d R_c_new = Q_[0].toRotationMatrix() * R_b_c_;
    const Eigen::Vector3d p_c_new = P_[0] + Q_[0] * p_b_c_;
    fm_.RemoveOldest(initialized_, R_c_old, p_c_old, R_c_new, p_c_new);
  } else {
    pre_[N_ - 1]->Append(*pre_[N_]);
    t_[N_ - 1] = t_[N_];
    P_[N_ - 1] = P_[N_];
    V_[N_ - 1] = V_[N_];
    Q_[N_ - 1] = Q_[N_];
    Ba_[N_ - 1] = Ba_[N_];
    Bg_[N_ - 1] = Bg_[N_];
    fm_.RemoveSecondNewest(N_);
  }
  NewSlot(N_);
  for (WindowFactorProvider* p : providers_) p->OnWindowSlid(kind, kind == MarginalizationKind::kOldest ? 0 : N_ - 1);
}

bool VioEstimator::Impl::TryInitialize() {
  const int n = N_ + 1;
  const SfmResult sfm = SolveWindowSfm(fm_, n, opt_.focal_for_info, opt_.init_min_parallax_px,
                                       opt_.init_min_correspondences);
  if (!sfm.ok) {
    health_.reasons = {"initialization: " + sfm.reason};
    return false;
  }
  std::vector<Eigen::Matrix3d> R_l_b(n);
  for (int i = 0; i < n; ++i) R_l_b[i] = sfm.R_l_c[i] * R_b_c_.transpose();
  std::vector<Preintegration*> pres(n, nullptr);
  for (int i = 1; i < n; ++i) pres[i] = pre_[i].get();
  const AlignmentResult al = AlignVisualInertial(R_l_b, sfm.p_l_c, p_b_c_, pres, Bg_[0], opt_.imu.gravity);
  if (!al.ok) {
    health_.reasons = {"initialization: " + al.reason};
    if (al.acc_excitation < opt_.init_min_acc_excitation)
      health_.reasons.push_back(Fmt("too little excitation: acc std %.3f m/s^2 < %.3f",
                                    al.acc_excitation, opt_.init_min_acc_excitation));
    return false;
  }
  // Plausibility of the metric scale: a window with little acceleration leaves it poorly
  // determined (street01 once started at 9.7 m/s instead of 2). Reject and retry on the next
  // frame (the window slides, the excitation grows), with the reason in the health summary.
  double max_speed = 0.0;
  for (int i = 0; i < n; ++i) max_speed = std::max(max_speed, al.v_b[i].norm());
  if (opt_.init_max_scale_rel_sigma > 0.0 && !(al.scale_rel_sigma <= opt_.init_max_scale_rel_sigma)) {
    health_.reasons = {Fmt("initialization: scale %.3f poorly observed (relative sigma %.3f > %.3f); "
                           "waiting for more acceleration", al.scale, al.scale_rel_sigma,
                           opt_.init_max_scale_rel_sigma)};
    return false;
  }
  if (max_speed > opt_.init_max_speed) {
    health_.reasons = {Fmt("initialization: implausible speed %.1f m/s > %.1f (scale %.3f)", max_speed,
                           opt_.init_max_speed, al.scale)};
    return false;
  }
  // Gravity-aligned world with the yaw of the oldest body frame removed.
  Eigen::Matrix3d R0 = Eigen::Quaterniond::FromTwoVectors(al.g_l, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double yaw = Yaw(R0 * R_l_b[0]);
  R0 = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R0;
  const Eigen::Vector3d p0 = al.scale * sfm.p_l_c[0] - R_l_b[0] * p_b_c_;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p_l_b = al.scale * sfm.p_l_c[i] - R_l_b[i] * p_b_c_;
    P_[i] = R0 * (p_l_b - p0);
    Q_[i] = Eigen::Quaterniond(R0 * R_l_b[i]).normalized();
    V_[i] = R0 * R_l_b[i] * al.v_b[i];
    Ba_[i].setZero();
    Bg_[i] = al.bg;
  }
  for (auto& [id, f] : fm_.mutable_features()) {
    f.depth = -1.0;
    f.solved = false;
  }
  fm_.Triangulate(P_, Rotations(), R_b_c_, p_b_c_, false);
  bias_prior_pending_ = opt_.init_acc_bias_sigma > 0.0;
  return true;
}

bool VioEstimator::Impl::DetectFailure(std::string* why) const {
  const FailureOptions& fo = opt_.failure;
  const int k = N_;
  if (last_tracked_count_ < fo.min_tracked_features) {
    *why = Fmt("only %.0f tracked features < %.0f", last_tracked_count_, fo.min_tracked_features);
    return true;
  }
  if (Ba_[k].norm() > fo.max_acc_bias) {
    *why = Fmt("accelerometer bias %.2f m/s^2 > %.2f", Ba_[k].norm(), fo.max_acc_bias);
    return true;
  }
  if (Bg_[k].norm() > fo.max_gyr_bias) {
    *why = Fmt("gyroscope bias %.2f rad/s > %.2f", Bg_[k].norm(), fo.max_gyr_bias);
    return true;
  }
  if (fo.max_low_inlier_solves > 0 && low_inlier_solves_ >= fo.max_low_inlier_solves) {
    *why = Fmt("visual factors switched off by the robust loss: %.0f%% within 3 sigma (< %.0f%%) for %.0f solves",
               100.0 * health_.visual_inlier_ratio, 100.0 * fo.min_visual_inlier_ratio, low_inlier_solves_);
    return true;
  }
  if (!P_[k].allFinite() || !Q_[k].coeffs().allFinite() || !V_[k].allFinite()) {
    *why = "non-finite state";
    return true;
  }
  if (have_last_) {
    if ((P_[k] - last_P_).norm() > fo.max_translation_jump) {
      *why = Fmt("translation jump %.2f m > %.2f", (P_[k] - last_P_).norm(), fo.max_translation_jump);
      return true;
    }
    if (std::abs(P_[k].z() - last_P_.z()) > fo.max_z_jump) {
      *why = Fmt("vertical jump %.2f m > %.2f", std::abs(P_[k].z() - last_P_.z()), fo.max_z_jump);
      return true;
    }
    const double ang = Eigen::AngleAxisd(last_Q_.conjugate() * Q_[k]).angle() * 180.0 / M_PI;
    if (ang > fo.max_rotation_jump_deg) {
      *why = Fmt("rotation jump %.1f deg > %.1f", ang, fo.max_rotation_jump_deg);
      return true;
    }
  }
  return false;
}

void VioEstimator::Impl::ReintegrateIfBiasMoved() {
  for (int i = 1; i <= N_; ++i) {
    if (!pre_[i]) continue;
    if ((Ba_[i - 1] - pre_[i]->linearized_ba()).norm() > opt_.bias_reintegrate_acc ||
        (Bg_[i - 1] - pre_[i]->linearized_bg()).norm() > opt_.bias_reintegrate_gyr)
      pre_[i]->Repropagate(Ba_[i - 1], Bg_[i - 1]);
  }
}

void VioEstimator::Impl::UpdateLatest() {
  const int k = N_;  // after a slide, slot N holds a copy of the newest state
  latest_.t_ns = t_[k];
  latest_.p_w_b = P_[k];
  latest_.q_w_b = Q_[k];
  latest_.v_w = V_[k];
  latest_.valid = initialized_;
  latest_ba_ = Ba_[k];
  latest_bg_ = Bg_[k];
  latest_solved_t_ = t_[k];
  latest_imu_ = prev_;
  prop_pre_ = std::make_unique<Preintegration>(prev_.acc_b, prev_.gyr_b, latest_ba_, latest_bg_, opt_.imu);
  for (const ImuSample& s : imu_) PropagateLatest(s);
}

void VioEstimator::Impl::PropagateLatest(const ImuSample& s) {
  if (!initialized_ || !prop_pre_ || s.t_ns <= latest_imu_.t_ns) return;
  const double dt = NsToSec(s.t_ns - latest_imu_.t_ns);
  if (dt > opt_.max_imu_gap_s) {
    latest_.valid = false;
    return;
  }
  MidpointStep(dt, latest_imu_, s, latest_ba_, latest_bg_, G_, &latest_.p_w_b, &latest_.q_w_b, &latest_.v_w);
  prop_pre_->Push(dt, s.acc_b, s.gyr_b);
  latest_imu_ = s;
  latest_.t_ns = s.t_ns;
}

WindowParameters VioEstimator::Impl::MakeWindowParameters(int num_states) {
  WindowParameters w;
  w.num_states = num_states;
  w.is_full = num_states == N_ + 1;
  for (int i = 0; i < num_states; ++i) {
    w.t_ns.push_back(t_[i]);
    w.pose.push_back(pose_par_[i].data());
    w.speed_bias.push_back(sb_par_[i].data());
  }
  if (opt_.first_estimate_jacobians && opt_.provider_first_estimates)
    w.first_estimates = [this](ceres::CostFunction* c, const std::vector<double*>& b) { return Fej(c, b); };
  return w;
}

// ---------------------------------------------------------------------------------------
VioEstimator::VioEstimator(const VioOptions& options, std::shared_ptr<const CameraProjection> camera)
    : impl_(std::make_unique<Impl>(options, std::move(camera))) {}
VioEstimator::~VioEstimator() = default;

bool VioEstimator::ValidOptions() const { return impl_->options_ok_; }
const std::string& VioEstimator::OptionsError() const { return impl_->options_error_; }
InputStatus VioEstimator::AddImu(const ImuSample& sample) { return impl_->AddImu(sample); }
InputStatus VioEstimator::AddFeatureFrame(const FeatureFrame& frame) {
  return impl_->AddPoints(frame.t_ns, frame.features);
}

InputStatus VioEstimator::AddImage(TimeNs t_ns, const GrayImageView& image) {
  Impl& m = *impl_;
  if (!m.camera_) return m.Reject(InputError::kNoCamera, "image t=" + std::to_string(t_ns) + ": no camera model", false);
  if (!image.data || image.width < 16 || image.height < 16 || image.stride < image.width)
    return m.Reject(InputError::kBadImage, "image t=" + std::to_string(t_ns) + ": null data or bad size/stride (" +
                                               std::to_string(image.width) + "x" + std::to_string(image.height) +
                                               ", stride " + std::to_string(image.stride) + ")", false);
  if (t_ns <= 0 || (m.have_frame_in_ && t_ns <= m.last_frame_in_))
    return m.AddPoints(t_ns, {});  // same checks and reasons as for track frames
  m.last_features_ = m.tracker_->Track(image);
  return m.AddPoints(t_ns, m.last_features_);
}

void VioEstimator::AddFactorProvider(WindowFactorProvider* provider) {
  if (provider && std::find(impl_->providers_.begin(), impl_->providers_.end(), provider) == impl_->providers_.end())
    impl_->providers_.push_back(provider);
}
void VioEstimator::RemoveFactorProvider(WindowFactorProvider* provider) {
  auto& v = impl_->providers_;
  v.erase(std::remove(v.begin(), v.end(), provider), v.end());
}

VioState VioEstimator::State() const { return impl_->health_.state; }
VioHealth VioEstimator::Health() const { return impl_->health_; }

std::vector<WindowState> VioEstimator::WindowStates() const {
  const Impl& m = *impl_;
  std::vector<WindowState> out;
  if (!m.initialized_) return out;
  for (int i = 0; i < m.N_; ++i)
    out.push_back({m.t_[i], m.P_[i], m.Q_[i], m.V_[i], m.Ba_[i], m.Bg_[i]});
  return out;
}

std::optional<WindowState> VioEstimator::NewestState() const {
  const Impl& m = *impl_;
  if (!m.initialized_) return std::nullopt;
  const int k = m.N_;
  return WindowState{m.t_[k], m.P_[k], m.Q_[k], m.V_[k], m.Ba_[k], m.Bg_[k]};
}

PoseEstimate VioEstimator::LatestPose() const {
  const Impl& m = *impl_;
  PoseEstimate p = m.latest_;
  if (!m.initialized_) {
    p.valid = false;
    return p;
  }
  if (NsToSec(p.t_ns - m.latest_solved_t_) > m.opt_.max_propagation_s) p.valid = false;
  p.cov = m.newest_cov_;
  if (m.prop_pre_ && m.prop_pre_->num_samples() > 0) {
    // Add the propagation uncertainty since the newest state (position in world, rotation).
    const Eigen::Matrix3d R = m.Q_[m.N_].toRotationMatrix();
    const auto& C = m.prop_pre_->covariance();
    p.cov.topLeftCorner<3, 3>() += R * C.block<3, 3>(Preintegration::kP, Preintegration::kP) * R.transpose();
    p.cov.bottomRightCorner<3, 3>() += C.block<3, 3>(Preintegration::kR, Preintegration::kR);
  }
  return p;
}

const std::vector<SolveTiming>& VioEstimator::SolveTimings() const { return impl_->timings_; }
int VioEstimator::FramesProcessed() const { return impl_->frames_processed_; }
int VioEstimator::KeyframesAdded() const { return impl_->keyframes_; }
std::vector<FeatureObservation> VioEstimator::LastTrackedFeatures() const { return impl_->last_features_; }
void VioEstimator::Reset(const std::string& reason) { impl_->Reset(reason, true); }

}  // namespace skygvins::vio
