#include "estimator/gnss/rinex_writer.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "estimator/gnss/rinex_nav.h"
#include "estimator/gnss/rinex_obs.h"
#include "test_data.h"

namespace skygvins::gnss {
namespace {

void ExpectSameValue(double a, double b, double tol) {
  if (std::isnan(a)) {
    EXPECT_TRUE(std::isnan(b));
  } else {
    EXPECT_NEAR(a, b, tol);
  }
}

TEST(RinexWriter, ObsRoundTripThroughReaderIsLossless) {
  const std::string path = testing::RinexDir() + "/" + testing::kEsbcObs;
  SKYGVINS_REQUIRE_FILE(path);
  std::ifstream f(path);
  RinexObsHeader h;
  std::vector<ObsEpoch> epochs;
  ReadError err;
  ASSERT_TRUE(ReadRinexObs(f, path, &h, &epochs, &err)) << err.ToString();
  epochs.resize(10);
  RinexObsHeader wh = h;
  wh.obs_types = ObsTypesFromEpochs(epochs);
  std::ostringstream out;
  WriteRinexObsHeader(out, wh);
  for (const ObsEpoch& e : epochs) WriteRinexObsEpoch(out, wh, e);
  std::istringstream in(out.str());
  RinexObsHeader h2;
  std::vector<ObsEpoch> back;
  ASSERT_TRUE(ReadRinexObs(in, "written.obs", &h2, &back, &err)) << err.ToString();
  EXPECT_EQ(h2.marker_name, h.marker_name);
  EXPECT_NEAR((h2.approx_p_ecef - h.approx_p_ecef).norm(), 0.0, 1e-4);
  EXPECT_EQ(h2.glonass_freq_channel, h.glonass_freq_channel);
  ASSERT_EQ(back.size(), epochs.size());
  size_t values = 0;
  for (size_t i = 0; i < epochs.size(); ++i) {
    EXPECT_EQ(back[i].time, epochs[i].time);
    ASSERT_EQ(back[i].sats.size(), epochs[i].sats.size());
    for (size_t j = 0; j < epochs[i].sats.size(); ++j) {
      const SatObs& a = epochs[i].sats[j];
      const SatObs& b = back[i].sats[j];
      EXPECT_EQ(a.sat, b.sat);
      ASSERT_EQ(a.signals.size(), b.signals.size()) << a.sat.ToString();
      for (const SignalObs& s : a.signals) {
        const SignalObs* t = b.Find(s.band, s.attr);
        ASSERT_NE(t, nullptr);
        ExpectSameValue(s.pseudorange_m, t->pseudorange_m, 5e-4);
        ExpectSameValue(s.carrier_cycles, t->carrier_cycles, 5e-4);
        ExpectSameValue(s.doppler_hz, t->doppler_hz, 5e-4);
        ExpectSameValue(s.cn0_dbhz, t->cn0_dbhz, 5e-4);
        EXPECT_EQ(s.lli, t->lli);
        ++values;
      }
    }
  }
  EXPECT_GT(values, 1000u);
}

TEST(RinexWriter, NavRoundTripKeepsEveryRecord) {
  const std::string path = testing::RinexDir() + "/" + testing::kEsbcNav;
  SKYGVINS_REQUIRE_FILE(path);
  std::ifstream f(path);
  EphemerisStore store;
  ReadError err;
  ASSERT_TRUE(ReadRinexNav(f, path, &store, &err)) << err.ToString();
  std::ostringstream out;
  WriteRinexNav(out, store);
  std::istringstream in(out.str());
  EphemerisStore back;
  ASSERT_TRUE(ReadRinexNav(in, "written.nav", &back, &err)) << err.ToString();
  EXPECT_EQ(back.NumKepler(), store.NumKepler());
  EXPECT_EQ(back.NumGlonass(), store.NumGlonass());
  EXPECT_EQ(back.leap_seconds, 18);
  EXPECT_EQ(back.iono_gps.alpha, store.iono_gps.alpha);
  const auto a = store.AllKepler(), b = back.AllKepler();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].sat, b[i].sat);
    EXPECT_EQ(a[i].toe, b[i].toe);
    EXPECT_EQ(a[i].toc, b[i].toc);
    EXPECT_NEAR(a[i].sqrt_a, b[i].sqrt_a, 1e-12 * a[i].sqrt_a);
    EXPECT_NEAR(a[i].m0, b[i].m0, 1e-12);
    EXPECT_NEAR(a[i].af0, b[i].af0, 1e-20);
    EXPECT_EQ(a[i].health, b[i].health);
    EXPECT_EQ(a[i].data_source, b[i].data_source);
    EXPECT_NEAR(a[i].tgd[0], b[i].tgd[0], 1e-21);
    EXPECT_NEAR(a[i].tgd[1], b[i].tgd[1], 1e-21);
  }
  const auto ga = store.AllGlonass(), gb = back.AllGlonass();
  ASSERT_EQ(ga.size(), gb.size());
  for (size_t i = 0; i < ga.size(); ++i) {
    EXPECT_EQ(ga[i].toe, gb[i].toe);
    EXPECT_NEAR((ga[i].p_pz90 - gb[i].p_pz90).norm(), 0.0, 1e-4);
    EXPECT_EQ(ga[i].freq_channel, gb[i].freq_channel);
    EXPECT_NEAR(ga[i].tau_n, gb[i].tau_n, 1e-20);
  }
}

// RTKLIB reads what we write: rnx2rtkp on our re-written GEONET files gives the same solution as
// on the originals (same models; 1 mm tolerance covers the 3-decimal observation rounding).
std::vector<std::string> PosLines(const std::string& file) {
  std::ifstream f(file);
  std::vector<std::string> v;
  std::string l;
  while (std::getline(f, l))
    if (!l.empty() && l[0] != '%') v.push_back(l);
  return v;
}

TEST(RinexWriter, Rnx2rtkpReadsWrittenFiles) {
  const std::string obs = testing::RinexDir() + "/07590920.05o";
  const std::string nav = testing::RinexDir() + "/07590920.05n";
  SKYGVINS_REQUIRE_FILE(obs);
  if (std::system("command -v rnx2rtkp >/dev/null 2>&1") != 0) GTEST_SKIP() << "rnx2rtkp not installed";
  const std::filesystem::path dir = std::filesystem::path(SKYGVINS_BINARY_DIR) / "gnss_writer_test";
  std::filesystem::create_directories(dir);
  {
    std::ifstream fo(obs), fn(nav);
    RinexObsHeader h;
    std::vector<ObsEpoch> epochs;
    EphemerisStore store;
    ReadError err;
    ASSERT_TRUE(ReadRinexObs(fo, obs, &h, &epochs, &err)) << err.ToString();
    ASSERT_TRUE(ReadRinexNav(fn, nav, &store, &err)) << err.ToString();
    h.obs_types = ObsTypesFromEpochs(epochs);
    std::ofstream wo(dir / "w.obs"), wn(dir / "w.nav");
    WriteRinexObsHeader(wo, h);
    for (const ObsEpoch& e : epochs) WriteRinexObsEpoch(wo, h, e);
    WriteRinexNav(wn, store);
  }
  const std::string conf = (dir / "spp.conf").string();
  {
    std::ofstream c(conf);
    c << "pos1-posmode=single\npos1-elmask=10\npos1-ionoopt=brdc\npos1-tropopt=saas\npos1-navsys=1\n";
  }
  const std::string a = (dir / "orig.pos").string(), b = (dir / "written.pos").string();
  ASSERT_EQ(std::system(("rnx2rtkp -k " + conf + " -o " + a + " " + obs + " " + nav + " 2>/dev/null").c_str()), 0);
  ASSERT_EQ(std::system(("rnx2rtkp -k " + conf + " -o " + b + " " + (dir / "w.obs").string() + " " +
                         (dir / "w.nav").string() + " 2>/dev/null").c_str()), 0);
  const auto la = PosLines(a), lb = PosLines(b);
  ASSERT_GT(la.size(), 100u);
  ASSERT_EQ(la.size(), lb.size());
  for (size_t i = 0; i < la.size(); ++i) {
    std::istringstream sa(la[i]), sb(lb[i]);
    std::string da, ta, db, tb;
    double lat_a, lon_a, h_a, lat_b, lon_b, h_b;
    sa >> da >> ta >> lat_a >> lon_a >> h_a;
    sb >> db >> tb >> lat_b >> lon_b >> h_b;
    EXPECT_EQ(ta, tb);
    EXPECT_NEAR(lat_a, lat_b, 1e-8);
    EXPECT_NEAR(lon_a, lon_b, 1e-8);
    EXPECT_NEAR(h_a, h_b, 1e-3);
  }
}

// Multi-GNSS: the first 20 ESBC epochs and the full mixed navigation file, written by us and read by
// rnx2rtkp with G+R+E+C, give the same solutions as the original files (the simulator writes such files).
TEST(RinexWriter, Rnx2rtkpReadsWrittenMixedFiles) {
  const std::string obs = testing::RinexDir() + "/" + testing::kEsbcObs;
  const std::string nav = testing::RinexDir() + "/" + testing::kEsbcNav;
  SKYGVINS_REQUIRE_FILE(obs);
  if (std::system("command -v rnx2rtkp >/dev/null 2>&1") != 0) GTEST_SKIP() << "rnx2rtkp not installed";
  const std::filesystem::path dir = std::filesystem::path(SKYGVINS_BINARY_DIR) / "gnss_writer_test";
  std::filesystem::create_directories(dir);
  {
    std::ifstream fo(obs), fn(nav);
    RinexObsHeader h;
    std::vector<ObsEpoch> epochs;
    EphemerisStore store;
    ReadError err;
    ASSERT_TRUE(ReadRinexObs(fo, obs, &h, &epochs, &err)) << err.ToString();
    ASSERT_TRUE(ReadRinexNav(fn, nav, &store, &err)) << err.ToString();
    epochs.resize(20);
    std::ofstream wo(dir / "wm.obs"), wt(dir / "trim.obs"), wn(dir / "wm.nav");
    // Reference: the original types, trimmed to the same 20 epochs by our writer with the header's type
    // order (Septentrio order kept), and ours with ObsTypesFromEpochs (C L D S per signal).
    WriteRinexObsHeader(wt, h);
    for (const ObsEpoch& e : epochs) WriteRinexObsEpoch(wt, h, e);
    h.obs_types = ObsTypesFromEpochs(epochs);
    WriteRinexObsHeader(wo, h);
    for (const ObsEpoch& e : epochs) WriteRinexObsEpoch(wo, h, e);
    WriteRinexNav(wn, store);
  }
  const std::string conf = (dir / "spp_mixed.conf").string();
  {
    std::ofstream c(conf);
    c << "pos1-posmode=single\npos1-elmask=10\npos1-ionoopt=brdc\npos1-tropopt=saas\npos1-navsys=45\n";
  }
  const std::string a = (dir / "mixed_orig.pos").string(), b = (dir / "mixed_written.pos").string();
  ASSERT_EQ(std::system(("rnx2rtkp -k " + conf + " -o " + a + " " + (dir / "trim.obs").string() + " " + nav +
                         " 2>/dev/null").c_str()), 0);
  ASSERT_EQ(std::system(("rnx2rtkp -k " + conf + " -o " + b + " " + (dir / "wm.obs").string() + " " +
                         (dir / "wm.nav").string() + " 2>/dev/null").c_str()), 0);
  const auto la = PosLines(a), lb = PosLines(b);
  ASSERT_EQ(la.size(), 20u);
  ASSERT_EQ(lb.size(), 20u);
  for (size_t i = 0; i < la.size(); ++i) {
    std::istringstream sa(la[i]), sb(lb[i]);
    std::string da, ta, db, tb;
    double lat_a, lon_a, h_a, lat_b, lon_b, h_b;
    int q_a, q_b, ns_a, ns_b;
    sa >> da >> ta >> lat_a >> lon_a >> h_a >> q_a >> ns_a;
    sb >> db >> tb >> lat_b >> lon_b >> h_b >> q_b >> ns_b;
    EXPECT_EQ(ta, tb);
    EXPECT_EQ(ns_a, ns_b) << "satellites used at " << ta;
    EXPECT_GE(ns_a, 29);
    EXPECT_NEAR(lat_a, lat_b, 1e-8);
    EXPECT_NEAR(lon_a, lon_b, 1e-8);
    EXPECT_NEAR(h_a, h_b, 1e-3);
  }
}

}  // namespace
}  // namespace skygvins::gnss
