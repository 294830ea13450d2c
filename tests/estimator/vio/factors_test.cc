#include "estimator/vio/factors.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <memory>
#include <random>

#include "estimator/vio/marginalization.h"
#include "tests/estimator/vio/synthetic_scene.h"

namespace skygvins::vio {
namespace {

using testing::SyntheticScene;

std::array<double, 7> RandomPose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Quaterniond q = QuatExp(Eigen::Vector3d(3 * u(rng), 3 * u(rng), 3 * u(rng)));
  return {5 * u(rng), 5 * u(rng), 5 * u(rng), q.x(), q.y(), q.z(), q.w()};
}

// δ ↦ r(x ⊞ δ): the cost function seen in the tangent spaces of its blocks, so Ceres'
// numeric differentiation (Ridders) gives the reference tangent Jacobians.
struct TangentCost {
  const ceres::CostFunction* cost;
  std::vector<const ceres::Manifold*> manifolds;
  std::vector<std::vector<double>> x;
  bool operator()(double const* const* delta, double* residuals) const {
    std::vector<std::vector<double>> xp = x;
    std::vector<const double*> ptrs;
    for (size_t b = 0; b < x.size(); ++b) {
      if (manifolds[b]) manifolds[b]->Plus(x[b].data(), delta[b], xp[b].data());
      else for (size_t k = 0; k < x[b].size(); ++k) xp[b][k] = x[b][k] + delta[b][k];
      ptrs.push_back(xp[b].data());
    }
    return cost->Evaluate(ptrs.data(), residuals, nullptr);
  }
};

// Analytic (or autodiff) Jacobians mapped to the tangent spaces must match Ceres' numeric
// tangent Jacobians to `precision` relative to each block's largest entry.
void ExpectJacobiansMatch(const ceres::CostFunction& cost, const std::vector<const ceres::Manifold*>& m,
                          const std::vector<double*>& params, double precision) {
  const auto& sizes = cost.parameter_block_sizes();
  const int nr = cost.num_residuals();
  auto* functor = new TangentCost{&cost, m, {}};
  for (size_t b = 0; b < params.size(); ++b) functor->x.emplace_back(params[b], params[b] + sizes[b]);
  ceres::DynamicNumericDiffCostFunction<TangentCost, ceres::RIDDERS> numeric(functor);
  std::vector<std::vector<double>> zeros;
  for (size_t b = 0; b < params.size(); ++b) {
    const int ts = m[b] ? m[b]->TangentSize() : sizes[b];
    numeric.AddParameterBlock(ts);
    zeros.emplace_back(ts, 0.0);
  }
  numeric.SetNumResiduals(nr);
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> Jn(params.size()), Ja(params.size());
  std::vector<double*> jn, ja;
  std::vector<const double*> zp;
  for (size_t b = 0; b < params.size(); ++b) {
    Jn[b].resize(nr, zeros[b].size());
    Ja[b].resize(nr, sizes[b]);
    jn.push_back(Jn[b].data());
    ja.push_back(Ja[b].data());
    zp.push_back(zeros[b].data());
  }
  std::vector<double> rn(nr), ra(nr);
  ASSERT_TRUE(numeric.Evaluate(zp.data(), rn.data(), jn.data()));
  ASSERT_TRUE(cost.Evaluate(params.data(), ra.data(), ja.data()));
  for (size_t b = 0; b < params.size(); ++b) {
    Eigen::MatrixXd Jt = Ja[b];
    if (m[b]) {
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> P(sizes[b], m[b]->TangentSize());
      m[b]->PlusJacobian(params[b], P.data());
      Jt = Ja[b] * P;
    }
    const double scale = std::max(Jn[b].cwiseAbs().maxCoeff(), 1e-9);
    const double err = (Jt - Eigen::MatrixXd(Jn[b])).cwiseAbs().maxCoeff();
    EXPECT_LT(err / scale, precision) << "block " << b << " max |J| " << scale << "\nanalytic\n" << Jt
                                      << "\nnumeric\n" << Jn[b];
    EXPECT_GT(scale, 1e-6) << "block " << b << " has an all-zero Jacobian: nothing was checked";
  }
}

TEST(Factors, PoseManifoldPlusMinusRoundTrip) {
  std::mt19937 rng(1);
  PoseManifold m;
  for (int k = 0; k < 20; ++k) {
    const auto x = RandomPose(rng);
    const double d[6] = {0.3, -0.2, 0.1, 0.2, -0.1, 0.3};
    double y[7], back[6];
    m.Plus(x.data(), d, y);
    m.Minus(y, x.data(), back);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(back[i], d[i], 1e-12);
  }
}

TEST(Factors, ImuFactorJacobiansMatchNumeric) {
  const SyntheticScene scene;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ImuNoise noise;
  const ImuSample s0 = scene.Imu(1.0);
  Preintegration pre(s0.acc_b, s0.gyr_b, Eigen::Vector3d(0.02, 0.01, -0.03),
                     Eigen::Vector3d(0.001, -0.002, 0.003), noise);
  for (int k = 1; k <= 20; ++k) {
    const ImuSample s = scene.Imu(1.0 + k * 0.005);
    pre.Push(0.005, s.acc_b, s.gyr_b);
  }
  std::unique_ptr<ceres::CostFunction> cost(CreateImuFactor(&pre));
  PoseManifold pm;
  const std::vector<const ceres::Manifold*> manifolds = {&pm, nullptr, &pm, nullptr};
  for (int trial = 0; trial < 10; ++trial) {
    // State j predicted from a random state i, then both perturbed (rotations up to ~0.3
    // rad): random but away from the 180-degree branch cut of the rotation residual.
    auto pi = RandomPose(rng);
    std::array<double, 9> si, sj;
    for (int i = 0; i < 9; ++i) si[i] = (i < 3 ? 3.0 : 0.05) * u(rng);
    Eigen::Vector3d pj_, vj_;
    Eigen::Quaterniond qj_;
    pre.Predict(Eigen::Map<Eigen::Vector3d>(pi.data()), Eigen::Map<Eigen::Quaterniond>(pi.data() + 3),
                Eigen::Map<Eigen::Vector3d>(si.data()), Eigen::Map<Eigen::Vector3d>(si.data() + 3),
                Eigen::Map<Eigen::Vector3d>(si.data() + 6), &pj_, &qj_, &vj_);
    qj_ = qj_ * QuatExp(Eigen::Vector3d(0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng)));
    std::array<double, 7> pj = {pj_.x() + u(rng), pj_.y() + u(rng), pj_.z() + u(rng), qj_.x(), qj_.y(), qj_.z(), qj_.w()};
    for (int i = 0; i < 9; ++i) sj[i] = (i < 3 ? vj_[i] + u(rng) : si[i] + 0.05 * u(rng));
    ExpectJacobiansMatch(*cost, manifolds, {pi.data(), si.data(), pj.data(), sj.data()}, 1e-5);
  }
}

TEST(Factors, ProjectionFactorJacobiansMatchNumeric) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  PoseManifold pm;
  const std::vector<const ceres::Manifold*> manifolds = {&pm, &pm, nullptr};
  for (int trial = 0; trial < 20; ++trial) {
    // A landmark in front of camera i; random pose j nearby looking at it.
    auto pi = RandomPose(rng);
    auto pj = pi;
    const Eigen::Quaterniond dq = QuatExp(Eigen::Vector3d(0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)));
    const Eigen::Quaterniond qj = Eigen::Map<Eigen::Quaterniond>(pi.data() + 3) * dq;
    pj[0] += 0.5 * u(rng); pj[1] += 0.5 * u(rng); pj[2] += 0.5 * u(rng);
    pj[3] = qj.x(); pj[4] = qj.y(); pj[5] = qj.z(); pj[6] = qj.w();
    const Eigen::Vector3d pt_i(0.2 * u(rng), 0.2 * u(rng), 1.0);
    double inv_depth = 1.0 / (8.0 + 4.0 * u(rng));
    const Eigen::Vector3d pt_j(0.1 * u(rng), 0.1 * u(rng), 1.0);
    ProjectionFactor f(pt_i, pt_j, SyntheticScene::QBodyCam(), SyntheticScene::PBodyCam(), 460.0 / 1.5);
    ExpectJacobiansMatch(f, manifolds, {pi.data(), pj.data(), &inv_depth}, 1e-5);
  }
}

TEST(Factors, AccBiasPriorAndGaugeFactorJacobiansMatchNumeric) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  PoseManifold pm;
  for (int trial = 0; trial < 10; ++trial) {
    std::array<double, 9> sb;
    for (double& v : sb) v = u(rng);
    std::unique_ptr<ceres::CostFunction> bias(
        CreateAccBiasPriorFactor(Eigen::Vector3d(0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)), 0.2));
    ExpectJacobiansMatch(*bias, {nullptr}, {sb.data()}, 1e-6);
    auto ref = RandomPose(rng);
    auto x = ref;
    const Eigen::Quaterniond q = Eigen::Map<Eigen::Quaterniond>(ref.data() + 3) *
                                 QuatExp(Eigen::Vector3d(0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng)));
    x[0] += u(rng);
    x[3] = q.x(); x[4] = q.y(); x[5] = q.z(); x[6] = q.w();
    std::unique_ptr<ceres::CostFunction> gauge(CreatePositionYawGaugeFactor(
        Eigen::Map<Eigen::Vector3d>(ref.data()), Eigen::Map<Eigen::Quaterniond>(ref.data() + 3), 1e3));
    ExpectJacobiansMatch(*gauge, {&pm}, {x.data()}, 1e-5);
  }
}

TEST(Factors, GaugeFactorPinsPositionAndYawButNotTilt) {
  // At its reference the gauge factor's tangent Jacobian has rank 4: translation and the rotation
  // about world z are constrained, roll and pitch (rotations about horizontal world axes) are free.
  std::mt19937 rng(6);
  for (int trial = 0; trial < 5; ++trial) {
    auto x = RandomPose(rng);
    const Eigen::Quaterniond q(x[6], x[3], x[4], x[5]);
    std::unique_ptr<ceres::CostFunction> gauge(
        CreatePositionYawGaugeFactor(Eigen::Map<Eigen::Vector3d>(x.data()), q, 1e3));
    Eigen::Matrix<double, 4, 7, Eigen::RowMajor> J;
    double r[4];
    double* jac[1] = {J.data()};
    const double* params[1] = {x.data()};
    ASSERT_TRUE(gauge->Evaluate(params, r, jac));
    EXPECT_LT(Eigen::Map<Eigen::Vector4d>(r).norm(), 1e-9);
    const Eigen::Matrix<double, 4, 6> Jt = J * PosePlusJacobian(x.data());
    // Body-frame tangent of a world-frame rotation about axis a: δθ = R^T a.
    const Eigen::Matrix3d Rt = q.toRotationMatrix().transpose();
    for (const Eigen::Vector3d& a : {Eigen::Vector3d::UnitX().eval(), Eigen::Vector3d::UnitY().eval()}) {
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      d.tail<3>() = Rt * a;
      EXPECT_LT((Jt * d).norm(), 1e-9) << "tilt about world axis " << a.transpose() << " is constrained";
    }
    Eigen::Matrix<double, 6, 1> yaw = Eigen::Matrix<double, 6, 1>::Zero();
    yaw.tail<3>() = Rt * Eigen::Vector3d::UnitZ();
    EXPECT_NEAR((Jt * yaw).norm(), 1e3, 1.0);
    const Eigen::FullPivLU<Eigen::Matrix<double, 4, 6>> lu(Jt);
    EXPECT_EQ(lu.rank(), 4);
  }
}

// A small term linking a Euclidean block and a pose (for a prior with mixed blocks).
struct LinkTerm {
  template <typename T>
  bool operator()(const T* e, const T* pose, T* r) const {
    for (int k = 0; k < 3; ++k) r[k] = e[k] - pose[k] + T(2.0) * pose[3 + k];
    return true;
  }
};

TEST(Factors, MarginalizationFactorJacobiansMatchNumeric) {
  // A prior built from a projection factor and a 3-vector term, evaluated away from x0.
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto pi = RandomPose(rng), pj = pi;
  pj[0] += 1.0;
  double inv_depth = 0.1;
  std::array<double, 3> e = {1.0, 2.0, 3.0};
  auto info = std::make_shared<MarginalizationInfo>();
  info->AddResidualBlock(new ProjectionFactor(Eigen::Vector3d(0.1, 0.05, 1), Eigen::Vector3d(0.12, 0.04, 1),
                                              SyntheticScene::QBodyCam(), SyntheticScene::PBodyCam(), 300.0),
                         nullptr, {pi.data(), pj.data(), &inv_depth}, {2});
  info->AddResidualBlock(new ceres::AutoDiffCostFunction<LinkTerm, 3, 3, 7>(new LinkTerm), nullptr,
                         {e.data(), pj.data()}, {});
  std::string why;
  ASSERT_TRUE(info->Marginalize(&why)) << why;
  std::unique_ptr<ceres::CostFunction> prior(CreateMarginalizationFactor(info));
  const auto kept = info->KeptBlocks({});
  ASSERT_EQ(kept.size(), 3u);
  std::vector<std::vector<double>> vals;
  std::vector<const ceres::Manifold*> manifolds;
  PoseManifold pm;
  for (size_t b = 0; b < kept.size(); ++b) {
    const int size = info->kept_sizes()[b];
    vals.emplace_back(kept[b], kept[b] + size);
    for (int k = 0; k < size; ++k) vals.back()[k] += 0.05 * u(rng);
    if (size == 7) {
      Eigen::Map<Eigen::Quaterniond> q(vals.back().data() + 3);
      q.normalize();
    }
    manifolds.push_back(size == 7 ? &pm : nullptr);
  }
  std::vector<double*> ptrs;
  for (auto& v : vals) ptrs.push_back(v.data());
  ExpectJacobiansMatch(*prior, manifolds, ptrs, 1e-6);
}

}  // namespace
}  // namespace skygvins::vio
