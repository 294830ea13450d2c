// `skygvins spp` against RTKLIB's rnx2rtkp (Debian package `rtklib`, 2.4.3 b34) on the same simulated
// RINEX (the SIM_DATA fixture datasets, seed 1, 60 s at 10 Hz), epoch by epoch.
//
// Both run with the same settings: single point, 10 deg mask, broadcast Klobuchar, Saastamoinen with
// 1/cos z mapping, RTKLIB's variance model, no fault exclusion (rnx2rtkp's default: RAIM-FDE off).
// Tolerances and why:
//  - Every scenario: the same epochs are solved (RTKLIB's chi-square/GDOP verdicts match ours).
//  - GPS + Galileo: |difference| <= 2 mm at every epoch. Both signals are on L1 = E1, where the two
//    programs use the same models and weights; rnx2rtkp prints 0.1 mm, observed <= 0.1 mm.
//  - All four systems: rnx2rtkp scales the broadcast ionospheric delay from L1 to GLONASS G1 / BeiDou B1I
//    by (f_L1/f)^2 and its variance (0.5 I_L1)^2 by the same (f_L1/f)^2 (the standard deviation only by
//    f_L1/f); ours is (0.5 * scaled delay)^2, i.e. scaled by (f_L1/f)^4. Seen in rnx2rtkp's trace (-x 4, `sig=` per satellite) on these files:
//    e.g. street02 02:00:53.4, C08: RTKLIB 2.983 m, ours 2.992 m, iono 3.365 m on B1I. Weights of R and C
//    satellites thus differ by up to ~4 %, and with metre-level NLOS residuals in the canyons the
//    solutions by up to ~0.4 m. The test reproduces RTKLIB's solution from ours: one weighted
//    least-squares step from our solution with RTKLIB's variances, built from our per-satellite
//    residuals, line-of-sight vectors, variances and delays. That prediction must match rnx2rtkp to 2 mm
//    at every epoch (the step is linear over a < 0.5 m move: its own error is far below 1 mm), so this
//    convention is the whole difference. The raw difference is printed and bounded by 1 m (sanity only).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "estimator/gnss/gnss_time.h"
#include "estimator/gnss/observation.h"
#include "estimator/gnss/rinex_nav.h"
#include "estimator/gnss/rinex_obs.h"
#include "estimator/gnss/spp.h"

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

// The position RTKLIB's variance convention gives, from our solution `s` (see the file comment).
struct ChiSquare {
  double stat = 0;
  int dof = 0;
};

// Chi-square quantile at probability 0.999: bisection on the CDF, the regularized lower incomplete
// gamma P(dof/2, x/2) by its power series. RTKLIB tabulates these quantiles to 0.1.
double ChiSquareCdf(double x, int dof) {
  const double a = 0.5 * dof, y = 0.5 * x;
  if (y <= 0) return 0.0;
  double term = 1.0 / a, sum = term;
  for (int n = 1; n < 1000 && term > 1e-16 * sum; ++n) sum += (term *= y / (a + n));
  return std::exp(-y + a * std::log(y) - std::lgamma(a)) * sum;
}
double ChiSquare999(int dof) {
  double lo = 0.0, hi = 10.0 * dof + 50.0;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (ChiSquareCdf(mid, dof) < 0.999 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

Eigen::Vector3d RtklibPrediction(const SppSolution& s, ChiSquare* chi2 = nullptr) {
  std::vector<const SatSolution*> used;
  for (const SatSolution& ss : s.sats)
    if (ss.reason == SatReason::kUsed) used.push_back(&ss);
  std::array<int, 4> col{-1, -1, -1, -1};
  int ncol = 3;
  for (const SatSolution* ss : used) {
    const int sys = static_cast<int>(ss->sat.system);
    if (col[sys] < 0) col[sys] = ncol++;
  }
  const int n = static_cast<int>(used.size());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, ncol);
  Eigen::VectorXd r(n), w(n);
  for (int i = 0; i < n; ++i) {
    const SatSolution& ss = *used[i];
    const Eigen::Vector3d u = (ss.state.p_ecef - s.p_ecef).normalized();
    H.block<1, 3>(i, 0) = -u.transpose();
    H(i, col[static_cast<int>(ss.sat.system)]) = 1.0;
    r(i) = ss.residual_m;
    // Ours: (0.5 I_f)^2 with I_f = I_L1 (f_L1/f)^2. rnx2rtkp: (0.5 I_L1)^2 (f_L1/f)^2 = (0.5 I_f)^2 (f/f_L1)^2.
    const double f = CarrierFrequencyHz(ss.sat.system, ss.band, ss.state.glo_freq_channel);
    const double ratio2 = (f / 1575.42e6) * (f / 1575.42e6);
    const double var = ss.sigma_m * ss.sigma_m - 0.25 * ss.iono_m * ss.iono_m * (1.0 - ratio2);
    w(i) = 1.0 / var;
  }
  const Eigen::MatrixXd A = H.transpose() * w.asDiagonal() * H;
  const Eigen::VectorXd dx = A.ldlt().solve(H.transpose() * (w.asDiagonal() * r));
  if (chi2) {
    // rnx2rtkp's validation (valsol): sum of squared weighted post-fit residuals against the
    // chi-square quantile at 0.999 for n - (3 + systems) degrees of freedom.
    const Eigen::VectorXd post = r - H * dx;
    chi2->stat = post.dot(w.asDiagonal() * post);
    chi2->dof = n - ncol;
  }
  return s.p_ecef + dx.head<3>();
}

TEST_P(SppVsRtklib, AllSystemsAgreeOnceRtklibIonoVarianceIsApplied) {
  const auto rtk = RunRnx2rtkp(paths_, 1 + 4 + 8 + 32, "GREC");
  const auto ours = RunSkygvinsSpp(paths_, "GREC", "GREC");
  ASSERT_GT(rtk.size(), 100u);
  // Epochs only we solved must be exactly those RTKLIB's own validation rejects under its variance
  // convention (checked below from the per-satellite terms); every other epoch both solve.
  std::map<int64_t, Eigen::Vector3d> ours_rtk_valid = ours;
  std::vector<int64_t> only_ours;
  for (const auto& [k, x] : ours)
    if (!rtk.count(k)) only_ours.push_back(k);

  // The same solutions from the library (seeded like the command: previous valid solution), for the
  // per-satellite terms the CSV does not carry.
  EphemerisStore store;
  {
    std::ifstream f(paths_.nav);
    ReadError err;
    ASSERT_TRUE(ReadRinexNav(f, paths_.nav, &store, &err)) << err.ToString();
  }
  std::ifstream obs(paths_.obs);
  RinexObsReader reader(obs, paths_.obs);
  ReadError err;
  ASSERT_TRUE(reader.ReadHeader(&err)) << err.ToString();
  SppOptions o;
  o.tropo_mapping = TropoMapping::kCosZenith;
  o.weight = WeightModel::kRtklib;
  o.fde = false;
  ObsEpoch e;
  Eigen::Vector3d prev;
  bool have_prev = false;
  double worst_raw = 0, worst_pred = 0;
  int compared = 0;
  while (reader.Next(&e, &err)) {
    const SppSolution s = SolveSpp(e, store, o, have_prev ? &prev : nullptr);
    if (!s.valid()) continue;
    prev = s.p_ecef;
    have_prev = true;
    const int64_t k = Key(e.time.gpst_ns());
    if (std::find(only_ours.begin(), only_ours.end(), k) != only_ours.end()) {
      ChiSquare chi;
      RtklibPrediction(s, &chi);
      const double q = ChiSquare999(chi.dof);
      std::printf("%s epoch %lld solved only by us: RTKLIB-variance chi-square %.2f vs 0.999 quantile %.2f (dof %d)\n",
                  GetParam(), static_cast<long long>(k), chi.stat, q, chi.dof);
      EXPECT_GT(chi.stat, q + 0.05) << GetParam() << " epoch " << k
                                     << ": only ours solved it, but RTKLIB's validation would pass it";
      ours_rtk_valid.erase(k);
      continue;
    }
    auto it_o = ours.find(k);
    auto it_r = rtk.find(k);
    if (it_o == ours.end() || it_r == rtk.end()) continue;  // reported by ExpectSameEpochs
    EXPECT_LE((it_o->second - s.p_ecef).norm(), 0.001) << "command and library differ at epoch " << k;
    const double raw = (it_o->second - it_r->second).norm();
    const double pred = (RtklibPrediction(s) - it_r->second).norm();
    worst_raw = std::max(worst_raw, raw);
    worst_pred = std::max(worst_pred, pred);
    EXPECT_LE(pred, 0.002) << GetParam() << " epoch " << k << " (raw difference " << raw << " m)";
    EXPECT_LE(raw, 1.0) << GetParam() << " epoch " << k;
    ++compared;
  }
  ASSERT_TRUE(err.message.empty()) << err.ToString();
  ExpectSameEpochs(ours_rtk_valid, rtk, GetParam());
  EXPECT_EQ(compared, static_cast<int>(ours_rtk_valid.size()));
  std::printf("%s GREC: %d epochs, worst 3D difference to rnx2rtkp %.4f m raw, %.4f m with RTKLIB's iono "
              "variance\n",
              GetParam(), compared, worst_raw, worst_pred);
}

INSTANTIATE_TEST_SUITE_P(SimulatedRinex, SppVsRtklib, ::testing::ValuesIn(kScenarios),
                         [](const auto& p) { return std::string(p.param); });

}  // namespace
}  // namespace skygvins::gnss
