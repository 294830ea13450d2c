#include "estimator/fusion/gnss_window_provider.h"

#include <array>
#include <random>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "estimator/common/geodesy.h"
#include "estimator/vio/marginalization.h"
#include "tests/estimator/fusion/synthetic_gnss.h"

namespace skygvins::fusion {
namespace {

using testing::MakeConstellation;
using testing::MakeEpoch;
using testing::TestEpoch;
using testing::TestReceiverEcef;
using testing::TruthReceiver;

// Two window states bracketing the epoch, both at the local origin (receiver at rest there).
struct Window {
  std::array<double, 7> pose0{0, 0, 0, 0, 0, 0, 1}, pose1{0, 0, 0, 0, 0, 0, 1};
  std::array<double, 9> sb0{}, sb1{};
  vio::WindowParameters Params(TimeNs t) {
    vio::WindowParameters w;
    w.num_states = 2;
    w.t_ns = {t - 50'000'000, t + 50'000'000};
    w.pose = {pose0.data(), pose1.data()};
    w.speed_bias = {sb0.data(), sb1.data()};
    return w;
  }
};

TEST(GnssWindowProvider, NlosSatelliteNeverContributesAResidual) {
  EstimatorOptions opt;
  opt.mode = EstimatorMode::kSkyGvins;
  opt.gnss.min_lock_epochs = 1;
  opt.gnss.fault_exclusion = false;  // only the sky verdict may keep the corrupted satellite out
  GnssFrontEnd fe(opt);
  gnss::EphemerisStore store;
  for (const auto& e : MakeConstellation(TestEpoch())) {
    store.Add(e);
    ASSERT_TRUE(fe.AddEphemeris(e).ok());
  }
  TruthReceiver rx;
  rx.p_ecef = TestReceiverEcef();
  const gnss::GnssTime t_rx = TestEpoch() + 60.0;
  // Which satellite is "behind a building": the first one west of the receiver. It gets a
  // 1 km excess path, so any residual it contributed would be obvious.
  gnss::ObsEpoch probe = MakeEpoch(store, t_rx, rx, 10.0);
  std::vector<std::pair<SatId, double>> bias;
  auto west = [&](const Eigen::Vector3d& sat, const Eigen::Vector3d& rcv) {
    return AzElToEnuUnit(SatelliteAzEl(sat, rcv)).x() < 0.0;
  };
  SkyQuery q;
  q.classify = [&](const Eigen::Vector3d& sat, const Eigen::Vector3d& rcv, Eigen::Vector2d*, bool* has_px,
                   std::string* why) {
    *has_px = false;
    *why = "test: west is NLOS";
    return west(sat, rcv) ? SkyVerdict::kNlos : SkyVerdict::kLos;
  };
  const GnssEpochResult r0 = fe.Process(probe, t_rx.ToTimeNs(), rx.p_ecef, q);
  for (const SatelliteRecord& s : r0.sats)
    if (s.verdict == SkyVerdict::kNlos) bias.push_back({s.id, 1000.0});
  ASSERT_FALSE(bias.empty());
  const gnss::ObsEpoch ep = MakeEpoch(store, t_rx + 0.1, rx, 10.0, 0.0, nullptr, bias);
  const TimeNs t = (t_rx + 0.1).ToTimeNs();
  const GnssEpochResult r = fe.Process(ep, t, rx.p_ecef, q);
  ASSERT_TRUE(r.has_fix) << r.why_no_fix;
  int los_meas = 0, doppler = 0;
  for (const GnssMeasurement& m : r.meas) {
    EXPECT_NE(r.sats[m.record_index].verdict, SkyVerdict::kNlos) << m.sat.ToString();
    ++los_meas;
    doppler += m.has_doppler ? 1 : 0;
  }
  ASSERT_GE(los_meas, 5);

  GnssWindowOptions wo;
  GnssWindowProvider provider(wo);
  const Lla lla = EcefToLla(rx.p_ecef);
  provider.Initialize(0.0, rx.p_ecef, RotEnuFromEcef(lla.lat_rad, lla.lon_rad).transpose());
  provider.AddEpoch(r);
  Window win;
  const vio::WindowParameters w = win.Params(t);
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;  // as the VIO window
  ceres::Problem problem(po);
  provider.AddToProblem(w, &problem);
  // One pseudorange per LOS measurement, one Doppler where present; nothing else (one epoch:
  // no clock factors).
  EXPECT_EQ(problem.NumResidualBlocks(), los_meas + doppler);
  EXPECT_EQ(provider.factors_in_last_solve(), los_meas + doppler);
  // Every residual is small: the 1 km NLOS excess path is nowhere in the problem.
  std::vector<double> res;
  double cost = 0.0;
  ASSERT_TRUE(problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, &res, nullptr, nullptr));
  for (double v : res) EXPECT_LT(std::abs(v), 20.0);  // whitened (sigma ~ 1 m, some metres of model error)
  provider.OnSolved(w, true);
  ASSERT_EQ(provider.residuals().size(), static_cast<size_t>(los_meas));
  for (const GnssWindowProvider::Residual& x : provider.residuals()) {
    for (const auto& [sat, b] : bias) EXPECT_NE(x.sat, sat) << "NLOS satellite has a residual";
    EXPECT_LT(std::abs(x.pr_m), 5.0) << x.sat.ToString();
  }
}

TEST(GnssWindowProvider, EpochOutsideTheWindowWaitsAndGaugeFollowsFactors) {
  GnssWindowProvider provider(GnssWindowOptions{});
  EXPECT_FALSE(provider.ObservesGauge());  // not initialized: VIO keeps its own gauge
  const Eigen::Vector3d p = TestReceiverEcef();
  const Lla lla = EcefToLla(p);
  provider.Initialize(0.3, p, RotEnuFromEcef(lla.lat_rad, lla.lon_rad).transpose());
  EXPECT_FALSE(provider.ObservesGauge());  // no GNSS yet: nothing observes global position
  GnssEpochResult r;
  r.has_fix = true;
  r.t_ns = 5'000'000'000;
  GnssMeasurement m;
  m.sat_p_ecef = p + Eigen::Vector3d(2e7, 0, 0);
  m.pseudorange_m = 2e7;
  for (int k = 0; k < 6; ++k) r.meas.push_back(m);
  provider.AddEpoch(r);
  Window win;
  vio::WindowParameters w = win.Params(r.t_ns - 200'000'000);  // window ends before the epoch
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  provider.AddToProblem(w, &problem);
  EXPECT_EQ(provider.factors_in_last_solve(), 0);
  EXPECT_EQ(provider.num_epochs(), 1);  // kept until a state brackets it
  EXPECT_TRUE(provider.ObservesGauge());
  provider.OnReset();
  EXPECT_FALSE(provider.initialized());
  EXPECT_EQ(provider.num_epochs(), 0);
}

// A constellation that loses its satellites for an epoch keeps its receiver clock chained to the
// past (GVINS keeps all four clocks in every state): when GPS returns with a common 5 m jump on
// every GPS pseudorange, the chained clock cannot absorb it and the jump shows in the residuals;
// with the chain broken the fresh GPS clock absorbs it (a free height + clock shift in a canyon).
// Satellite k of a system (clock_index 0: GPS, 1: GLONASS) at 2.2e7 m from the receiver at p, on a
// spread of azimuths and elevations; the receiver clock is 150 m in every system.
GnssMeasurement RestingMeas(const Eigen::Vector3d& p, const Eigen::Matrix3d& R_ecef_enu, int clock_index, int k,
                            double excess_m, bool doppler) {
  const double az = 0.7 * k + 0.3 * clock_index, el = 0.35 + 0.12 * k;
  const Eigen::Vector3d e(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
  GnssMeasurement m;
  m.clock_index = clock_index;
  m.sat = SatId{clock_index == 0 ? GnssSystem::kGps : GnssSystem::kGlonass, k + 1};
  m.sat_p_ecef = p + 2.2e7 * (R_ecef_enu * e);
  m.pseudorange_m = 2.2e7 + 150.0 + excess_m;
  m.pr_sigma_m = 1.0;
  m.has_doppler = doppler;  // receiver and satellites at rest, zero clock drift: pins the drift
  m.rr_sigma_mps = 0.1;
  m.el_rad = el;
  return m;
}

TEST(GnssWindowProvider, ClockStaysChainedThroughEpochsWithoutItsSystem) {
  const Eigen::Vector3d p = TestReceiverEcef();
  const Lla lla = EcefToLla(p);
  const Eigen::Matrix3d R_ecef_enu = RotEnuFromEcef(lla.lat_rad, lla.lon_rad).transpose();
  auto meas = [&](int clock_index, int k, double excess_m) {
    return RestingMeas(p, R_ecef_enu, clock_index, k, excess_m, true);
  };
  const TimeNs t0 = 5'000'000'000;
  auto epoch = [&](int k, bool gps, double gps_excess_m) {
    GnssEpochResult r;
    r.has_fix = true;
    r.t_ns = t0 + k * 100'000'000;
    if (gps)
      for (int s = 0; s < 6; ++s) r.meas.push_back(meas(0, s, gps_excess_m));
    for (int s = 0; s < 3; ++s) r.meas.push_back(meas(1, s, 0.0));
    return r;
  };
  for (const bool chain : {true, false}) {
    GnssWindowOptions wo;
    wo.robust = false;
    wo.chain_all_clocks = chain;
    GnssWindowProvider provider(wo);
    provider.Initialize(0.0, p, R_ecef_enu);
    provider.AddEpoch(epoch(0, true, 0.0));
    provider.AddEpoch(epoch(1, false, 0.0));  // GPS unseen (canyon)
    provider.AddEpoch(epoch(2, true, 5.0));   // GPS back, every GPS range 5 m long
    Window win;
    vio::WindowParameters w = win.Params(t0);
    w.t_ns = {t0 - 50'000'000, t0 + 250'000'000};
    ceres::Problem::Options po;
    po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    provider.AddToProblem(w, &problem);
    for (double* b : {win.pose0.data(), win.pose1.data(), win.sb0.data(), win.sb1.data()})
      if (problem.HasParameterBlock(b)) problem.SetParameterBlockConstant(b);
    // Hold the anchor (the only 3-vector block; psi has no effect with the antenna at the origin).
    std::vector<double*> blocks;
    problem.GetParameterBlocks(&blocks);
    for (double* b : blocks)
      if (problem.ParameterBlockSize(b) == 3) problem.SetParameterBlockConstant(b);
    // Pseudorange + Doppler per measurement; clock factors: drift smoothness 2, bias-drift
    // GLONASS 2, GPS 2 only when chained.
    EXPECT_EQ(problem.NumResidualBlocks(), 2 * (6 + 3 + 3 + 6 + 3) + 2 + 2 + (chain ? 2 : 0)) << chain;
    ceres::Solver::Options so;
    so.max_num_iterations = 20;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
    provider.OnSolved(w, true);
    ASSERT_EQ(provider.residual_epoch_t_ns(), t0 + 200'000'000);
    double gps_mean = 0.0;
    int n = 0;
    for (const GnssWindowProvider::Residual& x : provider.residuals())
      if (x.sat.system == GnssSystem::kGps) {
        gps_mean += x.pr_m;
        ++n;
      }
    ASSERT_EQ(n, 6);
    gps_mean /= n;
    // Residual = range + clock - pseudorange. Chained, epochs 0 and 2 share one GPS clock (the
    // chain's 0.03 m against 0.4 m of GPS code per epoch), which settles midway: about -2.5 m
    // here and +2.5 m in epoch 0. Not chained, epoch 2's own GPS clock absorbs the 5 m.
    if (chain) {
      EXPECT_LT(gps_mean, -2.0);
    } else {
      EXPECT_NEAR(gps_mean, 0.0, 0.1);
    }
  }
}

TEST(GnssWindowProvider, ChainedClockLeavesThePriorWithItsEpoch) {
  // Regression (street02 seed 3, 900 s, skygvins-otsu: SIGSEGV at 463 s). Epoch 1 has no GPS
  // satellite, but its GPS clock is chained (chain_all_clocks), and the next epoch comes after a
  // gap (> max_epoch_gap_s: no clock factor to it). When epoch 0 leaves, the prior keeps epoch
  // 1's clocks. When epoch 1 leaves, nothing of its own refers to its GPS clock, so only the old
  // prior's drop list can eliminate it. VIO builds that list (AppendMarginalizedBlocks) before
  // AddMarginalizationTerms; it came out empty then, the new prior kept the clock, and the
  // epoch's memory was freed under it.
  const Eigen::Vector3d p = TestReceiverEcef();
  const Lla lla = EcefToLla(p);
  const Eigen::Matrix3d R_ecef_enu = RotEnuFromEcef(lla.lat_rad, lla.lon_rad).transpose();
  // No Doppler: the drift of a leaving epoch is then also held by the clock factors alone.
  auto meas = [&](int clock_index, int k) { return RestingMeas(p, R_ecef_enu, clock_index, k, 0.0, false); };
  const TimeNs t0 = 5'000'000'000, dt = 100'000'000;
  // States at 0, 0.1, 0.2, 3.0 and 3.1 s; epochs at 0.02, 0.12 and 2.98 s (inside [state k,
  // state k + 1), the last one 2.86 s after epoch 1).
  const std::array<TimeNs, 5> t_state = {t0, t0 + dt, t0 + 2 * dt, t0 + 30 * dt, t0 + 31 * dt};
  auto epoch = [&](int k, bool gps) {
    GnssEpochResult r;
    r.has_fix = true;
    r.t_ns = k == 2 ? t_state[3] - dt / 5 : t_state[k] + dt / 5;
    for (int s = 0; s < 6 && gps; ++s) r.meas.push_back(meas(0, s));
    for (int s = 0; s < 4; ++s) r.meas.push_back(meas(1, s));
    return r;
  };
  GnssWindowOptions wo;
  wo.robust = false;
  GnssWindowProvider provider(wo);
  provider.Initialize(0.0, p, R_ecef_enu);
  provider.AddEpoch(epoch(0, true));
  provider.AddEpoch(epoch(1, false));  // GPS unseen: its clock only chained
  provider.AddEpoch(epoch(2, true));
  // Four states at rest at the local origin; slid by value as VIO does.
  std::array<std::array<double, 7>, 4> pose;
  std::array<std::array<double, 9>, 4> sb{};
  for (auto& q : pose) q = {0, 0, 0, 0, 0, 0, 1};
  auto window = [&](int first) {
    vio::WindowParameters w;
    w.num_states = 4;
    for (int i = 0; i < 4; ++i) {
      w.t_ns.push_back(t_state[first + i]);
      w.pose.push_back(pose[i].data());
      w.speed_bias.push_back(sb[i].data());
    }
    return w;
  };
  const vio::WindowParameters w1 = window(0);
  {
    ceres::Problem::Options po;
    po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    provider.AddToProblem(w1, &problem);  // initializes every epoch's clocks
  }
  // Marginalization 1: state 0 and epoch 0 leave.
  auto m1 = std::make_shared<vio::MarginalizationInfo>();
  provider.AddMarginalizationTerms(w1, vio::MarginalizationKind::kOldest, 0, m1.get());
  std::string why;
  ASSERT_TRUE(m1->Marginalize(&why)) << why;
  std::unordered_map<const double*, double*> shift;
  for (int i = 1; i < 4; ++i) {
    shift[pose[i].data()] = pose[i - 1].data();
    shift[sb[i].data()] = sb[i - 1].data();
  }
  const std::vector<double*> prior1 = m1->KeptBlocks(shift);
  provider.OnWindowSlid(vio::MarginalizationKind::kOldest, 0);
  // Provider blocks of the prior other than psi and the anchor: epoch 1's clocks and drift.
  const vio::WindowParameters w2 = window(1);
  const std::vector<double*> global = provider.CovarianceBlocks();  // anchor, psi
  ASSERT_EQ(global.size(), 2u);
  std::vector<const double*> epoch1_blocks;
  for (const double* b : prior1) {
    bool window_block = std::find(global.begin(), global.end(), b) != global.end();
    for (int i = 0; i < 4; ++i) window_block = window_block || b == pose[i].data() || b == sb[i].data();
    if (!window_block) epoch1_blocks.push_back(b);
  }
  ASSERT_GE(epoch1_blocks.size(), 3u) << "GPS clock, GLONASS clock and drift of epoch 1";
  // Marginalization 2 in VIO's order: the old prior's drop list first.
  std::vector<const double*> leaving = {pose[0].data(), sb[0].data()};
  provider.AppendMarginalizedBlocks(w2, vio::MarginalizationKind::kOldest, 0, &leaving);
  for (const double* b : epoch1_blocks)
    EXPECT_NE(std::find(leaving.begin(), leaving.end(), b), leaving.end()) << "epoch 1 block not listed as leaving";
  auto m2 = std::make_shared<vio::MarginalizationInfo>();
  std::vector<int> drop;
  for (size_t b = 0; b < prior1.size(); ++b)
    if (std::find(leaving.begin(), leaving.end(), prior1[b]) != leaving.end()) drop.push_back(static_cast<int>(b));
  m2->AddResidualBlock(vio::CreateMarginalizationFactor(m1), nullptr, prior1, drop);
  provider.AddMarginalizationTerms(w2, vio::MarginalizationKind::kOldest, 0, m2.get());
  ASSERT_TRUE(m2->Marginalize(&why)) << why;
  for (const double* b : epoch1_blocks) EXPECT_FALSE(m2->Keeps(b)) << "the new prior keeps a block of epoch 1";
}

}  // namespace
}  // namespace skygvins::fusion
