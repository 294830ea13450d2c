// First-estimate Jacobians (estimator/vio/first_estimates.h): a wrapped factor evaluates its
// residual at the current values and its Jacobians, in the current tangent, at the first estimates;
// the record follows the window's slide. The gauge consequence is tested in
// marginalization_gauge_test.cc (FirstEstimateJacobiansKeepYawFreeAfterTheStatesMove).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <array>
#include <memory>
#include <unordered_map>
#include <vector>

#include "estimator/vio/factors.h"
#include "estimator/vio/first_estimates.h"
#include "estimator/vio/preintegration.h"

namespace skygvins::vio {
namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

std::array<double, 7> Pose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  return {p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()};
}

ProjectionFactor* MakeProjection() {
  return new ProjectionFactor(Eigen::Vector3d(0.1, -0.05, 1.0), Eigen::Vector3d(0.12, -0.02, 1.0),
                              Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY())),
                              Eigen::Vector3d(0.1, 0.0, 0.05), 300.0);
}

// Residual and tangent Jacobians (ambient * plus-Jacobian at the evaluation point) of `cost`.
void Evaluate(const ceres::CostFunction& cost, const std::vector<const double*>& x, Eigen::Vector2d* r,
              std::vector<Eigen::MatrixXd>* Jt) {
  std::vector<RowMatrix> J = {RowMatrix(2, 7), RowMatrix(2, 7), RowMatrix(2, 1)};
  double* jp[3] = {J[0].data(), J[1].data(), J[2].data()};
  ASSERT_TRUE(cost.Evaluate(x.data(), r->data(), jp));
  Jt->clear();
  Jt->push_back(J[0] * PosePlusJacobian(x[0]));
  Jt->push_back(J[1] * PosePlusJacobian(x[1]));
  Jt->push_back(J[2]);
}

TEST(FirstEstimates, WrapReturnsTheCostItselfWhenNoBlockHasAFirstEstimate) {
  std::array<double, 7> a = Pose(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity()), b = a;
  double d = 0.2;
  FirstEstimates fej;
  std::array<double, 7> other = a;
  fej.Record(other.data(), other.data(), 7);
  ceres::CostFunction* cost = MakeProjection();
  ceres::CostFunction* wrapped = fej.Wrap(cost, {a.data(), b.data(), &d});
  EXPECT_EQ(wrapped, cost);
  delete wrapped;
}

TEST(FirstEstimates, ResidualAtCurrentValuesJacobiansAtFirstEstimates) {
  const std::array<double, 7> a0 =
      Pose(Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ())));
  std::array<double, 7> b = Pose(Eigen::Vector3d(1.0, 0.2, -0.1),
                                 Eigen::Quaterniond(Eigen::AngleAxisd(0.25, Eigen::Vector3d(0.1, 0.2, 1).normalized())));
  double d = 0.2;
  // The current value of block a has moved by 0.3 m and 0.1 rad from its first estimate.
  const Eigen::Quaterniond qa = Eigen::Quaterniond(a0[6], a0[3], a0[4], a0[5]) *
                                QuatExp(Eigen::Vector3d(0.05, -0.08, 0.03));
  std::array<double, 7> a = Pose(Eigen::Vector3d(0.3, 0.0, 0.0), qa);
  FirstEstimates fej;
  fej.Record(a.data(), a0.data(), 7);
  ASSERT_NE(fej.Find(a.data()), nullptr);
  std::unique_ptr<ceres::CostFunction> inner(MakeProjection());
  std::unique_ptr<ceres::CostFunction> wrapped(fej.Wrap(MakeProjection(), {a.data(), b.data(), &d}));
  Eigen::Vector2d r_w, r_cur, r_first;
  std::vector<Eigen::MatrixXd> J_w, J_cur, J_first;
  Evaluate(*wrapped, {a.data(), b.data(), &d}, &r_w, &J_w);
  Evaluate(*inner, {a.data(), b.data(), &d}, &r_cur, &J_cur);
  Evaluate(*inner, {a0.data(), b.data(), &d}, &r_first, &J_first);
  EXPECT_LT((r_w - r_cur).norm(), 1e-12);
  ASSERT_GT((r_cur - r_first).norm(), 1e-2);  // the move matters
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT((J_w[k] - J_first[k]).norm(), 1e-9 * J_first[k].norm()) << "block " << k;
    EXPECT_GT((J_cur[k] - J_first[k]).norm(), 1e-3 * J_first[k].norm()) << "block " << k;
  }
  // Without Jacobians requested only the residual is computed.
  const double* x[3] = {a.data(), b.data(), &d};
  Eigen::Vector2d r_only;
  ASSERT_TRUE(wrapped->Evaluate(x, r_only.data(), nullptr));
  EXPECT_LT((r_only - r_cur).norm(), 1e-12);
}

TEST(FirstEstimates, KeepsTheFirstValueAndFollowsTheSlide) {
  std::array<std::array<double, 9>, 3> slot{};
  for (int i = 0; i < 3; ++i) slot[i].fill(i + 1.0);
  FirstEstimates fej;
  fej.Record(slot[0].data(), slot[0].data(), 9);
  fej.Record(slot[1].data(), slot[1].data(), 9);
  const std::array<double, 9> later = {};
  fej.Record(slot[1].data(), later.data(), 9);  // already recorded: kept
  EXPECT_EQ(fej.Find(slot[1].data())[0], 2.0);
  // The oldest leaves; slots 1, 2 move to 0, 1.
  fej.Slide({slot[0].data()}, {{slot[1].data(), slot[0].data()}, {slot[2].data(), slot[1].data()}});
  EXPECT_EQ(fej.size(), 1);
  ASSERT_NE(fej.Find(slot[0].data()), nullptr);
  EXPECT_EQ(fej.Find(slot[0].data())[0], 2.0);
  EXPECT_EQ(fej.Find(slot[1].data()), nullptr);
  fej.Clear();
  EXPECT_EQ(fej.size(), 0);
}

TEST(FirstEstimates, RelinearizesOnlyBlocksThatMovedBeyondTheLimit) {
  const std::array<double, 7> x0 = Pose(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity());
  std::array<double, 7> pose = x0;
  std::array<double, 9> sb{}, sb0{};
  FirstEstimates fej;
  fej.Record(pose.data(), x0.data(), 7);
  fej.Record(sb.data(), sb0.data(), 9);
  const double limit = 0.01;  // rad
  const auto near = Pose(Eigen::Vector3d(5, 0, 0), Eigen::Quaterniond(Eigen::AngleAxisd(0.009, Eigen::Vector3d::UnitX())));
  EXPECT_FALSE(fej.RelinearizeIfFar(pose.data(), near.data(), 7, limit, 0.1));
  EXPECT_EQ(fej.Find(pose.data())[6], 1.0);
  const auto far = Pose(Eigen::Vector3d::Zero(), Eigen::Quaterniond(Eigen::AngleAxisd(0.011, Eigen::Vector3d::UnitX())));
  EXPECT_TRUE(fej.RelinearizeIfFar(pose.data(), far.data(), 7, limit, 0.1));
  EXPECT_EQ(fej.Find(pose.data())[3], far[3]);
  std::array<double, 9> moved{};
  moved[1] = 0.09;
  EXPECT_FALSE(fej.RelinearizeIfFar(sb.data(), moved.data(), 9, limit, 0.1));
  moved[1] = 0.11;
  EXPECT_FALSE(fej.RelinearizeIfFar(sb.data(), moved.data(), 9, limit, 0.0)) << "0 = never";
  EXPECT_TRUE(fej.RelinearizeIfFar(sb.data(), moved.data(), 9, limit, 0.1));
  EXPECT_EQ(fej.Find(sb.data())[1], 0.11);
  std::array<double, 9> unknown{};
  EXPECT_FALSE(fej.RelinearizeIfFar(unknown.data(), moved.data(), 9, limit, 0.1));
  EXPECT_EQ(fej.Find(unknown.data()), nullptr);
}

}  // namespace
}  // namespace skygvins::vio
