// `skygvins spp` against RTKLIB's rnx2rtkp (Debian package `rtklib`, 2.4.3 b34) on the same simulated
// RINEX (the SIM_DATA fixture datasets, seed 1, 60 s at 10 Hz), epoch by epoch.
//
// Both run with the same settings: single point, 10 deg mask, broadcast Klobuchar, Saastamoinen with
// 1/cos z mapping, RTKLIB's variance model, no fault exclusion (rnx2rtkp's default: RAIM-FDE off).
// Tolerances and why:
//  - Every scenario: the same epochs are solved (RTKLIB's chi-square/GDOP verdicts match ours).
//  - GPS + Galileo: |difference| <= 2 mm at every epoch. Both signals are on L1 = E1, where the two
//    programs use the same models and weights; rnx2rtkp prints 0.1 mm, observed <= 0.1 mm.
//  - All four systems (GLONASS, BeiDou added): differences of 1-40 cm in the NLOS-heavy canyons (see the
//    report of sim_spp_rtklib_test; not asserted here until their source is pinned down).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimator/gnss/gnss_time.h"

namespace skygvins::gnss {
namespace {

namespace fs = std::filesystem;

bool HaveRnx2rtkp() { return std::system("command -v rnx2rtkp >/dev/null 2>&1") == 0; }

// Epoch key: GPST in units of 10 ms. RTKLIB stamps a solution at receiver time minus the GPS receiver
// clock bias (here < 1 ms), ours at the receiver epoch; epochs are 100 ms apart.
int64_t Key(int64_t gpst_ns) { return (gpst_ns + 5'000'000) / 10'000'000; }

struct Paths {
  std::string obs, nav, work;
};

Paths PathsFor(const std::string& scenario) {
  const std::string data = std::string(SKYGVINS_BINARY_DIR) + "/testdata/" + scenario;
  const std::string work = std::string(SKYGVINS_BINARY_DIR) + "/tests/tools/spp_rtklib/" + scenario;
  fs::create_directories(fs::path(work).parent_path());
  return {data + "/gnss/obs.rnx", data + "/gnss/nav.rnx", work};
}

// rnx2rtkp solutions (ECEF) keyed by epoch.
std::map<int64_t, Eigen::Vector3d> RunRnx2rtkp(const Paths& p, int navsys, const std::string& tag) {
  const std::string conf = p.work + "_" + tag + ".conf", pos = p.work + "_" + tag + ".pos";
  {
    std::ofstream c(conf);
    c << "pos1-posmode=single\npos1-elmask=10\npos1-ionoopt=brdc\npos1-tropopt=saas\npos1-navsys=" << navsys
      << "\nout-solformat=xyz\n";
  }
  std::map<int64_t, Eigen::Vector3d> out;
  const std::string cmd = "rnx2rtkp -k " + conf + " -o " + pos + " " + p.obs + " " + p.nav + " 2>/dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream f(pos);
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '%') continue;
    Calendar cal;
    Eigen::Vector3d x;
    if (std::sscanf(line.c_str(), "%d/%d/%d %d:%d:%lf %lf %lf %lf", &cal.year, &cal.month, &cal.day, &cal.hour,
                    &cal.minute, &cal.second, &x.x(), &x.y(), &x.z()) != 9) {
      ADD_FAILURE() << pos << ": unexpected line '" << line << "'";
      continue;
    }
    out[Key(GnssTime::FromCalendar(TimeSystem::kGpst, cal).gpst_ns())] = x;
  }
  return out;
}

// `skygvins spp` solutions (status OK rows of its CSV) keyed by epoch.
std::map<int64_t, Eigen::Vector3d> RunSkygvinsSpp(const Paths& p, const std::string& systems, const std::string& tag) {
  const std::string csv = p.work + "_" + tag + ".csv";
  const std::string cmd = std::string(SKYGVINS_EXE) + " spp --obs " + p.obs + " --nav " + p.nav + " --systems " +
                          systems + " --elevation-mask 10 --tropo-mapping cosz --weight rtklib --no-fde --out " + csv +
                          " 2>/dev/null";
  std::map<int64_t, Eigen::Vector3d> out;
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream f(csv);
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line)) {
    int week = 0;
    double tow = 0;
    char status[32] = {0};
    Eigen::Vector3d x;
    const int n = std::sscanf(line.c_str(), "%d,%lf,%31[^,],%lf,%lf,%lf", &week, &tow, status, &x.x(), &x.y(), &x.z());
    if (n < 3) {
      ADD_FAILURE() << csv << ": unexpected line '" << line << "'";
      continue;
    }
    if (std::string(status) != "OK") continue;
    EXPECT_EQ(n, 6) << line;
    out[Key(GnssTime::FromWeekTow(TimeSystem::kGpst, week, tow).gpst_ns())] = x;
  }
  return out;
}

void ExpectSameEpochs(const std::map<int64_t, Eigen::Vector3d>& ours, const std::map<int64_t, Eigen::Vector3d>& rtk,
                      const std::string& what) {
  EXPECT_EQ(ours.size(), rtk.size()) << what << ": solved epochs differ";
  for (const auto& [k, x] : ours) EXPECT_TRUE(rtk.count(k)) << what << ": only ours solved epoch " << k;
  for (const auto& [k, x] : rtk) EXPECT_TRUE(ours.count(k)) << what << ": only rnx2rtkp solved epoch " << k;
}

const char* const kScenarios[] = {"street01", "street02", "street03", "bridge01"};

class SppVsRtklib : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    if (!HaveRnx2rtkp()) GTEST_SKIP() << "rnx2rtkp (RTKLIB) not installed";
    paths_ = PathsFor(GetParam());
    ASSERT_TRUE(fs::exists(paths_.obs)) << paths_.obs << " missing (SIM_DATA fixture)";
  }
  Paths paths_;
};

TEST_P(SppVsRtklib, GpsGalileoAgreeToTheMillimetre) {
  const auto rtk = RunRnx2rtkp(paths_, 1 + 8, "GE");
  const auto ours = RunSkygvinsSpp(paths_, "GE", "GE");
  ASSERT_GT(rtk.size(), 100u);
  ExpectSameEpochs(ours, rtk, GetParam());
  double worst = 0;
  for (const auto& [k, x] : ours) {
    auto it = rtk.find(k);
    if (it == rtk.end()) continue;
    const double d = (x - it->second).norm();
    worst = std::max(worst, d);
    EXPECT_LE(d, 0.002) << GetParam() << " epoch " << k;
  }
  std::printf("%s G+E: %zu epochs, worst 3D difference to rnx2rtkp %.4f m\n", GetParam(), ours.size(), worst);
}

INSTANTIATE_TEST_SUITE_P(SimulatedRinex, SppVsRtklib, ::testing::ValuesIn(kScenarios),
                         [](const auto& p) { return std::string(p.param); });

}  // namespace
}  // namespace skygvins::gnss
