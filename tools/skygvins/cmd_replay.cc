// skygvins replay --dataset DIR --robot-id ID [--robot-id ID2 ...] [--rate X] [--loop] [options]
// Publishes a dataset folder over Fast DDS with its original timing (or scaled by --rate), as one
// robot of a fleet (or as several robots with the same data: one process, one decode of every sky
// image, own writers and sequence numbers per robot; a cheap load generator for fleet benches): IMU, feature-track frames, sky images and GNSS epochs on the best-effort
// streams, broadcast ephemerides once on the reliable, transient-local topics, and the dataset's
// ground truth (groundtruth.tum, decimated to 10 Hz, in ECEF) on its own topic for display only.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <cmath>
#include <fstream>
#include <future>
#include <iostream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

#include "estimator/common/geodesy.h"
#include "estimator/gnss/gnss_time.h"
#include "estimator/gnss/rinex_nav.h"
#include "estimator/gnss/rinex_obs.h"
#include "proto/dds_bus.h"
#include "proto/ubx_signals.h"
#include "tools/dataset/dataset.h"
#include "tools/skygvins/command.h"

namespace skygvins {
namespace {

namespace fdds = eprosima::fastdds::dds;

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

int Usage() {
  std::cerr << "usage: skygvins replay --dataset DIR --robot-id ID [--robot-id ID2 ...] [--rate X] [--loop]\n"
               "         [--domain N] [--transport shm|udp|shm+udp] [--interface ADDR]...\n"
               "         [--wait-subscriber S] [--duration S] [--no-sky] [--no-gnss] [--no-truth] [--quiet]\n"
               "  --rate X             playback speed (1 = original timing; 0 = as fast as possible)\n"
               "  --loop               restart at the end, timestamps continuing\n"
               "  --wait-subscriber S  wait up to S seconds for a subscriber before publishing (default 10)\n"
               "  --duration S         stop after S seconds of dataset time\n"
               "  --no-truth           do not publish groundtruth.tum (published at 10 Hz when present)\n"
               "  DDS: loopback/shared memory only by default (domain 0, shm+udp on 127.0.0.1)\n";
  return 2;
}

enum class Kind { kImu, kFeatures, kSky, kGnss, kTruth };
struct Event {
  int64_t t_ns;
  Kind kind;
  size_t index;
};

void FillHeader(skygvins_dds::StampHeader& h, const std::string& robot, const char* sensor, int64_t t, uint32_t seq) {
  h.robot_id(robot);
  h.sensor_id(sensor);
  h.stamp_ns(t);
  h.seq(seq);
  h.publish_ns(dds::WallClockNs());
}

gnss::TimeSystem EphSystem(GnssSystem s) {
  return s == GnssSystem::kGalileo ? gnss::TimeSystem::kGst : s == GnssSystem::kBeidou ? gnss::TimeSystem::kBdt : gnss::TimeSystem::kGpst;
}

skygvins_dds::KeplerEphemeris ToDds(const gnss::KeplerEphemeris& k, const std::string& robot, uint32_t seq) {
  skygvins_dds::KeplerEphemeris m;
  FillHeader(m.header(), robot, "gnss0", k.toe.gpst_ns(), seq);
  const auto sys = EphSystem(k.sat.system);
  const auto toe = k.toe.ToWeekTow(sys);
  m.gnss_id(dds::GnssIdFromSystem(k.sat.system));
  m.sv_id(static_cast<uint8_t>(k.sat.prn));
  m.week(static_cast<uint16_t>(toe.week));
  m.toe_s(toe.tow_s);
  m.toc_s(k.toc.ToWeekTow(sys).tow_s);
  m.sqrt_a(k.sqrt_a);
  m.ecc(k.e);
  m.i0_rad(k.i0);
  m.omega0_rad(k.omega0);
  m.omega_rad(k.omega);
  m.m0_rad(k.m0);
  m.delta_n_radps(k.delta_n);
  m.idot_radps(k.idot);
  m.omega_dot_radps(k.omega_dot);
  m.cuc_rad(k.cuc);
  m.cus_rad(k.cus);
  m.crc_m(k.crc);
  m.crs_m(k.crs);
  m.cic_rad(k.cic);
  m.cis_rad(k.cis);
  m.af0_s(k.af0);
  m.af1_sps(k.af1);
  m.af2_sps2(k.af2);
  m.tgd1_s(k.tgd[0]);
  m.tgd2_s(k.tgd[1]);
  m.iode(static_cast<uint16_t>(k.iode));
  m.iodc(static_cast<uint16_t>(k.iodc));
  m.ura_m(static_cast<float>(k.sv_accuracy_m));
  m.sv_health(static_cast<uint16_t>(k.health));
  return m;
}

skygvins_dds::GlonassEphemeris ToDds(const gnss::GlonassEphemeris& g, const std::string& robot, uint32_t seq) {
  skygvins_dds::GlonassEphemeris m;
  FillHeader(m.header(), robot, "gnss0", g.toe.gpst_ns(), seq);
  const auto toe = g.toe.ToWeekTow(gnss::TimeSystem::kGpst);
  m.sv_id(static_cast<uint8_t>(g.sat.prn));
  m.freq_num(static_cast<int16_t>(g.freq_channel));
  m.week(static_cast<uint16_t>(toe.week));
  m.toe_s(toe.tow_s);
  m.tk_s(g.frame_time_sow);
  for (int i = 0; i < 3; ++i) {
    m.pos_m()[i] = g.p_pz90[i];
    m.vel_mps()[i] = g.v_pz90[i];
    m.acc_mps2()[i] = g.a_pz90[i];
  }
  m.tau_n_s(g.tau_n);
  m.gamma_n(g.gamma_n);
  m.sv_health(static_cast<uint16_t>(g.health));
  m.age_days(static_cast<uint16_t>(g.age_days));
  return m;
}

float F(double v) { return std::isfinite(v) ? static_cast<float>(v) : 0.0f; }

// One RINEX epoch as the F9P would report it. Signals without a u-blox signal id are skipped.
skygvins_dds::GnssObsEpoch ToDds(const gnss::ObsEpoch& e, const gnss::EphemerisStore& nav, const std::string& robot,
                                 int64_t shift_ns, uint32_t seq, int64_t* skipped) {
  skygvins_dds::GnssObsEpoch m;
  const gnss::GnssTime t = gnss::GnssTime::FromGpstNs(e.time.gpst_ns() + shift_ns);
  FillHeader(m.header(), robot, "gnss0", t.gpst_ns(), seq);
  const auto wt = t.ToWeekTow(gnss::TimeSystem::kGpst);
  m.rcv_tow_s(wt.tow_s);
  m.week(static_cast<uint16_t>(wt.week));
  m.leap_s(static_cast<int16_t>(gnss::LeapSecondsAtGpst(t)));
  m.rec_stat(e.flag == 1 ? 3 : 1);  // leap seconds known; clkReset after a power failure
  for (const auto& s : e.sats) {
    const uint8_t gid = dds::GnssIdFromSystem(s.sat.system);
    for (const auto& o : s.signals) {
      auto sig = dds::RinexToSigId(gid, o.band, o.attr, IsBeidouGeo(s.sat));
      if (!sig || m.signals().size() >= 256) {
        ++*skipped;
        continue;
      }
      skygvins_dds::GnssSignalObs g;
      g.gnss_id(gid);
      g.sv_id(static_cast<uint8_t>(s.sat.prn));
      g.sig_id(*sig);
      int k = s.glo_freq_channel;
      if (s.sat.system == GnssSystem::kGlonass && k == gnss::kNoFreqChannel) k = nav.GlonassFreqChannel(s.sat.prn);
      g.freq_id(s.sat.system == GnssSystem::kGlonass && k != gnss::kNoFreqChannel ? static_cast<uint8_t>(k + 7) : 0);
      uint8_t trk = o.flags;
      if (std::isfinite(o.pseudorange_m)) trk |= skygvins_dds::TRK_PR_VALID; else trk &= ~skygvins_dds::TRK_PR_VALID;
      if (std::isfinite(o.carrier_cycles)) trk |= skygvins_dds::TRK_CP_VALID; else trk &= ~skygvins_dds::TRK_CP_VALID;
      g.trk_stat(trk);
      g.pseudorange_m(std::isfinite(o.pseudorange_m) ? o.pseudorange_m : 0.0);
      g.carrier_phase_cyc(std::isfinite(o.carrier_cycles) ? o.carrier_cycles : 0.0);
      g.doppler_hz(F(o.doppler_hz));
      g.cn0_dbhz(F(o.cn0_dbhz));
      g.pseudorange_std_m(F(o.pseudorange_std_m));
      g.carrier_phase_std_cyc(F(o.carrier_std_cycles));
      g.doppler_std_hz(F(o.doppler_std_hz));
      // RAWX locktime is a u2 in ms, saturating at 64500 (F9P interface description).
      g.lock_time_ms(std::isfinite(o.lock_time_s) ? static_cast<uint16_t>(std::clamp(o.lock_time_s * 1000.0, 0.0, 64500.0)) : 0);
      m.signals().push_back(g);
    }
  }
  return m;
}

// Decodes the next sky images in the background (bounded: kAhead images in memory).
class SkyPrefetch {
 public:
  explicit SkyPrefetch(const std::vector<dataset::StampedFile>& files) : files_(files) {}
  ~SkyPrefetch() {
    if (next_.valid()) next_.wait();
  }
  bool Take(size_t index, cv::Mat* img, std::string* error) {
    if (next_.valid() && next_index_ == index) {
      auto r = next_.get();
      *img = r.first;
      *error = r.second;
    } else {
      if (!dataset::ReadPng(files_[index].path, true, img, error)) return false;
    }
    if (img->empty()) return false;
    if (index + 1 < files_.size()) {
      next_index_ = index + 1;
      const std::string path = files_[index + 1].path;
      next_ = std::async(std::launch::async, [path] {
        cv::Mat m;
        std::string e;
        dataset::ReadPng(path, true, &m, &e);
        return std::make_pair(m, e);
      });
    }
    return true;
  }

 private:
  const std::vector<dataset::StampedFile>& files_;
  size_t next_index_ = 0;
  std::future<std::pair<cv::Mat, std::string>> next_;
};

int RunReplay(int argc, char** argv) {
  std::string dir;
  std::vector<std::string> robot_ids;
  double rate = 1.0, wait_s = 10.0, duration_s = -1;
  bool loop = false, sky = true, gnss_on = true, truth_on = true, quiet = false;
  dds::BusOptions bus;
  bool interfaces_given = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto need = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(a + " needs a value");
      return argv[++i];
    };
    try {
      if (a == "--dataset") dir = need();
      else if (a == "--robot-id") robot_ids.push_back(need());
      else if (a == "--rate") rate = std::stod(need());
      else if (a == "--loop") loop = true;
      else if (a == "--domain") bus.domain_id = std::stoi(need());
      else if (a == "--transport") {
        auto t = dds::ParseTransport(need());
        if (!t) { std::cerr << "replay: --transport must be shm, udp or shm+udp\n"; return 2; }
        bus.transport = *t;
      } else if (a == "--interface") {
        if (!interfaces_given) bus.interfaces.clear();
        interfaces_given = true;
        bus.interfaces.push_back(need());
      } else if (a == "--wait-subscriber") wait_s = std::stod(need());
      else if (a == "--duration") duration_s = std::stod(need());
      else if (a == "--no-sky") sky = false;
      else if (a == "--no-gnss") gnss_on = false;
      else if (a == "--no-truth") truth_on = false;
      else if (a == "--quiet") quiet = true;
      else if (a == "-h" || a == "--help") return Usage();
      else { std::cerr << "replay: unknown argument " << a << "\n"; return Usage(); }
    } catch (const std::exception& e) {
      std::cerr << "replay: bad value for " << a << ": " << e.what() << "\n";
      return 2;
    }
  }
  if (dir.empty() || robot_ids.empty()) return Usage();
  if (!(rate >= 0) || rate > 1000) { std::cerr << "replay: --rate must be in 0..1000\n"; return 2; }
  for (const std::string& robot : robot_ids) {
    if (robot.empty() || robot.size() > 64 ||
        robot.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.-") != std::string::npos) {
      std::cerr << "replay: --robot-id must be 1..64 characters of [A-Za-z0-9_.-], got '" << robot << "'\n";
      return 2;
    }
    if (std::count(robot_ids.begin(), robot_ids.end(), robot) > 1) {
      std::cerr << "replay: --robot-id " << robot << " given twice\n";
      return 2;
    }
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);

  dataset::Dataset ds;
  std::string error;
  dataset::LoadOptions lo;
  lo.truth = false;
  if (!dataset::LoadDataset(dir, &ds, &error, lo)) { std::cerr << "replay: " << error << "\n"; return 1; }
  std::vector<gnss::ObsEpoch> epochs;
  gnss::EphemerisStore nav;
  if (gnss_on && !ds.obs_path.empty()) {
    gnss::ReadError err;
    std::ifstream fo(ds.obs_path);
    gnss::RinexObsHeader hdr;
    if (!fo || !gnss::ReadRinexObs(fo, ds.obs_path, &hdr, &epochs, &err)) {
      std::cerr << "replay: " << (fo ? err.ToString() : ds.obs_path + ": cannot open") << "\n";
      return 1;
    }
    std::ifstream fn(ds.nav_path);
    if (!fn || !gnss::ReadRinexNav(fn, ds.nav_path, &nav, &err)) {
      std::cerr << "replay: " << (fn ? err.ToString() : ds.nav_path + ": cannot open") << "\n";
      return 1;
    }
  }
  // Feature frames: tracks grouped by timestamp (rows are grouped by frame in the file).
  std::vector<std::pair<size_t, size_t>> frames;  // [begin, end) into ds.tracks
  for (size_t i = 0; i < ds.tracks.size();) {
    size_t j = i;
    while (j < ds.tracks.size() && ds.tracks[j].t_ns == ds.tracks[i].t_ns) ++j;
    frames.emplace_back(i, j);
    i = j;
  }
  // Ground truth (T_w_b in the ENU frame of the dataset anchor) as ECEF positions, one per 100 ms.
  std::vector<std::pair<int64_t, Eigen::Vector3d>> truth;
  const std::string truth_path = dir + "/" + dataset::kGroundTruthFile;
  if (truth_on && std::ifstream(truth_path).good()) {
    std::vector<dataset::StampedPose> poses;
    if (!dataset::ReadTum(truth_path, &poses, &error)) { std::cerr << "replay: " << error << "\n"; return 1; }
    constexpr double kDegToRad = M_PI / 180.0;
    const Eigen::Vector3d anchor = LlaToEcef(Lla{ds.info.anchor_lat_deg * kDegToRad, ds.info.anchor_lon_deg * kDegToRad, ds.info.anchor_height_m});
    constexpr int64_t kTruthPeriodNs = 100'000'000;
    for (const auto& p : poses) {
      if (!truth.empty() && p.t_ns < truth.back().first + kTruthPeriodNs) continue;
      truth.emplace_back(p.t_ns, EnuToEcef(p.p, anchor));
    }
  }
  std::vector<Event> timeline;
  for (size_t i = 0; i < ds.imu.size(); ++i) timeline.push_back({ds.imu[i].t_ns, Kind::kImu, i});
  for (size_t i = 0; i < frames.size(); ++i) timeline.push_back({ds.tracks[frames[i].first].t_ns, Kind::kFeatures, i});
  if (sky) for (size_t i = 0; i < ds.sky_images.size(); ++i) timeline.push_back({ds.sky_images[i].t_ns, Kind::kSky, i});
  for (size_t i = 0; i < epochs.size(); ++i) timeline.push_back({epochs[i].time.gpst_ns(), Kind::kGnss, i});
  for (size_t i = 0; i < truth.size(); ++i) timeline.push_back({truth[i].first, Kind::kTruth, i});
  std::stable_sort(timeline.begin(), timeline.end(), [](const Event& a, const Event& b) { return a.t_ns < b.t_ns; });
  if (timeline.empty()) { std::cerr << "replay: " << dir << ": nothing to publish\n"; return 1; }

  bus.participant_name = "skygvins-replay-" + robot_ids.front();
  // Each robot's images in flight need their own room in the segment (see BusOptions).
  bus.shm_segment_bytes = static_cast<uint32_t>(std::min<size_t>(robot_ids.size(), 16) * 32u * 1024 * 1024);
  auto b = dds::Bus::Create(bus, &error);
  if (!b) { std::cerr << "replay: " << error << "\n"; return 1; }
  // One writer per stream and robot (a shared writer's short image history would let one robot's
  // images overwrite another's before delivery), with the robot's own sequence numbers.
  struct RobotOut {
    std::string id;
    fdds::DataWriter *imu = nullptr, *feat = nullptr, *sky = nullptr, *obs = nullptr, *kep = nullptr, *glo = nullptr,
                     *iono = nullptr, *truth = nullptr;
    uint32_t seq_imu = 0, seq_feat = 0, seq_sky = 0, seq_obs = 0, seq_truth = 0;
  };
  std::vector<RobotOut> outs;
  for (const std::string& id : robot_ids) {
    RobotOut o;
    o.id = id;
    for (auto [w, stream] : {std::pair{&o.imu, dds::Stream::kImu}, std::pair{&o.feat, dds::Stream::kFeatures},
                        std::pair{&o.sky, dds::Stream::kSkyImage}, std::pair{&o.obs, dds::Stream::kGnssObs},
                        std::pair{&o.kep, dds::Stream::kKeplerEph}, std::pair{&o.glo, dds::Stream::kGlonassEph},
                        std::pair{&o.iono, dds::Stream::kIono}, std::pair{&o.truth, dds::Stream::kGroundTruth}}) {
      *w = b->MakeWriter(stream, &error);
      if (*w == nullptr) { std::cerr << "replay: " << error << "\n"; return 1; }
    }
    outs.push_back(o);
  }

  // Wait until every sensor stream this replay publishes has a subscriber (discovery is per
  // endpoint, and a server may read images on another participant than IMU), so that the first
  // samples of no stream are published into the void. Ephemerides are transient-local: a reader
  // that matches later still gets them.
  std::vector<std::pair<const char*, fdds::DataWriter*>> streams;
  for (const RobotOut& o : outs) {
    streams.emplace_back("imu", o.imu);
    streams.emplace_back("features", o.feat);
    if (sky && !ds.sky_images.empty()) streams.emplace_back("sky_image", o.sky);
    if (!epochs.empty()) streams.emplace_back("gnss_obs", o.obs);
    if (!truth.empty()) streams.emplace_back("groundtruth", o.truth);
  }
  const auto unmatched = [&] {
    std::string names;
    for (const auto& [name, w] : streams)
      if (dds::Bus::MatchedReaders(w) == 0 && names.find(name) == std::string::npos)
        names += (names.empty() ? "" : ", ") + std::string(name);
    return names;
  };
  const auto wait_until = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  while (!g_stop && !unmatched().empty() && std::chrono::steady_clock::now() < wait_until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (const std::string missing = unmatched(); !missing.empty() && !quiet)
    std::cerr << "replay: no subscriber for " << missing << " after " << wait_s << " s, publishing anyway\n";
  // The readers match this writer on their own discovery of it: a moment for that too.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));

  // Writes one message as every robot: robot id, the robot's sequence number and a fresh publish
  // time in the header (the payload is built, and a sky image decoded and copied, once).
  const auto write_all = [&](auto& m, fdds::DataWriter* RobotOut::*w, uint32_t* seq_shared, uint32_t RobotOut::*seq) {
    for (RobotOut& o : outs) {
      m.header().robot_id(o.id);
      m.header().seq(seq != nullptr ? (o.*seq)++ : *seq_shared);
      m.header().publish_ns(dds::WallClockNs());
      (o.*w)->write(&m);
    }
    if (seq_shared != nullptr) ++*seq_shared;
  };
  uint32_t seq_eph = 0;
  for (const auto& k : nav.AllKepler()) {
    auto m = ToDds(k, robot_ids.front(), 0);
    write_all(m, &RobotOut::kep, &seq_eph, nullptr);
  }
  for (const auto& g : nav.AllGlonass()) {
    auto m = ToDds(g, robot_ids.front(), 0);
    write_all(m, &RobotOut::glo, &seq_eph, nullptr);
  }
  uint32_t seq_iono = 0;
  for (const auto& [iono, gid] : {std::pair{nav.iono_gps, skygvins_dds::GNSS_ID_GPS}, std::pair{nav.iono_beidou, skygvins_dds::GNSS_ID_BEIDOU}}) {
    if (!iono.valid) continue;
    skygvins_dds::KlobucharIono m;
    FillHeader(m.header(), robot_ids.front(), "gnss0", timeline.front().t_ns, 0);
    m.gnss_id(gid);
    for (int i = 0; i < 4; ++i) {
      m.alpha()[i] = iono.alpha[i];
      m.beta()[i] = iono.beta[i];
    }
    write_all(m, &RobotOut::iono, &seq_iono, nullptr);
  }

  SkyPrefetch sky_cache(ds.sky_images);
  const dataset::CameraIntrinsics& fwd = ds.info.forward.intrinsics;
  std::map<int64_t, uint32_t> track_len;
  int64_t published = 0, skipped_signals = 0;
  const int64_t t0 = timeline.front().t_ns;
  const int64_t span = timeline.back().t_ns - t0 + 5'000'000;  // next loop starts 5 ms after the end
  const auto wall0 = std::chrono::steady_clock::now();
  const std::string& id0 = robot_ids.front();
  for (int64_t pass = 0; !g_stop; ++pass) {
    const int64_t shift = pass * span;
    for (const Event& ev : timeline) {
      if (g_stop) break;
      const int64_t rel = ev.t_ns + shift - t0;
      if (duration_s >= 0 && rel > static_cast<int64_t>(duration_s * 1e9)) { g_stop = true; break; }
      if (rate > 0) std::this_thread::sleep_until(wall0 + std::chrono::nanoseconds(static_cast<int64_t>(static_cast<double>(rel) / rate)));
      const int64_t t = ev.t_ns + shift;
      switch (ev.kind) {
        case Kind::kImu: {
          const auto& s = ds.imu[ev.index];
          skygvins_dds::ImuSample m;
          FillHeader(m.header(), id0, "imu0", t, 0);
          m.gyro_radps().x(s.gyro_rad_s.x());
          m.gyro_radps().y(s.gyro_rad_s.y());
          m.gyro_radps().z(s.gyro_rad_s.z());
          m.accel_mps2().x(s.accel_mps2.x());
          m.accel_mps2().y(s.accel_mps2.y());
          m.accel_mps2().z(s.accel_mps2.z());
          write_all(m, &RobotOut::imu, nullptr, &RobotOut::seq_imu);
          break;
        }
        case Kind::kFeatures: {
          skygvins_dds::FeatureFrame m;
          FillHeader(m.header(), id0, "cam0", t, 0);
          m.width(static_cast<uint32_t>(fwd.width));
          m.height(static_cast<uint32_t>(fwd.height));
          for (size_t i = frames[ev.index].first; i < frames[ev.index].second && m.tracks().size() < 2048; ++i) {
            const auto& o = ds.tracks[i];
            skygvins_dds::FeatureTrack tr;
            tr.feature_id(static_cast<uint64_t>(o.track_id));
            tr.u_px(static_cast<float>(o.u));
            tr.v_px(static_cast<float>(o.v));
            // The simulated forward camera is an undistorted pinhole: normalized = K^-1 pixel.
            tr.x_norm(fwd.fx > 0 ? static_cast<float>((o.u - fwd.cx) / fwd.fx) : 0.0f);
            tr.y_norm(fwd.fy > 0 ? static_cast<float>((o.v - fwd.cy) / fwd.fy) : 0.0f);
            tr.track_length(++track_len[o.track_id]);
            m.tracks().push_back(tr);
          }
          write_all(m, &RobotOut::feat, nullptr, &RobotOut::seq_feat);
          break;
        }
        case Kind::kSky: {
          // Decoded ahead of time on another thread so PNG decoding never delays the timeline.
          cv::Mat img;
          if (!sky_cache.Take(ev.index, &img, &error)) {
            std::cerr << "replay: " << error << "\n";
            return 1;
          }
          skygvins_dds::SkyImage m;
          FillHeader(m.header(), id0, "sky0", t, 0);
          m.width(static_cast<uint32_t>(img.cols));
          m.height(static_cast<uint32_t>(img.rows));
          m.step(static_cast<uint32_t>(img.cols * 3));
          m.encoding("bgr8");
          std::vector<uint8_t>& px = m.pixels();
          px.resize(static_cast<size_t>(img.cols) * 3 * img.rows);
          for (int r = 0; r < img.rows; ++r) std::memcpy(px.data() + static_cast<size_t>(r) * img.cols * 3, img.ptr(r), static_cast<size_t>(img.cols) * 3);
          write_all(m, &RobotOut::sky, nullptr, &RobotOut::seq_sky);
          break;
        }
        case Kind::kGnss: {
          auto m = ToDds(epochs[ev.index], nav, id0, shift, 0, &skipped_signals);
          write_all(m, &RobotOut::obs, nullptr, &RobotOut::seq_obs);
          break;
        }
        case Kind::kTruth: {
          skygvins_dds::GroundTruthPose m;
          FillHeader(m.header(), id0, "truth", t, 0);
          const Eigen::Vector3d& p = truth[ev.index].second;
          m.p_ecef_m().x(p.x());
          m.p_ecef_m().y(p.y());
          m.p_ecef_m().z(p.z());
          write_all(m, &RobotOut::truth, nullptr, &RobotOut::seq_truth);
          break;
        }
      }
      ++published;
    }
    if (!loop) break;
  }
  if (!quiet) {
    for (const RobotOut& o : outs) {
      std::cerr << "replay: " << o.id << ": published " << published << " samples";
      if (skipped_signals > 0) std::cerr << " (" << skipped_signals << " GNSS signals without a u-blox signal id skipped)";
      std::cerr << "\n";
    }
  }
  // Give best-effort and reliable writers a moment to flush before the participant goes away.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  return 0;
}

}  // namespace
}  // namespace skygvins

SKYGVINS_REGISTER_COMMAND(replay, "publish a dataset over DDS as one or several robots (original or scaled timing)", skygvins::RunReplay);
