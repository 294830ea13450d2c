// GNSS simulation: nominal constellations, the pseudorange model, and RTKLIB (rnx2rtkp) on the
// simulated RINEX: open sky within a few metres, deep canyon much worse, and back near open sky
// once the satellites labelled NLOS in gnss_truth.csv are removed from the observation file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "estimator/common/constants.h"
#include "estimator/common/geodesy.h"
#include "estimator/gnss/rinex_nav.h"
#include "estimator/gnss/rinex_obs.h"
#include "estimator/gnss/rinex_writer.h"
#include "estimator/gnss/satellite_state.h"
#include "tools/dataset/dataset.h"
#include "tools/sim/constellation.h"
#include "tools/sim/simulator.h"

namespace skygvins::sim {
namespace {

namespace fs = std::filesystem;
using gnss::GnssTime;

const GnssTime kStart = GnssTime::FromGpstNs((2317LL * 604800 + 93600) * kNsPerSec);

TEST(Constellation, NominalOrbitsHaveThePublishedShapes) {
  gnss::EphemerisStore store;
  BuildNominalEphemerides(kStart, kStart + 3600.0, 1, &store);
  std::map<GnssSystem, int> count;
  for (const auto& k : store.AllKepler()) {
    if (k.toe != GnssTime::FromGpstNs(kStart.gpst_ns())) continue;
    ++count[k.sat.system];
    const gnss::SatState s = gnss::KeplerSatState(k, kStart);
    const double r = s.p_ecef.norm();
    if (k.sat.system == GnssSystem::kGps) {
      EXPECT_NEAR(r, 26559.7e3, 300e3) << k.sat.ToString();
    }
    if (k.sat.system == GnssSystem::kGalileo) {
      EXPECT_NEAR(r, 29600e3, 300e3) << k.sat.ToString();
    }
    if (k.sat.system == GnssSystem::kBeidou) {
      if (IsBeidouGeo(k.sat)) {
        // Geostationary: on the equator at its slot longitude, and still there an hour later.
        const Lla lla = EcefToLla(s.p_ecef);
        const gnss::SatState s1 = gnss::KeplerSatState(k, kStart + 3600.0);
        EXPECT_NEAR(lla.lat_rad * kRadToDeg, 0.0, 0.05) << k.sat.ToString();
        EXPECT_LT((s1.p_ecef - s.p_ecef).norm(), 500.0) << k.sat.ToString();
        EXPECT_NEAR(r, 42164e3, 20e3);
      } else if (k.sat.prn >= 6 && k.sat.prn <= 8) {
        EXPECT_NEAR(r, 42164e3, 200e3) << k.sat.ToString();
        EXPECT_NEAR(k.i0 * kRadToDeg, 55.0, 1e-9);
      } else {
        EXPECT_NEAR(r, 27906e3, 300e3) << k.sat.ToString();
      }
    }
  }
  EXPECT_EQ(count[GnssSystem::kGps], 30);
  EXPECT_EQ(count[GnssSystem::kBeidou], 24 + 3 + 5);
  EXPECT_GT(count[GnssSystem::kGalileo], 0);
  // GEO longitudes of the BDS-2 slots.
  const double lon[5] = {140.0, 80.0, 110.5, 160.0, 58.75};
  for (int prn = 1; prn <= 5; ++prn) {
    gnss::EphStatus es;
    const auto* k = store.SelectKepler({GnssSystem::kBeidou, prn}, kStart, &es);
    ASSERT_TRUE(k);
    const Lla lla = EcefToLla(gnss::KeplerSatState(*k, kStart).p_ecef);
    EXPECT_NEAR(lla.lon_rad * kRadToDeg, lon[prn - 1], 0.01) << prn;
  }
  // Consecutive records describe the same orbit: switching records moves a satellite by < 1 m.
  for (const SatId sat : {SatId{GnssSystem::kGps, 3}, SatId{GnssSystem::kBeidou, 20}, SatId{GnssSystem::kGalileo, 9}}) {
    const auto& v = store.Kepler(sat);
    ASSERT_GE(v.size(), 3u);
    const GnssTime mid = v[1].toe + 0.5 * (v[2].toe - v[1].toe);
    EXPECT_LT((gnss::KeplerSatState(v[1], mid).p_ecef - gnss::KeplerSatState(v[2], mid).p_ecef).norm(), 1.0);
    EXPECT_NEAR(gnss::KeplerSatState(v[1], mid).clock_bias_s, gnss::KeplerSatState(v[2], mid).clock_bias_s, 1e-11);
  }
  // GLONASS: 24 slots at 64.8 deg and ~25 500 km; record times on 15 min of UTC (RTKLIB rounds there).
  for (int slot = 1; slot <= 24; ++slot) {
    const auto& v = store.Glonass(slot);
    ASSERT_GE(v.size(), 4u) << slot;
    const double r = v[0].p_pz90.norm();
    EXPECT_NEAR(r, 25508e3, 400e3);
    const Eigen::Vector3d h = v[0].p_pz90.cross(v[0].v_pz90 + Eigen::Vector3d(0, 0, kOmegaEarth).cross(v[0].p_pz90));
    EXPECT_NEAR(std::acos(h.normalized().z()) * kRadToDeg, 64.8, 0.5) << slot;
    const double utc_s = v[1].toe.GpstSeconds() - gnss::LeapSecondsAtGpst(v[1].toe);
    EXPECT_NEAR(std::fmod(utc_s, 900.0), 0.0, 1e-6) << slot;
    const GnssTime mid = v[1].toe + 900.0;
    EXPECT_LT((gnss::GlonassSatState(v[1], mid).p_ecef - gnss::GlonassSatState(v[2], mid).p_ecef).norm(), 0.5);
  }
}

// Noiseless run: every received pseudorange equals the truth model exactly.
TEST(GnssSim, PseudorangesFollowTheModelAndTruth) {
  const std::string dir = std::string(SKYGVINS_BINARY_DIR) + "/tests/tools/gnss_model";
  SimOptions o;
  o.scenario = "street02";
  o.seed = 3;
  o.duration_s = 40;
  o.noiseless = true;
  o.write_sky = false;
  o.out_dir = dir;
  std::string err;
  ASSERT_TRUE(RunSimulation(o, &err)) << err;
  gnss::EphemerisStore nav;
  gnss::ReadError re;
  std::ifstream fn(dir + "/gnss/nav.rnx"), fo(dir + "/gnss/obs.rnx");
  ASSERT_TRUE(gnss::ReadRinexNav(fn, "nav.rnx", &nav, &re)) << re.ToString();
  gnss::RinexObsHeader h;
  std::vector<gnss::ObsEpoch> epochs;
  ASSERT_TRUE(gnss::ReadRinexObs(fo, "obs.rnx", &h, &epochs, &re)) << re.ToString();
  std::vector<dataset::GnssTruthRow> truth;
  std::vector<dataset::GnssClockTruthRow> clock;
  ASSERT_TRUE(dataset::ReadGnssTruthCsv(dir + "/gnss_truth.csv", &truth, &err)) << err;
  ASSERT_TRUE(dataset::ReadGnssClockTruthCsv(dir + "/gnss_clock_truth.csv", &clock, &err)) << err;
  ASSERT_EQ(epochs.size(), 401u);
  std::map<std::pair<TimeNs, SatId>, const dataset::GnssTruthRow*> tmap;
  for (const auto& r : truth) tmap[{r.t_ns, r.sat}] = &r;
  std::map<TimeNs, const dataset::GnssClockTruthRow*> cmap;
  for (const auto& c : clock) cmap[c.t_ns] = &c;
  int n_los = 0, n_nlos = 0;
  double max_res = 0;
  for (const auto& e : epochs) {
    const auto* c = cmap.at(e.time.gpst_ns());
    for (const auto& s : e.sats) {
      const auto* t = tmap.at({e.time.gpst_ns(), s.sat});
      ASSERT_NE(t->label, dataset::SignalLabel::kBlocked);
      const auto& sig = s.signals.at(0);
      // Satellite clock at transmission (as a receiver computes it from the nav file).
      const double tau = t->range_m / kSpeedOfLight;
      gnss::SatState ss;
      ASSERT_EQ(gnss::ComputeSatState(nav, s.sat, e.time - c->bias_m[0] / kSpeedOfLight - tau, &ss), gnss::EphStatus::kOk);
      double gd = 0;
      if (s.sat.system != GnssSystem::kGlonass) {
        gnss::EphStatus es;
        gd = gnss::GroupDelaySeconds(*nav.SelectKepler(s.sat, e.time, &es), sig.band);
      }
      const int si = s.sat.system == GnssSystem::kGps ? 0 : s.sat.system == GnssSystem::kGlonass ? 1
                     : s.sat.system == GnssSystem::kGalileo ? 2 : 3;
      const double model = t->range_m + c->bias_m[si] - kSpeedOfLight * (ss.clock_bias_s - gd) + t->iono_m + t->tropo_m +
                           t->extra_delay_m;
      max_res = std::max(max_res, std::abs(sig.pseudorange_m - model));
      (t->label == dataset::SignalLabel::kNlos ? n_nlos : n_los)++;
      if (t->label == dataset::SignalLabel::kNlos) {
        EXPECT_GT(t->extra_delay_m, 0.0);
      }
      EXPECT_GT(t->el_deg, 0.0);
    }
  }
  EXPECT_GT(n_los, 3000);
  EXPECT_GT(n_nlos, 100);  // a deep canyon: reflections are common
  EXPECT_LT(max_res, 0.01);  // 3-decimal RINEX rounding + truth rounding

  // LOS Doppler is the rate of the true geometric range: the range-rate it implies (minus the
  // receiver and satellite clock drifts), integrated by Simpson's rule over 2 s, must give the
  // change of the light-time range of gnss_truth.csv. (A Sagnac-rate term added on top of the
  // rotated geometry counted the Earth rotation twice: 1-4 mm/s.)
  std::map<SatId, std::vector<std::pair<const gnss::ObsEpoch*, const gnss::SatObs*>>> by_sat;
  for (const auto& e : epochs)
    for (const auto& s : e.sats) by_sat[s.sat].push_back({&e, &s});
  const int kSteps = 20;  // 20 epochs of 0.1 s (even, for Simpson)
  int n_windows = 0;
  double max_rate_err = 0;
  for (const auto& [sat, obs] : by_sat) {
    for (size_t i0 = 0; i0 + kSteps < obs.size(); i0 += kSteps) {
      bool ok = true;
      std::vector<double> rate(kSteps + 1);
      for (int k = 0; k <= kSteps && ok; ++k) {
        const gnss::ObsEpoch& e = *obs[i0 + k].first;
        const gnss::SatObs& so = *obs[i0 + k].second;
        const auto* t = tmap.at({e.time.gpst_ns(), sat});
        ok = t->label == dataset::SignalLabel::kLos &&
             e.time.gpst_ns() - obs[i0].first->time.gpst_ns() == k * 100'000'000LL;
        if (!ok) break;
        const auto& sig = so.signals.at(0);
        const double lambda = kSpeedOfLight / gnss::CarrierFrequencyHz(sat.system, sig.band, so.glo_freq_channel);
        const auto* c = cmap.at(e.time.gpst_ns());
        gnss::SatState ss;
        ok = gnss::ComputeSatState(nav, sat, e.time - c->bias_m[0] / kSpeedOfLight - t->range_m / kSpeedOfLight, &ss) ==
             gnss::EphStatus::kOk;
        rate[k] = -lambda * sig.doppler_hz - c->drift_mps + kSpeedOfLight * ss.clock_drift;
      }
      if (!ok) continue;
      double integral = rate[0] + rate[kSteps];
      for (int k = 1; k < kSteps; ++k) integral += (k % 2 ? 4.0 : 2.0) * rate[k];
      integral *= 0.1 / 3.0;
      const double d_range = tmap.at({obs[i0 + kSteps].first->time.gpst_ns(), sat})->range_m -
                             tmap.at({obs[i0].first->time.gpst_ns(), sat})->range_m;
      max_rate_err = std::max(max_rate_err, std::abs(integral - d_range) / (kSteps * 0.1));
      ++n_windows;
    }
  }
  EXPECT_GT(n_windows, 100);
  // 1.5 mm/s measured: the first-order range rate (satellite velocity without the (1 - dtau/dt)
  // light-time factor, as the estimator models it) + RINEX rounding; the double count gave 3+ mm/s.
  EXPECT_LT(max_rate_err, 2.0e-3) << "m/s, mean over 2 s";
  fs::remove_all(dir);
}

// ---- RTKLIB on the simulated data (fixture datasets) ----

bool HaveRnx2rtkp() { return std::system("command -v rnx2rtkp >/dev/null 2>&1") == 0; }

// Horizontal errors (m) of rnx2rtkp single-point solutions against the ground-truth antenna.
std::vector<double> Rnx2rtkpErrors(const dataset::Dataset& d, const std::string& obs, const std::string& work) {
  const std::string conf = work + ".conf", pos = work + ".pos";
  {
    std::ofstream c(conf);
    // Single point, 10 deg mask, broadcast iono, Saastamoinen, GPS+GLONASS+Galileo+BeiDou (1+4+8+32).
    c << "pos1-posmode=single\npos1-elmask=10\npos1-ionoopt=brdc\npos1-tropopt=saas\npos1-navsys=45\n"
         "out-solformat=xyz\n";
  }
  EXPECT_EQ(std::system(("rnx2rtkp -k " + conf + " -o " + pos + " " + obs + " " + d.nav_path + " 2>/dev/null").c_str()), 0);
  const Lla anchor{d.info.anchor_lat_deg * kDegToRad, d.info.anchor_lon_deg * kDegToRad, d.info.anchor_height_m};
  const Eigen::Vector3d anchor_ecef = LlaToEcef(anchor);
  std::map<TimeNs, const dataset::StampedPose*> gt;
  for (const auto& p : d.groundtruth) gt[p.t_ns] = &p;
  std::vector<double> errs;
  std::ifstream f(pos);
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '%') continue;
    std::istringstream ss(line);
    std::string date, tod;
    double x, y, z;
    ss >> date >> tod >> x >> y >> z;
    gnss::Calendar cal;
    std::sscanf(date.c_str(), "%d/%d/%d", &cal.year, &cal.month, &cal.day);
    std::sscanf(tod.c_str(), "%d:%d:%lf", &cal.hour, &cal.minute, &cal.second);
    const TimeNs t = gnss::GnssTime::FromCalendar(gnss::TimeSystem::kGpst, cal).gpst_ns();
    const TimeNs t_r = (t + 500'000) / 1'000'000 * 1'000'000;  // .pos has ms resolution
    auto it = gt.find(t_r);
    if (it == gt.end()) continue;
    const Eigen::Vector3d ant = it->second->p + it->second->q * d.info.gnss.p_b_ant;
    const Eigen::Vector3d e = EcefToEnu(Eigen::Vector3d(x, y, z), anchor_ecef) - ant;
    errs.push_back(e.head<2>().norm());
  }
  return errs;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 1e9;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Rewrites the observation file without the satellites gnss_truth.csv labels NLOS at each epoch.
void WriteWithoutNlos(const dataset::Dataset& d, const std::string& out) {
  std::set<std::pair<TimeNs, SatId>> nlos;
  for (const auto& r : d.gnss_truth)
    if (r.label == dataset::SignalLabel::kNlos) nlos.insert({r.t_ns, r.sat});
  std::ifstream in(d.obs_path);
  gnss::RinexObsHeader h;
  std::vector<gnss::ObsEpoch> epochs;
  gnss::ReadError re;
  ASSERT_TRUE(gnss::ReadRinexObs(in, d.obs_path, &h, &epochs, &re)) << re.ToString();
  std::ofstream o(out);
  gnss::WriteRinexObsHeader(o, h);
  for (auto& e : epochs) {
    std::erase_if(e.sats, [&](const gnss::SatObs& s) { return nlos.count({e.time.gpst_ns(), s.sat}) > 0; });
    gnss::WriteRinexObsEpoch(o, h, e);
  }
}

TEST(GnssSimRtklib, OpenSkyAccurateCanyonWorseNlosExclusionRecovers) {
  if (!HaveRnx2rtkp()) GTEST_SKIP() << "rnx2rtkp (RTKLIB) not installed";
  const std::string base = std::string(SKYGVINS_BINARY_DIR) + "/testdata/";
  dataset::Dataset open, canyon;
  std::string err;
  ASSERT_TRUE(dataset::LoadDataset(base + "street03", &open, &err)) << err;
  ASSERT_TRUE(dataset::LoadDataset(base + "street02", &canyon, &err)) << err;
  const std::string work = std::string(SKYGVINS_BINARY_DIR) + "/tests/tools/rtklib_";
  const auto e_open = Rnx2rtkpErrors(open, open.obs_path, work + "street03");
  const auto e_canyon = Rnx2rtkpErrors(canyon, canyon.obs_path, work + "street02");
  WriteWithoutNlos(canyon, work + "street02_los.rnx");
  const auto e_los = Rnx2rtkpErrors(canyon, work + "street02_los.rnx", work + "street02_los");
  const double m_open = Median(e_open), m_canyon = Median(e_canyon), m_los = Median(e_los);
  std::printf("rnx2rtkp horizontal error, median [m] (solutions): street03 %.2f (%zu), street02 %.2f (%zu), "
              "street02 without NLOS %.2f (%zu)\n",
              m_open, e_open.size(), m_canyon, e_canyon.size(), m_los, e_los.size());
  ASSERT_GT(e_open.size(), 500u);  // 601 epochs at 10 Hz
  EXPECT_LT(m_open, 2.0);          // open sky: within a few metres (typically < 1 m here)
  EXPECT_GT(m_canyon, 3.0 * m_open);
  EXPECT_GT(m_canyon, 2.0);
  ASSERT_GT(e_los.size(), 100u);
  EXPECT_LT(m_los, 0.4 * m_canyon);  // the NLOS model is what hurts
  EXPECT_LT(m_los, m_open + 1.0);    // back near the open-sky figure
}

TEST(GnssSimRtklib, RealNavOrbitsShiftedInTime) {
  const std::string nav = std::string(SKYGVINS_SHARED_DATA_DIR) + "/gnss_rinex/ESBC00DNK_R_20201770000_01D_MN.rnx";
  if (!fs::exists(nav)) GTEST_SKIP() << "shared data missing: " << nav;
  if (!HaveRnx2rtkp()) GTEST_SKIP() << "rnx2rtkp (RTKLIB) not installed";
  const std::string dir = std::string(SKYGVINS_BINARY_DIR) + "/tests/tools/gnss_realnav";
  SimOptions o;
  o.scenario = "street03";
  o.seed = 4;
  o.duration_s = 20;
  o.write_sky = false;
  o.nav_file = nav;
  o.out_dir = dir;
  std::string err;
  ASSERT_TRUE(RunSimulation(o, &err)) << err;
  dataset::Dataset d;
  ASSERT_TRUE(dataset::LoadDataset(dir, &d, &err)) << err;
  // Shifted by whole weeks: same time of week as the file (2020-06-25 = Thursday), 1 h into it.
  const gnss::WeekTow wt = GnssTime::FromGpstNs(d.info.t_start_ns).ToWeekTow();
  EXPECT_GE(wt.tow_s, 3 * 86400.0);  // within the file's day (Wed 23:00 .. Thu) of the week
  EXPECT_LE(wt.tow_s, 5 * 86400.0);
  EXPECT_NEAR(wt.week, 2317, 1);     // moved next to the default simulated date (2024-06-03)
  EXPECT_EQ(d.info.gnss.orbit_source, "ESBC00DNK_R_20201770000_01D_MN.rnx");
  const auto e = Rnx2rtkpErrors(d, d.obs_path, dir + "/rtk");
  EXPECT_GT(e.size(), 150u);
  EXPECT_LT(Median(e), 2.0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace skygvins::sim
