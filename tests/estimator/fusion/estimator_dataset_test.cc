// The Estimator facade on the simulator's fixture datasets (SIM_DATA: 60 s, seed 1, sky 1 Hz,
// GNSS 10 Hz, camera 10 Hz): VIO through the facade, GNSS-VI yaw and anchor recovery, the sky
// mask's NLOS verdicts never reaching a residual, and a GNSS outage with re-anchoring.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "estimator/common/constants.h"
#include "tests/estimator/fusion/dataset_feed.h"

namespace skygvins::fusion {
namespace {

using testing::EpochView;
using testing::FeedConfig;
using testing::FeedDataset;
using testing::FeedResult;
using testing::FixtureDir;
using testing::OptionsFor;
using testing::TruthAt;

bool Load(const std::string& scenario, dataset::Dataset* ds) {
  std::string why;
  return dataset::LoadDataset(FixtureDir(scenario), ds, &why);
}

double Yaw(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d x = q * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

Eigen::Vector3d AnchorEcef(const dataset::DatasetInfo& info) {
  return LlaToEcef({info.anchor_lat_deg * kDegToRad, info.anchor_lon_deg * kDegToRad, info.anchor_height_m});
}

#define LOAD_OR_SKIP(name, ds)                                                        \
  dataset::Dataset ds;                                                                \
  if (!Load(name, &ds)) GTEST_SKIP() << "fixture " << FixtureDir(name) << " missing (SIM_DATA)"

TEST(EstimatorDataset, VioModeGivesLocalPosesThroughTheFacade) {
  LOAD_OR_SKIP("street01", ds);
  FeedConfig cfg;
  cfg.max_seconds = 30;
  const FeedResult r = FeedDataset(ds, OptionsFor(ds.info, "vio"), cfg);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.final_snapshot.state, EstimatorState::kVio) << r.final_snapshot.state_reason;
  int valid = 0;
  for (const PoseEstimate& p : r.poses) valid += p.valid ? 1 : 0;
  EXPECT_GT(valid, 150);  // 10 Hz camera, initialized within the first seconds
  // Local poses: after removing the initial offset, the path length matches truth within 5 %.
  double len_est = 0, len_gt = 0;
  const PoseEstimate* prev = nullptr;
  dataset::StampedPose g0, g1;
  for (const PoseEstimate& p : r.poses) {
    if (!p.valid) continue;
    if (prev && TruthAt(ds.groundtruth, prev->t_ns, &g0) && TruthAt(ds.groundtruth, p.t_ns, &g1)) {
      len_est += (p.p_w - prev->p_w).norm();
      len_gt += (g1.p - g0.p).norm();
    }
    prev = &p;
  }
  ASSERT_GT(len_gt, 50.0);
  EXPECT_NEAR(len_est / len_gt, 1.0, 0.05);
}

TEST(EstimatorDataset, GvinsRecoversYawOffsetAndAnchor) {
  LOAD_OR_SKIP("bridge01", ds);  // open sky: GNSS errors are noise, not NLOS
  const FeedResult r = FeedDataset(ds, OptionsFor(ds.info, "gvins"), FeedConfig{});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.final_snapshot.state, EstimatorState::kGnssVio) << r.final_snapshot.state_reason;
  const Eigen::Vector3d anchor = AnchorEcef(ds.info);
  const Lla a = EcefToLla(anchor);
  const Eigen::Matrix3d R_enu_ecef = RotEnuFromEcef(a.lat_rad, a.lon_rad);
  int n = 0;
  double max_yaw_err = 0, sum_pos2 = 0, max_anchor_err = 0, sum_var = 0;
  for (const PoseEstimate& p : r.poses) {
    if (!p.global_valid || !p.valid || NsToSec(p.t_ns - r.t0) < 20.0) continue;
    dataset::StampedPose g;
    if (!TruthAt(ds.groundtruth, p.t_ns, &g)) continue;
    ++n;
    // Yaw offset psi: truth yaw in ENU minus the estimator's yaw in its local world frame.
    const double psi_truth = Yaw(g.q) - Yaw(p.q_w_b);
    max_yaw_err = std::max(max_yaw_err, std::abs(std::remainder(p.yaw_offset_rad - psi_truth, 2 * kPi)));
    // Anchor: origin of the local world frame in ENU implied by the truth and the estimated psi.
    const Eigen::Vector3d anchor_truth_enu =
        g.p - Eigen::AngleAxisd(p.yaw_offset_rad, Eigen::Vector3d::UnitZ()) * p.p_w;
    const Eigen::Vector3d anchor_est_enu = R_enu_ecef * (p.anchor_ecef - anchor);
    max_anchor_err = std::max(max_anchor_err, (anchor_est_enu - anchor_truth_enu).head<2>().norm());
    sum_pos2 += (R_enu_ecef * (p.p_ecef - anchor) - g.p).squaredNorm();
    sum_var += p.cov_p_enu.trace();
    // The global outputs describe one point: LLA is p_ecef, p_enu is p_ecef in the ENU frame at
    // the published (estimated, moving) anchor, and the anchor itself is where p_w = 0 maps.
    const Lla a_est = EcefToLla(p.anchor_ecef);
    const Eigen::Matrix3d R_est = RotEnuFromEcef(a_est.lat_rad, a_est.lon_rad);
    EXPECT_LT((LlaToEcef(p.lla) - p.p_ecef).norm(), 1e-3);
    EXPECT_LT((p.anchor_ecef + R_est.transpose() * p.p_enu - p.p_ecef).norm(), 1e-3);
    EXPECT_LT((R_est * (p.p_ecef - p.anchor_ecef) -
               Eigen::AngleAxisd(p.yaw_offset_rad, Eigen::Vector3d::UnitZ()) * p.p_w).norm(), 0.01);
    EXPECT_LT(p.q_enu_b.angularDistance(Eigen::AngleAxisd(p.yaw_offset_rad, Eigen::Vector3d::UnitZ()) * p.q_w_b), 1e-6);
    EXPECT_TRUE(p.cov_p_enu.isApprox(p.cov_p_enu.transpose(), 1e-9));
    EXPECT_GT(p.cov_p_enu.diagonal().minCoeff(), 0.0);
  }
  ASSERT_GT(n, 200);
  EXPECT_LT(max_yaw_err * kRadToDeg, 3.0);
  EXPECT_LT(max_anchor_err, 3.0);
  EXPECT_LT(std::sqrt(sum_pos2 / n), 2.0);
  // The reported covariance describes the error to within a factor of a few: the window's
  // marginal (about 2-4x optimistic in sigma on 360 s runs, bench/table3/README.md), not the
  // single-epoch fix's metres (which was 10-100x pessimistic).
  const double ratio = std::sqrt(sum_pos2 / sum_var);
  std::printf("bridge01 gvins, 20-60 s: position error RMS %.3f m, reported sigma RMS %.3f m\n",
              std::sqrt(sum_pos2 / n), std::sqrt(sum_var / n));
  EXPECT_GT(ratio, 0.3) << "reported sigma far larger than the error";
  EXPECT_LT(ratio, 8.0) << "reported sigma far smaller than the error";
}

TEST(EstimatorDataset, TightWindowStartsWithEveryEpochItsKeyframesSpan) {
  // When the GNSS-VI alignment hands over to the window, the epochs received before it that the
  // window's keyframes still span go in with it (10 Hz GNSS: tens of epochs). The old code gave
  // the first solves only the newest epoch: on street02 seed 2 the height then jumped from 0.03 m
  // (the Doppler-smoothed fix) to 1.0 m and took 3 s to come back.
  LOAD_OR_SKIP("bridge01", ds);
  const FeedResult r = FeedDataset(ds, OptionsFor(ds.info, "gvins"), FeedConfig{});
  ASSERT_TRUE(r.ok) << r.error;
  const EpochView* first = nullptr;
  for (const EpochView& v : r.views)
    if (v.after_frame && v.state == EstimatorState::kGnssVio && v.window_gnss_epochs >= 0) {
      first = &v;
      break;
    }
  ASSERT_NE(first, nullptr) << "never fused tightly";
  std::printf("first tight solve at %.2f s: %d GNSS epochs in the window\n", NsToSec(first->t_ns - r.t0),
              first->window_gnss_epochs);
  EXPECT_GE(first->window_gnss_epochs, 10) << "at " << NsToSec(first->t_ns - r.t0) << " s";
}

TEST(EstimatorDataset, ResultDoesNotDependOnHeapLayout) {
  // The same input must give the same output to the last bit, wherever the allocator puts the
  // window's blocks: Ceres orders a shared elimination group by address, and the window is
  // sensitive enough that a different rounding became a different trajectory (0.61-2.75 m ATE on
  // one binary). Run twice, the second time with the heap shuffled by blocks that stay alive.
  LOAD_OR_SKIP("street02", ds);
  FeedConfig cfg;
  cfg.max_seconds = 25.0;
  const EstimatorOptions opt = OptionsFor(ds.info, "gvins");
  const FeedResult a = FeedDataset(ds, opt, cfg);
  ASSERT_TRUE(a.ok) << a.error;
  std::vector<std::vector<char>> shuffle;
  for (int i = 0; i < 3000; ++i) shuffle.emplace_back(16 + (i * 7919) % 4000);
  for (size_t i = 0; i < shuffle.size(); i += 2) shuffle[i].clear(), shuffle[i].shrink_to_fit();
  const FeedResult b = FeedDataset(ds, opt, cfg);
  ASSERT_TRUE(b.ok) << b.error;
  ASSERT_EQ(a.poses.size(), b.poses.size());
  int global = 0;
  for (size_t i = 0; i < a.poses.size(); ++i) {
    ASSERT_EQ(a.poses[i].t_ns, b.poses[i].t_ns);
    ASSERT_EQ(a.poses[i].global_valid, b.poses[i].global_valid) << "pose " << i;
    global += a.poses[i].global_valid;
    // Bitwise: any difference here grows into metres over a long run.
    const std::string where =
        "pose " + std::to_string(i) + " at " + std::to_string(NsToSec(a.poses[i].t_ns - a.t0)) + " s";
    ASSERT_EQ(a.poses[i].p_w, b.poses[i].p_w) << where;
    ASSERT_EQ(a.poses[i].p_ecef, b.poses[i].p_ecef) << where;
  }
  EXPECT_GT(global, 50);  // the GNSS window (anchor, clocks) was part of the solves
}

TEST(EstimatorDataset, NlosSatelliteNeverContributesAResidual) {
  LOAD_OR_SKIP("street01", ds);
  const FeedResult r = FeedDataset(ds, OptionsFor(ds.info, "skygvins-otsu"), FeedConfig{});
  ASSERT_TRUE(r.ok) << r.error;
  int nlos = 0, used_with_residual = 0, epochs = 0;
  for (const testing::EpochView& v : r.views) {
    if (v.sats.empty()) continue;
    ++epochs;
    for (const SatelliteRecord& s : v.sats) {
      if (s.verdict == SkyVerdict::kNlos) {
        ++nlos;
        EXPECT_FALSE(s.used) << s.id.ToString() << " at " << v.sats_t_ns;
        EXPECT_EQ(s.reason, SatReason::kNlos) << s.id.ToString();
        EXPECT_FALSE(s.has_residual) << s.id.ToString() << " at " << v.sats_t_ns;
      }
      if (s.used && s.has_residual) ++used_with_residual;
    }
  }
  EXPECT_GT(epochs, 100);
  EXPECT_GT(nlos, 100);              // street01 is a canyon: the mask must call some satellites NLOS
  EXPECT_GT(used_with_residual, 500);  // and the LOS ones are fused
  EXPECT_EQ(r.final_snapshot.state, EstimatorState::kGnssVio) << r.final_snapshot.state_reason;
  // The GNSS window never left the VIO prior pointing at a block it had freed.
  EXPECT_EQ(testing::HealthValue(r.final_snapshot, "estimator", "stale_priors_dropped"), 0.0);
}

// The simulator's label (LOS / NLOS / BLOCKED) of every satellite and epoch (gnss_truth.csv).
std::map<std::pair<TimeNs, std::string>, std::string> ReadLabels(const std::string& path) {
  std::map<std::pair<TimeNs, std::string>, std::string> labels;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string t, sat, label;
    std::getline(ss, t, ',');
    std::getline(ss, sat, ',');
    std::getline(ss, label, ',');
    labels[{std::stoll(t), sat}] = label;
  }
  return labels;
}

TEST(EstimatorDataset, InnovationTestDropsMostlyNlosSatellitesTheMaskLetThrough) {
  // street02 with the local-threshold mask, which calls many NLOS satellites sky: the window's
  // innovation test must catch them (NLOS share among its exclusions far above that among the
  // used satellites), and an excluded satellite is never used. Off: nothing excluded.
  LOAD_OR_SKIP("street02", ds);
  const auto labels = ReadLabels(FixtureDir("street02") + "/gnss_truth.csv");
  ASSERT_FALSE(labels.empty());
  EstimatorOptions o = OptionsFor(ds.info, "skygvins-local");
  o.gnss.innovation_gate_sigma = 0.0;
  const FeedResult off = FeedDataset(ds, o, FeedConfig{});
  ASSERT_TRUE(off.ok) << off.error;
  o.gnss.innovation_gate_sigma = 3.0;
  const FeedResult on = FeedDataset(ds, o, FeedConfig{});
  ASSERT_TRUE(on.ok) << on.error;
  int off_excluded = 0;
  for (const EpochView& v : off.views)
    for (const SatelliteRecord& s : v.sats) off_excluded += s.reason == SatReason::kInnovation;
  EXPECT_EQ(off_excluded, 0);
  int excluded = 0, excluded_nlos = 0, used = 0, used_nlos = 0;
  for (const EpochView& v : on.views)
    for (const SatelliteRecord& s : v.sats) {
      const auto it = labels.find({v.sats_t_ns, s.id.ToString()});
      const bool nlos = it != labels.end() && it->second == "NLOS";
      if (s.reason == SatReason::kInnovation) {
        ++excluded;
        excluded_nlos += nlos;
        EXPECT_FALSE(s.used) << s.id.ToString() << " at " << v.sats_t_ns;
        EXPECT_NE(s.verdict_reason.find("innovation"), std::string::npos) << s.verdict_reason;
      } else if (s.used) {
        ++used;
        used_nlos += nlos;
      }
    }
  std::printf("innovation test: %d excluded (%d NLOS), %d used (%d NLOS)\n", excluded, excluded_nlos, used, used_nlos);
  ASSERT_GT(excluded, 20);
  ASSERT_GT(used, 500);
  EXPECT_GT(static_cast<double>(excluded_nlos) / excluded, 2.0 * used_nlos / used);
}

TEST(EstimatorDataset, GnssOutageDegradesThenReanchorsWithoutJump) {
  LOAD_OR_SKIP("street01", ds);
  FeedConfig cfg;
  cfg.outage_t0 = 25.0;
  cfg.outage_t1 = 45.0;
  const FeedResult r = FeedDataset(ds, OptionsFor(ds.info, "skygvins-otsu"), cfg);
  ASSERT_TRUE(r.ok) << r.error;
  bool fused_before = false, degraded_during = false;
  double back_at = -1;
  for (const testing::EpochView& v : r.views) {
    const double t = NsToSec(v.t_ns - r.t0);
    if (t > 20 && t < 25) fused_before = fused_before || v.state == EstimatorState::kGnssVio;
    if (t > 30 && t < 45 && v.state == EstimatorState::kDegraded) degraded_during = true;
    if (t > 30 && t < 45) {
      EXPECT_NE(v.state, EstimatorState::kGnssVio) << t << " s: " << v.reason;
    }
    if (t >= 45 && back_at < 0 && v.state == EstimatorState::kGnssVio) back_at = t;
  }
  EXPECT_TRUE(fused_before);
  EXPECT_TRUE(degraded_during);
  ASSERT_GE(back_at, 45.0);
  EXPECT_LE(back_at - 45.0, 1.0 + 1e-6);  // within 10 epochs of 10 Hz GNSS
  // No jump beyond 3 sigma: consecutive global positions differ by their velocity-predicted motion
  // within three times the claimed standard deviation.
  const Eigen::Vector3d anchor = AnchorEcef(ds.info);
  const Lla a = EcefToLla(anchor);
  const Eigen::Matrix3d R_enu_ecef = RotEnuFromEcef(a.lat_rad, a.lon_rad);
  const PoseEstimate* prev = nullptr;
  double worst = 0;
  for (const PoseEstimate& p : r.poses) {
    if (!p.global_valid) continue;
    if (prev && NsToSec(p.t_ns - r.t0) > 44 && NsToSec(p.t_ns - r.t0) < 50) {
      const double dt = NsToSec(p.t_ns - prev->t_ns);
      const Eigen::Vector3d jump = R_enu_ecef * (p.p_ecef - prev->p_ecef) - prev->v_enu * dt;
      const double sigma = std::sqrt(prev->cov_p_enu.trace());
      worst = std::max(worst, jump.norm() / sigma);
    }
    prev = &p;
  }
  EXPECT_LT(worst, 3.0);
}

}  // namespace
}  // namespace skygvins::fusion
