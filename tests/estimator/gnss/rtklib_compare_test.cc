// Epoch-by-epoch comparison with RTKLIB (rnx2rtkp, Debian package `rtklib`, the trusted peer).
// With RTKLIB-equivalent settings (1/cos z troposphere mapping, RTKLIB variance model, broadcast
// iono, 10 deg mask) our SPP must reproduce its solutions: that checks satellite positions, clocks,
// group delays, Sagnac, Klobuchar and Saastamoinen together.
// Documented tolerances:
//   GPS, GLONASS, BeiDou: 3D difference <= 0.02 m at every epoch (observed: < 5 mm).
//   Galileo: <= 0.7 m. RTKLIB 2.4.3 picks the Galileo record nearest in toe whatever its source
//   (I/NAV or F/NAV), we prefer I/NAV with BGD(E1,E5b) for E1 (Galileo OS SIS ICD 5.1.5), so the
//   clocks differ by a few decimetres on some satellites.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "spp_fixture.h"

namespace skygvins::gnss {
namespace {

struct PosRow {
  std::string time;
  Eigen::Vector3d p;
};

std::vector<PosRow> RunRnx2rtkp(const std::string& obs, const std::string& nav, int navsys, const std::string& tag) {
  const std::filesystem::path dir = std::filesystem::path(SKYGVINS_BINARY_DIR) / "gnss_rtklib_compare";
  std::filesystem::create_directories(dir);
  const std::string conf = (dir / (tag + ".conf")).string(), out = (dir / (tag + ".pos")).string();
  {
    std::ofstream c(conf);
    c << "pos1-posmode=single\npos1-elmask=10\npos1-ionoopt=brdc\npos1-tropopt=saas\npos1-navsys=" << navsys
      << "\nout-solformat=xyz\n";
  }
  const std::string cmd = "rnx2rtkp -k " + conf + " -o " + out + " " + obs + " " + nav + " 2>/dev/null";
  std::vector<PosRow> rows;
  if (std::system(cmd.c_str()) != 0) return rows;
  std::ifstream f(out);
  std::string l;
  while (std::getline(f, l)) {
    if (l.empty() || l[0] == '%') continue;
    std::istringstream ss(l);
    std::string d, t;
    PosRow r;
    ss >> d >> t >> r.p.x() >> r.p.y() >> r.p.z();
    r.time = d + " " + t;
    rows.push_back(r);
  }
  return rows;
}

struct Case {
  const char* name;
  const char* obs;
  const char* nav;
  const char* systems;
  int navsys;
  double tol_m;
};

class RtklibCompare : public ::testing::TestWithParam<Case> {};

TEST_P(RtklibCompare, PerEpochSolutionsAgree) {
  const Case c = GetParam();
  if (std::system("command -v rnx2rtkp >/dev/null 2>&1") != 0) GTEST_SKIP() << "rnx2rtkp not installed";
  const auto d = testing::LoadDataset(c.obs, c.nav);
  if (!d) GTEST_SKIP() << "data missing in " << testing::RinexDir();
  const auto rtk = RunRnx2rtkp(testing::RinexDir() + "/" + c.obs, testing::RinexDir() + "/" + c.nav, c.navsys, c.name);
  ASSERT_EQ(rtk.size(), d->epochs.size()) << "rnx2rtkp solved a different number of epochs";
  SppOptions o = testing::Systems(c.systems);
  o.tropo_mapping = TropoMapping::kCosZenith;
  o.weight = WeightModel::kRtklib;
  const auto ours = testing::RunSpp(*d, o);
  ASSERT_EQ(ours.valid, ours.epochs);
  double worst = 0.0;
  for (size_t i = 0; i < rtk.size(); ++i) {
    const double diff = (ours.solutions[i].p_ecef - rtk[i].p).norm();
    worst = std::max(worst, diff);
    EXPECT_LE(diff, c.tol_m) << c.name << " epoch " << i << " (" << rtk[i].time << ")";
    // RTKLIB stamps the solution at receiver time minus its clock bias: same epoch within 1 s.
    const Calendar cal = d->epochs[i].time.ToCalendar();
    const double sod = cal.hour * 3600.0 + cal.minute * 60.0 + cal.second;
    const double rtk_sod = std::stod(rtk[i].time.substr(11, 2)) * 3600.0 + std::stod(rtk[i].time.substr(14, 2)) * 60.0 +
                           std::stod(rtk[i].time.substr(17));
    EXPECT_NEAR(rtk_sod, sod, 1.0) << "epoch " << i;
  }
  std::printf("%s: worst 3D difference to rnx2rtkp %.4f m over %zu epochs\n", c.name, worst, rtk.size());
}

INSTANTIATE_TEST_SUITE_P(
    Rnx2rtkp, RtklibCompare,
    ::testing::Values(Case{"esbc_gps", testing::kEsbcObs, testing::kEsbcNav, "G", 1, 0.02},
                      Case{"esbc_glonass", testing::kEsbcObs, testing::kEsbcNav, "R", 4, 0.02},
                      Case{"esbc_beidou", testing::kEsbcObs, testing::kEsbcNav, "C", 32, 0.02},
                      Case{"esbc_galileo", testing::kEsbcObs, testing::kEsbcNav, "E", 8, 0.7},
                      Case{"geonet_0759", "07590920.05o", "07590920.05n", "G", 1, 0.02},
                      Case{"geonet_3040", "30400920.05o", "30400920.05n", "G", 1, 0.02}),
    [](const auto& p) { return std::string(p.param.name); });

}  // namespace
}  // namespace skygvins::gnss
