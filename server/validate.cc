#include "server/validate.h"

#include <cmath>
#include <sstream>

namespace skygvins::server {

const char* RejectName(Reject r) {
  switch (r) {
    case Reject::kNone: return "NONE";
    case Reject::kNonFinite: return "NON_FINITE";
    case Reject::kBadTimestamp: return "BAD_TIMESTAMP";
    case Reject::kInvalidSize: return "INVALID_SIZE";
    case Reject::kInvalidValue: return "INVALID_VALUE";
    case Reject::kInvalidId: return "INVALID_ID";
    case Reject::kUnknownRobot: return "UNKNOWN_ROBOT";
    case Reject::kRobotLimit: return "ROBOT_LIMIT";
    case Reject::kQueueFull: return "QUEUE_FULL";
    case Reject::kLate: return "LATE";
    case Reject::kClockJump: return "CLOCK_JUMP";
    case Reject::kEstimator: return "ESTIMATOR";
  }
  return "?";
}

bool ValidRobotId(std::string_view id) {
  if (id.empty() || id.size() > 64) return false;
  for (char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

namespace {

// Physical bounds. IMU: 2000 deg/s gyro and 16 g accelerometer full scale (the largest ranges of
// common MEMS IMUs, e.g. Bosch BMI088 datasheet). GNSS: pseudoranges of MEO/GEO/IGSO satellites
// lie between ~19,000 and ~42,000 km; we accept 1e6..1e8 m. C/N0 0..70 dB-Hz (RAWX cno is u1, F9P
// reports <= ~55). Kepler sqrt(A) between 1000 and 10000 sqrt(m) (GPS ~5153, BeiDou GEO ~6493).
constexpr double kMaxGyroRadps = 34.91;
constexpr double kMaxAccelMps2 = 16.0 * 9.80665;
constexpr double kMinPseudorangeM = 1e6;
constexpr double kMaxPseudorangeM = 1e8;
constexpr double kMaxCn0 = 70.0;
constexpr uint32_t kMaxImageSide = 8192;

Verdict Fail(Reject r, const std::string& msg) { return Verdict{r, msg}; }

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

Verdict Header(const skygvins_dds::StampHeader& h, const char* stream) {
  const std::string p = std::string(stream) + ".header.";
  const std::string robot = h.robot_id().to_string(), sensor = h.sensor_id().to_string();
  if (!ValidRobotId(robot)) return Fail(Reject::kInvalidId, p + "robot_id: '" + robot + "' is not [A-Za-z0-9_.-]{1,64}");
  if (!ValidRobotId(sensor)) return Fail(Reject::kInvalidId, p + "sensor_id: '" + sensor + "' is not [A-Za-z0-9_.-]{1,64}");
  if (h.stamp_ns() <= 0) return Fail(Reject::kBadTimestamp, p + "stamp_ns = " + std::to_string(h.stamp_ns()) + ": must be > 0");
  if (h.stamp_ns() > kMaxStampNs) return Fail(Reject::kBadTimestamp, p + "stamp_ns = " + std::to_string(h.stamp_ns()) + ": beyond year 2100");
  return {};
}

#define SG_FINITE(expr, name)                                                                 \
  do {                                                                                        \
    if (!std::isfinite(static_cast<double>(expr))) return Fail(Reject::kNonFinite, std::string(name) + " = " + Num(expr)); \
  } while (0)

Verdict Vec(const skygvins_dds::Vec3& v, const std::string& name, double max_norm) {
  SG_FINITE(v.x(), name + ".x");
  SG_FINITE(v.y(), name + ".y");
  SG_FINITE(v.z(), name + ".z");
  const double n = std::sqrt(v.x() * v.x() + v.y() * v.y() + v.z() * v.z());
  if (n > max_norm) return Fail(Reject::kInvalidValue, name + ": norm " + Num(n) + " beyond sensor range " + Num(max_norm));
  return {};
}

template <class Img>
Verdict ImageCommon(const Img& s, const char* stream) {
  if (Verdict v = Header(s.header(), stream); !v.ok()) return v;
  const std::string p = std::string(stream) + ".";
  int channels = 0;
  const std::string enc = s.encoding().to_string();
  if (enc == "mono8") channels = 1;
  else if (enc == "rgb8" || enc == "bgr8") channels = 3;
  else return Fail(Reject::kInvalidValue, p + "encoding: '" + enc + "' (expected mono8, rgb8 or bgr8)");
  if (s.width() == 0 || s.height() == 0 || s.width() > kMaxImageSide || s.height() > kMaxImageSide) {
    return Fail(Reject::kInvalidSize, p + "width x height = " + std::to_string(s.width()) + " x " + std::to_string(s.height()));
  }
  if (s.step() < s.width() * static_cast<uint32_t>(channels)) {
    return Fail(Reject::kInvalidSize, p + "step = " + std::to_string(s.step()) + " < width * channels");
  }
  const uint64_t need = static_cast<uint64_t>(s.step()) * s.height();
  if (s.pixels().size() != need) {
    return Fail(Reject::kInvalidSize, p + "pixels: " + std::to_string(s.pixels().size()) + " bytes, expected step * height = " + std::to_string(need));
  }
  return {};
}

}  // namespace

Verdict Validate(const skygvins_dds::ImuSample& s) {
  if (Verdict v = Header(s.header(), "imu"); !v.ok()) return v;
  if (Verdict v = Vec(s.gyro_radps(), "imu.gyro_radps", kMaxGyroRadps); !v.ok()) return v;
  return Vec(s.accel_mps2(), "imu.accel_mps2", kMaxAccelMps2);
}

Verdict Validate(const skygvins_dds::CameraImage& s) { return ImageCommon(s, "image"); }

Verdict Validate(const skygvins_dds::SkyImage& s) {
  if (Verdict v = ImageCommon(s, "sky_image"); !v.ok()) return v;
  SG_FINITE(s.exposure_us(), "sky_image.exposure_us");
  if (s.exposure_us() < 0) return Fail(Reject::kInvalidValue, "sky_image.exposure_us = " + Num(s.exposure_us()) + ": negative");
  return {};
}

Verdict Validate(const skygvins_dds::FeatureFrame& s) {
  if (Verdict v = Header(s.header(), "features"); !v.ok()) return v;
  if (s.width() == 0 || s.height() == 0 || s.width() > kMaxImageSide || s.height() > kMaxImageSide) {
    return Fail(Reject::kInvalidSize, "features: width x height = " + std::to_string(s.width()) + " x " + std::to_string(s.height()));
  }
  for (size_t i = 0; i < s.tracks().size(); ++i) {
    const auto& t = s.tracks()[i];
    const std::string p = "features.tracks[" + std::to_string(i) + "].";
    SG_FINITE(t.u_px(), p + "u_px");
    SG_FINITE(t.v_px(), p + "v_px");
    SG_FINITE(t.x_norm(), p + "x_norm");
    SG_FINITE(t.y_norm(), p + "y_norm");
    SG_FINITE(t.vx_norm(), p + "vx_norm");
    SG_FINITE(t.vy_norm(), p + "vy_norm");
    // Tracks may sit slightly outside the image after undistortion; more than one image size is not an image point.
    const double w = s.width(), h = s.height();
    if (t.u_px() < -w || t.u_px() > 2 * w || t.v_px() < -h || t.v_px() > 2 * h) {
      return Fail(Reject::kInvalidValue, p + "u_px/v_px = (" + Num(t.u_px()) + ", " + Num(t.v_px()) + ") far outside the image");
    }
    if (t.track_length() == 0) return Fail(Reject::kInvalidValue, p + "track_length = 0");
  }
  return {};
}

Verdict Validate(const skygvins_dds::GnssObsEpoch& s) {
  if (Verdict v = Header(s.header(), "gnss_obs"); !v.ok()) return v;
  SG_FINITE(s.rcv_tow_s(), "gnss_obs.rcv_tow_s");
  if (s.rcv_tow_s() < 0 || s.rcv_tow_s() >= 604800.0) return Fail(Reject::kInvalidValue, "gnss_obs.rcv_tow_s = " + Num(s.rcv_tow_s()) + ": outside [0, 604800)");
  if (s.week() == 0) return Fail(Reject::kInvalidValue, "gnss_obs.week = 0");
  if (s.leap_s() < 0 || s.leap_s() > 100) return Fail(Reject::kInvalidValue, "gnss_obs.leap_s = " + std::to_string(s.leap_s()));
  for (size_t i = 0; i < s.signals().size(); ++i) {
    const auto& g = s.signals()[i];
    const std::string p = "gnss_obs.signals[" + std::to_string(i) + "].";
    const uint8_t id = g.gnss_id();
    if (id != skygvins_dds::GNSS_ID_GPS && id != skygvins_dds::GNSS_ID_SBAS && id != skygvins_dds::GNSS_ID_GALILEO &&
        id != skygvins_dds::GNSS_ID_BEIDOU && id != skygvins_dds::GNSS_ID_QZSS && id != skygvins_dds::GNSS_ID_GLONASS) {
      return Fail(Reject::kInvalidValue, p + "gnss_id = " + std::to_string(id) + ": not a u-blox gnssId");
    }
    if (g.sv_id() == 0 || g.sv_id() > 63 + 100 * (id == skygvins_dds::GNSS_ID_SBAS)) {
      return Fail(Reject::kInvalidValue, p + "sv_id = " + std::to_string(g.sv_id()) + ": out of range");
    }
    if (g.freq_id() > 13) return Fail(Reject::kInvalidValue, p + "freq_id = " + std::to_string(g.freq_id()) + ": > 13");
    SG_FINITE(g.pseudorange_m(), p + "pseudorange_m");
    SG_FINITE(g.carrier_phase_cyc(), p + "carrier_phase_cyc");
    SG_FINITE(g.doppler_hz(), p + "doppler_hz");
    SG_FINITE(g.cn0_dbhz(), p + "cn0_dbhz");
    SG_FINITE(g.pseudorange_std_m(), p + "pseudorange_std_m");
    SG_FINITE(g.carrier_phase_std_cyc(), p + "carrier_phase_std_cyc");
    SG_FINITE(g.doppler_std_hz(), p + "doppler_std_hz");
    if ((g.trk_stat() & skygvins_dds::TRK_PR_VALID) &&
        (g.pseudorange_m() < kMinPseudorangeM || g.pseudorange_m() > kMaxPseudorangeM)) {
      return Fail(Reject::kInvalidValue, p + "pseudorange_m = " + Num(g.pseudorange_m()) + ": not a satellite range");
    }
    if (g.cn0_dbhz() < 0 || g.cn0_dbhz() > kMaxCn0) return Fail(Reject::kInvalidValue, p + "cn0_dbhz = " + Num(g.cn0_dbhz()));
    if (g.pseudorange_std_m() < 0 || g.carrier_phase_std_cyc() < 0 || g.doppler_std_hz() < 0) {
      return Fail(Reject::kInvalidValue, p + "negative standard deviation");
    }
  }
  return {};
}

Verdict Validate(const skygvins_dds::KeplerEphemeris& s) {
  if (Verdict v = Header(s.header(), "eph_kepler"); !v.ok()) return v;
  const uint8_t id = s.gnss_id();
  if (id != skygvins_dds::GNSS_ID_GPS && id != skygvins_dds::GNSS_ID_GALILEO && id != skygvins_dds::GNSS_ID_BEIDOU &&
      id != skygvins_dds::GNSS_ID_QZSS) {
    return Fail(Reject::kInvalidValue, "eph_kepler.gnss_id = " + std::to_string(id) + ": not a Kepler-set system");
  }
  if (s.sv_id() == 0 || s.sv_id() > 63) return Fail(Reject::kInvalidValue, "eph_kepler.sv_id = " + std::to_string(s.sv_id()));
  const double vals[] = {s.toe_s(), s.toc_s(), s.sqrt_a(), s.ecc(), s.i0_rad(), s.omega0_rad(), s.omega_rad(), s.m0_rad(),
                         s.delta_n_radps(), s.idot_radps(), s.omega_dot_radps(), s.cuc_rad(), s.cus_rad(), s.crc_m(),
                         s.crs_m(), s.cic_rad(), s.cis_rad(), s.af0_s(), s.af1_sps(), s.af2_sps2(), s.tgd1_s(), s.tgd2_s(),
                         static_cast<double>(s.ura_m())};
  const char* names[] = {"toe_s", "toc_s", "sqrt_a", "ecc", "i0_rad", "omega0_rad", "omega_rad", "m0_rad",
                         "delta_n_radps", "idot_radps", "omega_dot_radps", "cuc_rad", "cus_rad", "crc_m",
                         "crs_m", "cic_rad", "cis_rad", "af0_s", "af1_sps", "af2_sps2", "tgd1_s", "tgd2_s", "ura_m"};
  for (size_t i = 0; i < sizeof(vals) / sizeof(vals[0]); ++i) SG_FINITE(vals[i], std::string("eph_kepler.") + names[i]);
  if (s.sqrt_a() < 1000 || s.sqrt_a() > 10000) return Fail(Reject::kInvalidValue, "eph_kepler.sqrt_a = " + Num(s.sqrt_a()));
  if (s.ecc() < 0 || s.ecc() >= 1) return Fail(Reject::kInvalidValue, "eph_kepler.ecc = " + Num(s.ecc()));
  if (s.toe_s() < 0 || s.toe_s() >= 604800 || s.toc_s() < 0 || s.toc_s() >= 604800) {
    return Fail(Reject::kInvalidValue, "eph_kepler.toe_s/toc_s outside [0, 604800)");
  }
  return {};
}

Verdict Validate(const skygvins_dds::GlonassEphemeris& s) {
  if (Verdict v = Header(s.header(), "eph_glonass"); !v.ok()) return v;
  if (s.sv_id() == 0 || s.sv_id() > 27) return Fail(Reject::kInvalidValue, "eph_glonass.sv_id = " + std::to_string(s.sv_id()));
  if (s.freq_num() < -7 || s.freq_num() > 6) return Fail(Reject::kInvalidValue, "eph_glonass.freq_num = " + std::to_string(s.freq_num()));
  SG_FINITE(s.toe_s(), "eph_glonass.toe_s");
  SG_FINITE(s.tk_s(), "eph_glonass.tk_s");
  SG_FINITE(s.tau_n_s(), "eph_glonass.tau_n_s");
  SG_FINITE(s.gamma_n(), "eph_glonass.gamma_n");
  for (int i = 0; i < 3; ++i) {
    SG_FINITE(s.pos_m()[i], "eph_glonass.pos_m[" + std::to_string(i) + "]");
    SG_FINITE(s.vel_mps()[i], "eph_glonass.vel_mps[" + std::to_string(i) + "]");
    SG_FINITE(s.acc_mps2()[i], "eph_glonass.acc_mps2[" + std::to_string(i) + "]");
  }
  const double r = std::sqrt(s.pos_m()[0] * s.pos_m()[0] + s.pos_m()[1] * s.pos_m()[1] + s.pos_m()[2] * s.pos_m()[2]);
  // GLONASS orbit radius ~25,510 km (ICD GLONASS 5.1 section 3.1).
  if (r < 2.0e7 || r > 3.0e7) return Fail(Reject::kInvalidValue, "eph_glonass.pos_m: radius " + Num(r) + " m is not a GLONASS orbit");
  if (s.toe_s() < 0 || s.toe_s() >= 604800) return Fail(Reject::kInvalidValue, "eph_glonass.toe_s = " + Num(s.toe_s()));
  return {};
}

Verdict Validate(const skygvins_dds::KlobucharIono& s) {
  if (Verdict v = Header(s.header(), "iono"); !v.ok()) return v;
  if (s.gnss_id() != skygvins_dds::GNSS_ID_GPS && s.gnss_id() != skygvins_dds::GNSS_ID_BEIDOU) {
    return Fail(Reject::kInvalidValue, "iono.gnss_id = " + std::to_string(s.gnss_id()) + ": Klobuchar sets come from GPS or BeiDou");
  }
  for (int i = 0; i < 4; ++i) {
    SG_FINITE(s.alpha()[i], "iono.alpha[" + std::to_string(i) + "]");
    SG_FINITE(s.beta()[i], "iono.beta[" + std::to_string(i) + "]");
  }
  return {};
}

Verdict Validate(const skygvins_dds::GroundTruthPose& s) {
  if (Verdict v = Header(s.header(), "groundtruth"); !v.ok()) return v;
  const auto& p = s.p_ecef_m();
  SG_FINITE(p.x(), "groundtruth.p_ecef_m.x");
  SG_FINITE(p.y(), "groundtruth.p_ecef_m.y");
  SG_FINITE(p.z(), "groundtruth.p_ecef_m.z");
  // A robot near the Earth's surface: WGS-84 semi-minor axis 6356.752 km, semi-major 6378.137 km
  // (NIMA TR8350.2); we accept 6300..6500 km from the geocentre (deep mines to high aircraft).
  const double n = std::sqrt(p.x() * p.x() + p.y() * p.y() + p.z() * p.z());
  if (n < 6.3e6 || n > 6.5e6) return Fail(Reject::kInvalidValue, "groundtruth.p_ecef_m: " + Num(n) + " m from the geocentre, not near the Earth's surface");
  return {};
}

}  // namespace skygvins::server
