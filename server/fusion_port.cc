// EstimatorPort on skygvins::Estimator (estimator/fusion): DDS samples -> estimator inputs, and
// the estimator snapshot -> API types. The only translation unit of server/ that includes
// estimator headers.
#include <cmath>
#include <map>

#include "estimator/common/geodesy.h"
#include "estimator/fusion/estimator.h"
#include "estimator/gnss/gnss_time.h"
#include "proto/ubx_signals.h"
#include "server/estimator_port.h"
#include "server/rig.h"

namespace skygvins::server {

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

const char* SystemName(GnssSystem s) {
  switch (s) {
    case GnssSystem::kGps: return "GPS";
    case GnssSystem::kGlonass: return "GLONASS";
    case GnssSystem::kGalileo: return "GALILEO";
    case GnssSystem::kBeidou: return "BEIDOU";
    case GnssSystem::kQzss: return "QZSS";
    case GnssSystem::kSbas: return "SBAS";
  }
  return "?";
}

gnss::TimeSystem EphTimeSystem(GnssSystem s) {
  switch (s) {
    case GnssSystem::kGalileo: return gnss::TimeSystem::kGst;
    case GnssSystem::kBeidou: return gnss::TimeSystem::kBdt;
    default: return gnss::TimeSystem::kGpst;
  }
}

Verdict FromStatus(const fusion::InputStatus& st) {
  if (st.ok()) return {};
  return Verdict{Reject::kEstimator, std::string(fusion::InputReasonName(st.reason)) + ": " + st.message};
}

template <class Img>
fusion::ImageView View(const Img& img) {
  fusion::ImageView v;
  v.t_ns = img.header().stamp_ns();
  v.width = static_cast<int>(img.width());
  v.height = static_cast<int>(img.height());
  v.stride_bytes = static_cast<int>(img.step());
  v.format = img.encoding().to_string() == "mono8" ? fusion::PixelFormat::kGray8
             : img.encoding().to_string() == "rgb8" ? fusion::PixelFormat::kRgb8
                                         : fusion::PixelFormat::kBgr8;
  v.data = img.pixels().data();
  return v;
}

gnss::ObsEpoch ToEpoch(const skygvins_dds::GnssObsEpoch& m) {
  gnss::ObsEpoch e;
  e.time = gnss::GnssTime::FromWeekTow(gnss::TimeSystem::kGpst, m.week(), m.rcv_tow_s());
  e.flag = (m.rec_stat() & 2) ? 1 : 0;  // clkReset
  for (const auto& s : m.signals()) {
    auto sys = dds::SystemFromGnssId(s.gnss_id());
    char band = 0, attr = 0;
    if (!sys || !dds::SigIdToRinex(s.gnss_id(), s.sig_id(), &band, &attr)) continue;  // counted by caller? signals only
    SatId id{*sys, s.sv_id()};
    gnss::SatObs* so = nullptr;
    for (auto& x : e.sats) {
      if (x.sat == id) so = &x;
    }
    if (so == nullptr) {
      e.sats.push_back(gnss::SatObs{});
      so = &e.sats.back();
      so->sat = id;
      if (*sys == GnssSystem::kGlonass) so->glo_freq_channel = static_cast<int>(s.freq_id()) - 7;
    }
    gnss::SignalObs* o = so->FindOrAdd(band, attr);
    const bool pr_ok = s.trk_stat() & skygvins_dds::TRK_PR_VALID;
    const bool cp_ok = s.trk_stat() & skygvins_dds::TRK_CP_VALID;
    o->pseudorange_m = pr_ok ? s.pseudorange_m() : gnss::kNaN;
    o->carrier_cycles = cp_ok ? s.carrier_phase_cyc() : gnss::kNaN;
    o->doppler_hz = s.doppler_hz();
    o->cn0_dbhz = s.cn0_dbhz();
    o->pseudorange_std_m = s.pseudorange_std_m() > 0 ? s.pseudorange_std_m() : gnss::kNaN;
    o->carrier_std_cycles = s.carrier_phase_std_cyc() > 0 ? s.carrier_phase_std_cyc() : gnss::kNaN;
    o->doppler_std_hz = s.doppler_std_hz() > 0 ? s.doppler_std_hz() : gnss::kNaN;
    o->lock_time_s = s.lock_time_ms() * 1e-3;
    o->flags = s.trk_stat();
  }
  return e;
}

gnss::KeplerEphemeris ToKepler(const skygvins_dds::KeplerEphemeris& m) {
  gnss::KeplerEphemeris k;
  k.sat = SatId{*dds::SystemFromGnssId(m.gnss_id()), m.sv_id()};
  const gnss::TimeSystem ts = EphTimeSystem(k.sat.system);
  k.toe = gnss::GnssTime::FromWeekTow(ts, m.week(), m.toe_s());
  // toc may lie in the neighbouring week of toe.
  int toc_week = m.week();
  if (m.toc_s() - m.toe_s() > 302400) --toc_week;
  if (m.toe_s() - m.toc_s() > 302400) ++toc_week;
  k.toc = gnss::GnssTime::FromWeekTow(ts, toc_week, m.toc_s());
  // gnss::KeplerEphemeris::week: GPS week for GPS/Galileo/QZSS (RINEX 3), BDT week for BeiDou.
  k.week = k.sat.system == GnssSystem::kBeidou ? m.week() : k.toe.ToWeekTow(gnss::TimeSystem::kGpst).week;
  k.toe_sow = m.toe_s();
  k.af0 = m.af0_s();
  k.af1 = m.af1_sps();
  k.af2 = m.af2_sps2();
  k.iode = m.iode();
  k.iodc = m.iodc();
  k.crs = m.crs_m();
  k.crc = m.crc_m();
  k.cus = m.cus_rad();
  k.cuc = m.cuc_rad();
  k.cis = m.cis_rad();
  k.cic = m.cic_rad();
  k.delta_n = m.delta_n_radps();
  k.m0 = m.m0_rad();
  k.e = m.ecc();
  k.sqrt_a = m.sqrt_a();
  k.omega0 = m.omega0_rad();
  k.i0 = m.i0_rad();
  k.omega = m.omega_rad();
  k.omega_dot = m.omega_dot_radps();
  k.idot = m.idot_radps();
  k.tgd = {m.tgd1_s(), m.tgd2_s()};
  k.health = m.sv_health();
  k.sv_accuracy_m = m.ura_m();
  return k;
}

gnss::GlonassEphemeris ToGlonass(const skygvins_dds::GlonassEphemeris& m) {
  gnss::GlonassEphemeris g;
  g.sat = SatId{GnssSystem::kGlonass, m.sv_id()};
  g.toe = gnss::GnssTime::FromWeekTow(gnss::TimeSystem::kGpst, m.week(), m.toe_s());
  g.tau_n = m.tau_n_s();
  g.gamma_n = m.gamma_n();
  g.p_pz90 = Eigen::Vector3d(m.pos_m()[0], m.pos_m()[1], m.pos_m()[2]);
  g.v_pz90 = Eigen::Vector3d(m.vel_mps()[0], m.vel_mps()[1], m.vel_mps()[2]);
  g.a_pz90 = Eigen::Vector3d(m.acc_mps2()[0], m.acc_mps2()[1], m.acc_mps2()[2]);
  g.health = m.sv_health();
  g.freq_channel = m.freq_num();
  g.age_days = m.age_days();
  g.frame_time_sow = m.tk_s();
  return g;
}

template <int R, int C>
void Cov6(const Eigen::Matrix3d& p, const Eigen::Matrix3d& r, std::array<double, 36>* out) {
  out->fill(0.0);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      (*out)[i * 6 + j] = p(i, j);
      (*out)[(i + 3) * 6 + (j + 3)] = r(i, j);
    }
  }
}

api::Pose ToApiPose(const fusion::PoseEstimate& p, const std::string& state) {
  api::Pose a;
  a.t_ns = p.t_ns;
  a.state = state;
  a.valid = p.valid;
  a.global = p.global_valid;
  if (p.global_valid) {
    a.frame = "enu";
    a.lat_deg = p.lla.lat_rad * kRadToDeg;
    a.lon_deg = p.lla.lon_rad * kRadToDeg;
    a.height_m = p.lla.height_m;
    const Lla anchor = EcefToLla(p.anchor_ecef);
    a.anchor_lla = {anchor.lat_rad * kRadToDeg, anchor.lon_rad * kRadToDeg, anchor.height_m};
    a.p_ecef_m = {p.p_ecef.x(), p.p_ecef.y(), p.p_ecef.z()};
    a.p_enu_m = {p.p_enu.x(), p.p_enu.y(), p.p_enu.z()};
    a.q_enu_body = {p.q_enu_b.x(), p.q_enu_b.y(), p.q_enu_b.z(), p.q_enu_b.w()};
    a.v_enu_mps = {p.v_enu.x(), p.v_enu.y(), p.v_enu.z()};
    Cov6<6, 6>(p.cov_p_enu, p.cov_rot, &a.covariance);
  } else {
    a.frame = "local";
    a.p_enu_m = {p.p_w.x(), p.p_w.y(), p.p_w.z()};
    a.q_enu_body = {p.q_w_b.x(), p.q_w_b.y(), p.q_w_b.z(), p.q_w_b.w()};
    a.v_enu_mps = {p.v_w.x(), p.v_w.y(), p.v_w.z()};
    Cov6<6, 6>(p.cov_p_w, p.cov_rot, &a.covariance);
  }
  return a;
}

class FusionPort final : public EstimatorPort {
 public:
  explicit FusionPort(std::unique_ptr<fusion::Estimator> est) : est_(std::move(est)) {}

  Verdict Feed(const IngestSample& s) override {
    struct Visitor {
      FusionPort* self;
      Verdict operator()(const skygvins_dds::ImuSample& m) {
        fusion::ImuSample x;
        x.t_ns = m.header().stamp_ns();
        x.gyro_rad_s = Eigen::Vector3d(m.gyro_radps().x(), m.gyro_radps().y(), m.gyro_radps().z());
        x.accel_m_s2 = Eigen::Vector3d(m.accel_mps2().x(), m.accel_mps2().y(), m.accel_mps2().z());
        return FromStatus(self->est_->AddImu(x));
      }
      Verdict operator()(const std::shared_ptr<const skygvins_dds::CameraImage>& m) {
        return FromStatus(self->est_->AddImage(View(*m)));
      }
      Verdict operator()(const skygvins_dds::FeatureFrame& m) {
        fusion::FeatureFrame f;
        f.t_ns = m.header().stamp_ns();
        f.features.reserve(m.tracks().size());
        for (const auto& t : m.tracks()) f.features.push_back(fusion::FeatureObservation{t.feature_id(), t.u_px(), t.v_px()});
        return FromStatus(self->est_->AddFeatureFrame(f));
      }
      Verdict operator()(const std::shared_ptr<const skygvins_dds::SkyImage>& m) {
        self->last_sky_ = m;
        return FromStatus(self->est_->AddSkyImage(View(*m)));
      }
      Verdict operator()(const skygvins_dds::GnssObsEpoch& m) { return FromStatus(self->est_->AddGnssEpoch(ToEpoch(m))); }
      Verdict operator()(const skygvins_dds::KeplerEphemeris& m) { return FromStatus(self->est_->AddEphemeris(ToKepler(m))); }
      Verdict operator()(const skygvins_dds::GlonassEphemeris& m) { return FromStatus(self->est_->AddEphemeris(ToGlonass(m))); }
      Verdict operator()(const skygvins_dds::KlobucharIono& m) {
        if (m.gnss_id() != skygvins_dds::GNSS_ID_GPS) return {};  // the estimator uses the GPS set
        gnss::KlobucharParams k;
        for (int i = 0; i < 4; ++i) {
          k.alpha[i] = m.alpha()[i];
          k.beta[i] = m.beta()[i];
        }
        k.valid = true;
        return FromStatus(self->est_->AddIonosphere(k));
      }
    };
    return std::visit(Visitor{this}, s.payload);
  }

  void Flush() override { est_->Flush(); }

  PortOutput Output(int64_t sensor_now_ns) override {
    PortOutput out;
    const fusion::EstimatorSnapshot snap = est_->Snapshot(sensor_now_ns);
    out.state = fusion::EstimatorStateName(snap.state);
    out.waiting_for = snap.state_reason;
    out.last_solve_ms = snap.last_solve_ms;
    out.has_pose = snap.pose.t_ns > 0;
    if (out.has_pose) out.pose = ToApiPose(snap.pose, out.state);
    for (const auto& p : est_->TakeNewPoses()) out.new_poses.push_back(ToApiPose(p, out.state));
    out.satellites.t_ns = snap.gnss_epoch_t_ns;
    for (const auto& r : snap.satellites) {
      api::Satellite s;
      s.sat = r.id.ToString();
      s.system = SystemName(r.id.system);
      s.prn = r.id.prn;
      s.az_deg = r.has_azel ? r.az_rad * kRadToDeg : std::nan("");
      s.el_deg = r.has_azel ? r.el_rad * kRadToDeg : std::nan("");
      // A satellite projected outside the image circle has a pixel but is not in the image.
      s.in_image = r.has_pixel && r.verdict_reason.rfind("OUT_OF_VIEW", 0) != 0;
      s.u_px = r.has_pixel ? r.pixel.x() : std::nan("");
      s.v_px = r.has_pixel ? r.pixel.y() : std::nan("");
      s.verdict = fusion::SkyVerdictName(r.verdict);
      s.reason = fusion::SatReasonName(r.reason);
      s.detail = r.verdict_reason;
      s.used = r.used;
      s.cn0_dbhz = r.cn0_dbhz;
      if (r.has_residual) s.residual_m = r.pr_residual_m;
      out.satellites.satellites.push_back(std::move(s));
    }
    const auto& mask = est_->LastSkyMask();
    out.satellites.mask_valid = mask.valid;
    out.satellites.mask_reason = mask.valid ? "" : (mask.reason.empty() ? "no sky image yet" : mask.reason);
    for (const auto& c : snap.health) {
      api::HealthComponent h;
      h.name = c.name;
      h.level = static_cast<api::Level>(static_cast<int>(c.level));
      h.message = c.message;
      for (const auto& [k, v] : c.values) h.values[k] = v;
      out.components.push_back(std::move(h));
    }
    // Sky frame for /sky.png: rebuilt only when the mask or the image changed.
    if (last_sky_ && (!sky_ || sky_->image != last_sky_ || sky_mask_t_ != mask.t_ns)) {
      auto f = std::make_shared<SkyFrame>();
      f->image = last_sky_;
      f->mask_width = mask.width;
      f->mask_height = mask.height;
      f->mask = mask.data;
      f->mask_valid = mask.valid;
      f->mask_reason = mask.reason;
      sky_ = f;
      sky_mask_t_ = mask.t_ns;
    }
    out.sky = sky_;
    return out;
  }

 private:
  std::unique_ptr<fusion::Estimator> est_;
  std::shared_ptr<const skygvins_dds::SkyImage> last_sky_;
  std::shared_ptr<const SkyFrame> sky_;
  int64_t sky_mask_t_ = -1;
};

}  // namespace

std::unique_ptr<EstimatorPort> MakeEstimatorPort(const ServerConfig& config, std::string* error) {
  fusion::EstimatorOptions opt;
  if (!config.estimator.rig_file.empty() && !ApplyRigFile(config.estimator.rig_file, &opt, error)) return nullptr;
  // The worker already delivers in timestamp order through its own reorder buffer
  // (ingest.reorder_window_s); a second window inside the estimator would only add latency.
  opt.reorder_window_ns = 0;
  if (!fusion::ParseMode(config.estimator.mode, &opt, error)) {
    *error = "estimator.mode: " + *error;
    return nullptr;
  }
  auto est = fusion::Estimator::Create(opt, error);
  if (!est) return nullptr;
  return std::make_unique<FusionPort>(std::move(est));
}

}  // namespace skygvins::server
