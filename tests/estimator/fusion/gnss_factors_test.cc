// Analytic Jacobians of the GNSS factors against central differences in the tangent space
// (pose: p + dp, q (x) Exp(dtheta)) at random states.
#include "estimator/fusion/gnss_factors.h"

#include <functional>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "tests/estimator/fusion/synthetic_gnss.h"

namespace skygvins::fusion {
namespace {

struct Block {
  std::vector<double> x;
  bool pose = false;
  int tangent() const { return pose ? 6 : static_cast<int>(x.size()); }
};

void PlusTangent(const Block& b, int k, double h, std::vector<double>* out) {
  *out = b.x;
  if (!b.pose || k < 3) {
    (*out)[k] += h;
    return;
  }
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  d(k - 3) = h;
  Eigen::Quaterniond q(b.x[6], b.x[3], b.x[4], b.x[5]);
  const Eigen::Quaterniond qn = (q * Eigen::Quaterniond(Eigen::AngleAxisd(d.norm(), d.normalized()))).normalized();
  (*out)[3] = qn.x();
  (*out)[4] = qn.y();
  (*out)[5] = qn.z();
  (*out)[6] = qn.w();
}

// Checks analytic (ambient x PlusJacobian) against numeric tangent Jacobians for every block.
void CheckJacobians(const ceres::CostFunction& f, std::vector<Block> blocks, const std::vector<double>& steps) {
  const size_t n = blocks.size();
  std::vector<const double*> ptrs(n);
  for (size_t i = 0; i < n; ++i) ptrs[i] = blocks[i].x.data();
  double r0 = 0.0;
  std::vector<std::vector<double>> J(n);
  std::vector<double*> jptr(n);
  for (size_t i = 0; i < n; ++i) {
    J[i].assign(blocks[i].x.size(), 0.0);
    jptr[i] = J[i].data();
  }
  ASSERT_TRUE(f.Evaluate(ptrs.data(), &r0, jptr.data()));
  for (size_t i = 0; i < n; ++i) {
    Eigen::VectorXd jt(blocks[i].tangent());
    if (blocks[i].pose) {
      Eigen::Matrix<double, 7, 6> M = Eigen::Matrix<double, 7, 6>::Zero();
      M.topLeftCorner<3, 3>().setIdentity();
      M.block<4, 3>(3, 3) = QuaternionPlusJacobian(blocks[i].x.data() + 3);
      jt = (Eigen::Map<Eigen::Matrix<double, 1, 7>>(J[i].data()) * M).transpose();
    } else {
      jt = Eigen::Map<Eigen::VectorXd>(J[i].data(), J[i].size());
    }
    for (int k = 0; k < blocks[i].tangent(); ++k) {
      const double h = steps[i];
      std::vector<double> xp, xm;
      PlusTangent(blocks[i], k, h, &xp);
      PlusTangent(blocks[i], k, -h, &xm);
      double rp = 0.0, rm = 0.0;
      std::vector<const double*> pp = ptrs, pm = ptrs;
      pp[i] = xp.data();
      pm[i] = xm.data();
      ASSERT_TRUE(f.Evaluate(pp.data(), &rp, nullptr));
      ASSERT_TRUE(f.Evaluate(pm.data(), &rm, nullptr));
      const double num = (rp - rm) / (2.0 * h);
      EXPECT_NEAR(jt(k), num, 1e-4 + 2e-3 * std::abs(num)) << "block " << i << " tangent " << k;
    }
  }
}

std::vector<double> RandomPose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Quaterniond q(u(rng), u(rng), u(rng), u(rng));
  q.normalize();
  return {50 * u(rng), 50 * u(rng), 5 * u(rng), q.x(), q.y(), q.z(), q.w()};
}

GnssMeasurement RandomMeasurement(std::mt19937& rng, const Eigen::Vector3d& rcv) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  GnssMeasurement m;
  const Eigen::Vector3d up = rcv.normalized();
  Eigen::Vector3d dir = (up + 0.6 * Eigen::Vector3d(u(rng), u(rng), u(rng))).normalized();
  m.sat_p_ecef = rcv + 2.1e7 * dir;
  m.sat_v_ecef = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 3000.0;
  m.pseudorange_m = 2.1e7 + 3000.0 + 5.0 * u(rng);
  m.pr_sigma_m = 0.8;
  m.has_doppler = true;
  m.range_rate_mps = 300.0 * u(rng);
  m.rr_sigma_mps = 0.05;
  return m;
}

// The antenna of a turning body moves at v + R (omega x lever): at rest, yawing at 1 rad/s with the
// antenna 1 m ahead (body x), it moves 1 m/s along body y, and the Doppler factor must expect that
// range rate (the simulator's, and a real receiver's).
TEST(GnssFactors, DopplerSeesTheLeverArmVelocityOfATurn) {
  const Eigen::Vector3d anchor = testing::TestReceiverEcef();
  const Lla a = EcefToLla(anchor);
  const Eigen::Matrix3d R_ecef_enu = RotEnuFromEcef(a.lat_rad, a.lon_rad).transpose();
  std::mt19937 rng(7);
  GnssMeasurement m = RandomMeasurement(rng, anchor);
  m.omega_b = Eigen::Vector3d(0.0, 0.0, 1.0);
  const Eigen::Vector3d lever(1.0, 0.0, 0.0);
  const Eigen::Vector3d p_ant = anchor + R_ecef_enu * lever;  // psi = 0, pose at the origin
  const Eigen::Vector3d u = (m.sat_p_ecef - p_ant).normalized();
  const double ddt = 2.0;
  m.range_rate_mps = u.dot(m.sat_v_ecef - R_ecef_enu * Eigen::Vector3d(0.0, 1.0, 0.0)) + ddt;
  std::vector<double> pose = {0, 0, 0, 0, 0, 0, 1}, sb(9, 0.0), psi = {0.0}, drift = {ddt};
  std::vector<double> anc = {anchor.x(), anchor.y(), anchor.z()};
  const double* x[7] = {pose.data(), sb.data(), pose.data(), sb.data(), psi.data(), anc.data(), drift.data()};
  double r = 0.0;
  ASSERT_TRUE(DopplerFactor(m, 0.3, lever, R_ecef_enu).Evaluate(x, &r, nullptr));
  EXPECT_NEAR(r * m.rr_sigma_mps, 0.0, 1e-6);
  m.omega_b.setZero();  // without the turn the same range rate is 1 m/s x |u_y| off
  ASSERT_TRUE(DopplerFactor(m, 0.3, lever, R_ecef_enu).Evaluate(x, &r, nullptr));
  EXPECT_NEAR(std::abs(r * m.rr_sigma_mps), std::abs(u.dot(R_ecef_enu * Eigen::Vector3d::UnitY())), 1e-6);
}

class GnssFactorJacobian : public ::testing::TestWithParam<int> {};

TEST_P(GnssFactorJacobian, PseudorangeMatchesNumeric) {
  std::mt19937 rng(100 + GetParam());
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d anchor = testing::TestReceiverEcef() + Eigen::Vector3d(u(rng), u(rng), u(rng)) * 10.0;
  const Lla a = EcefToLla(anchor);
  const Eigen::Matrix3d R_ecef_enu = RotEnuFromEcef(a.lat_rad, a.lon_rad).transpose();
  const GnssMeasurement m = RandomMeasurement(rng, anchor);
  const double tau = 0.5 * (u(rng) + 1.0);
  const Eigen::Vector3d lever(1.5 * u(rng), 1.5 * u(rng), 1.0 + u(rng));
  PseudorangeFactor f(m, tau, lever, R_ecef_enu);
  std::vector<Block> b = {{RandomPose(rng), true},
                          {RandomPose(rng), true},
                          {{kPi * u(rng)}, false},
                          {{anchor.x(), anchor.y(), anchor.z()}, false},
                          {{3000.0 + u(rng)}, false}};
  CheckJacobians(f, b, {1e-3, 1e-3, 1e-5, 1e-3, 1e-3});
}

TEST_P(GnssFactorJacobian, DopplerMatchesNumeric) {
  std::mt19937 rng(200 + GetParam());
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d anchor = testing::TestReceiverEcef();
  const Lla a = EcefToLla(anchor);
  const Eigen::Matrix3d R_ecef_enu = RotEnuFromEcef(a.lat_rad, a.lon_rad).transpose();
  GnssMeasurement m = RandomMeasurement(rng, anchor);
  m.omega_b = Eigen::Vector3d(u(rng), u(rng), u(rng));  // a turn: the lever arm's velocity enters
  const double tau = 0.5 * (u(rng) + 1.0);
  const Eigen::Vector3d lever(1.5 * u(rng), 1.5 * u(rng), 1.0 + u(rng));
  DopplerFactor f(m, tau, lever, R_ecef_enu);
  auto sb = [&]() {
    std::vector<double> v(9);
    for (double& x : v) x = 3.0 * u(rng);
    return v;
  };
  std::vector<Block> b = {{RandomPose(rng), true}, {sb(), false}, {RandomPose(rng), true}, {sb(), false},
                          {{kPi * u(rng)}, false}, {{anchor.x(), anchor.y(), anchor.z()}, false},
                          {{0.3 * u(rng)}, false}};
  CheckJacobians(f, b, {1e-2, 1e-4, 1e-2, 1e-4, 1e-5, 1.0, 1e-4});
}

INSTANTIATE_TEST_SUITE_P(RandomStates, GnssFactorJacobian, ::testing::Range(0, 5));

TEST(ClockFactors, JacobiansMatchNumeric) {
  ClockBiasDriftFactor c(0.1, 0.5);
  std::vector<Block> b = {{{100.0}, false}, {{100.3}, false}, {{2.0}, false}, {{2.5}, false}};
  CheckJacobians(c, b, {1e-3, 1e-3, 1e-3, 1e-3});
  ClockDriftSmoothnessFactor s(0.1, 0.1);
  CheckJacobians(s, {{{2.0}, false}, {{2.4}, false}}, {1e-3, 1e-3});
  double r = 0.0;
  const double x0 = 100.0, x1 = 100.0 + 0.5 * (2.0 + 2.0) * 0.1, d0 = 2.0, d1 = 2.0;
  const double* p[] = {&x0, &x1, &d0, &d1};
  ASSERT_TRUE(c.Evaluate(p, &r, nullptr));
  EXPECT_NEAR(r, 0.0, 1e-12);  // a consistent clock has zero residual
}

TEST(PseudorangeFactor, ZeroResidualAtTruth) {
  // Receiver at the anchor + R Rz(psi) p_w: the residual of an exact pseudorange is zero.
  const Eigen::Vector3d anchor = testing::TestReceiverEcef();
  const Lla a = EcefToLla(anchor);
  const Eigen::Matrix3d R_ecef_enu = RotEnuFromEcef(a.lat_rad, a.lon_rad).transpose();
  const double psi = 0.7;
  const Eigen::Vector3d p_w(10.0, -4.0, 1.0);
  const Eigen::Vector3d p_e = anchor + R_ecef_enu * Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()) * p_w;
  GnssMeasurement m;
  m.sat_p_ecef = p_e + Eigen::Vector3d(1.0e7, 1.2e7, 1.5e7);
  m.pseudorange_m = (m.sat_p_ecef - p_e).norm() + 1234.0;
  m.pr_sigma_m = 1.0;
  PseudorangeFactor f(m, 0.25, Eigen::Vector3d::Zero(), R_ecef_enu);
  const double pose[7] = {p_w.x(), p_w.y(), p_w.z(), 0, 0, 0, 1};
  const double yaw = psi, clk = 1234.0;
  const double* x[] = {pose, pose, &yaw, anchor.data(), &clk};
  double r = 1.0;
  ASSERT_TRUE(f.Evaluate(x, &r, nullptr));
  EXPECT_NEAR(r, 0.0, 1e-6);
}

}  // namespace
}  // namespace skygvins::fusion
