// Marginalization keeps VIO's gauge freedom: a visual-inertial window is unobservable in global
// position (3) and yaw about gravity (1), nothing else (Huang et al. / OpenVINS observability
// analysis). A prior made by MarginalizationInfo from the window's IMU and reprojection factors must
// (a) leave those 4 directions free, whatever the linearization point, and (b) not be free in any
// other direction when it summarises the whole window. A negative control (an absolute position
// fix) checks that the measurement sees a smaller nullspace when there is one.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "estimator/vio/factors.h"
#include "estimator/vio/first_estimates.h"
#include "estimator/vio/marginalization.h"
#include "estimator/vio/preintegration.h"
#include "tests/estimator/vio/synthetic_scene.h"

namespace skygvins::vio {
namespace {

using testing::SyntheticScene;

struct Feature {
  int anchor = -1;
  Eigen::Vector3d pt_anchor;                             // normalized bearing in the anchor camera (z = 1)
  std::vector<std::pair<int, Eigen::Vector3d>> others;  // (state, normalized bearing)
  double inv_depth = 0.0;
};

// States at t_k = k * dt_s of the synthetic scene, perturbed (so the linearization point is not the
// truth), with the IMU pre-integrated between them and features triangulated from true tracks.
struct Window {
  std::vector<std::array<double, 7>> pose;  // p, q (x, y, z, w)
  std::vector<std::array<double, 9>> sb;    // v, b_a, b_g
  std::vector<std::unique_ptr<Preintegration>> pre;
  std::vector<Feature> features;
  Eigen::Quaterniond q_b_c = SyntheticScene::QBodyCam();
  Eigen::Vector3d p_b_c = SyntheticScene::PBodyCam();
  double sqrt_info = 460.0 / 1.5;  // VINS-Mono FOCAL_LENGTH / 1.5 px
};

Window MakeWindow(int n, double dt_s, unsigned seed) {
  const SyntheticScene scene(seed);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  Window w;
  const ImuNoise imu_noise;
  for (int k = 0; k < n; ++k) {
    const double t = k * dt_s;
    const auto s = scene.Pose(t);
    const Eigen::Quaterniond q = Eigen::Quaterniond(s.R) *
                                 QuatExp(0.01 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    const Eigen::Vector3d p = s.p + 0.05 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const Eigen::Vector3d v = s.v + 0.05 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    w.pose.push_back({p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()});
    std::array<double, 9> sb{};
    for (int i = 0; i < 3; ++i) {
      sb[i] = v[i];
      sb[3 + i] = 0.02 * noise(rng);
      sb[6 + i] = 0.002 * noise(rng);
    }
    w.sb.push_back(sb);
    if (k + 1 < n) {
      const double rate = 200.0;
      const int steps = static_cast<int>(dt_s * rate + 0.5);
      const ImuSample a0 = scene.Imu(t);
      auto pre = std::make_unique<Preintegration>(a0.acc_b, a0.gyr_b, Eigen::Vector3d::Zero(),
                                                  Eigen::Vector3d::Zero(), imu_noise);
      for (int i = 1; i <= steps; ++i) {
        const ImuSample m = scene.Imu(t + i / rate);
        pre->Push(1.0 / rate, m.acc_b, m.gyr_b);
      }
      w.pre.push_back(std::move(pre));
    }
  }
  // Features: every landmark seen in >= 2 states, anchored at its first, 5 % depth error.
  const PinholeProjection cam = SyntheticScene::Camera();
  std::map<uint64_t, Feature> by_id;
  for (int k = 0; k < n; ++k) {
    const FeatureFrame f = scene.Frame(k * dt_s);
    for (const auto& o : f.features) {
      Eigen::Vector3d ray;
      cam.Lift(Eigen::Vector2d(o.u, o.v), &ray);
      Feature& ft = by_id[o.id];
      if (ft.anchor < 0) {
        ft.anchor = k;
        ft.pt_anchor = ray / ray.z();
        const auto s = scene.Pose(k * dt_s);
        const Eigen::Matrix3d R_w_c = s.R * w.q_b_c.toRotationMatrix();
        const Eigen::Vector3d p_c = R_w_c.transpose() * (scene.landmarks()[o.id - 1] - (s.p + s.R * w.p_b_c));
        ft.inv_depth = (1.0 + 0.05 * noise(rng)) / p_c.z();
      } else {
        ft.others.emplace_back(k, ray / ray.z());
      }
    }
  }
  for (auto& [id, f] : by_id)
    if (!f.others.empty()) w.features.push_back(f);
  return w;
}

enum class Scope { kOldestOnly, kWholeWindow };

// Adds the window's factors to `info`, dropping state 0 and the features anchored at it (kOldestOnly:
// only the factors touching them, as a sliding window does) or state 0 and every feature
// (kWholeWindow: the prior then summarises the whole window on states 1..n-1).
void AddWindow(Window& w, Scope scope, MarginalizationInfo* info) {
  for (size_t k = 0; k + 1 < w.pose.size(); ++k) {
    if (scope == Scope::kOldestOnly && k > 0) break;
    std::vector<int> drop;
    if (k == 0) drop = {0, 1};
    info->AddResidualBlock(CreateImuFactor(w.pre[k].get()), nullptr,
                           {w.pose[k].data(), w.sb[k].data(), w.pose[k + 1].data(), w.sb[k + 1].data()}, drop);
  }
  for (Feature& f : w.features) {
    if (scope == Scope::kOldestOnly && f.anchor != 0) continue;
    for (const auto& [j, pt] : f.others) {
      std::vector<int> drop = {2};
      if (f.anchor == 0) drop.push_back(0);
      info->AddResidualBlock(new ProjectionFactor(f.pt_anchor, pt, w.q_b_c, w.p_b_c, w.sqrt_info),
                             new ceres::CauchyLoss(1.0),
                             {w.pose[f.anchor].data(), w.pose[j].data(), &f.inv_depth}, drop);
    }
  }
}

// The 4 gauge directions in the prior's tangent coordinates (columns: x, y, z translation, then yaw
// about the world z axis through `center`). Pose tangent [δp, δθ] with q ⊗ Exp(δθ): a yaw ε turns
// p into p + ε z × (p - c) and gives δθ = ε R^T z; a speed-bias block [v, b_a, b_g] gets δv = ε z × v.
Eigen::MatrixXd GaugeBasis(const MarginalizationInfo& info, const Eigen::Vector3d& center) {
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(info.tangent_dim(), 4);
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  int off = 0;
  for (size_t b = 0; b < info.kept_sizes().size(); ++b) {
    const Eigen::VectorXd& x0 = info.kept_values()[b];
    if (info.kept_sizes()[b] == 7) {
      const Eigen::Vector3d p = x0.head<3>();
      const Eigen::Quaterniond q(x0[6], x0[3], x0[4], x0[5]);
      N.block<3, 3>(off, 0).setIdentity();
      N.block<3, 1>(off, 3) = z.cross(p - center);
      N.block<3, 1>(off + 3, 3) = q.conjugate() * z;
    } else if (info.kept_sizes()[b] == 9) {
      N.block<3, 1>(off, 3) = z.cross(Eigen::Vector3d(x0.head<3>()));
    } else {
      ADD_FAILURE() << "unexpected kept block of size " << info.kept_sizes()[b];
    }
    off += info.kept_tangent_sizes()[b];
  }
  return N;
}

// Jacobi-scaled spectrum: D H D with D = diag(H)^-1/2 has the same nullspace dimension as H and
// comparable eigenvalues across blocks of very different information (IMU biases vs. positions).
struct Spectrum {
  Eigen::VectorXd eigenvalues;  // ascending, of D H D
  Eigen::VectorXd d;            // the scaling
};
Spectrum ScaledSpectrum(const Eigen::MatrixXd& H) {
  Spectrum s;
  s.d = H.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd S = s.d.asDiagonal() * H * s.d.asDiagonal();
  s.eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (S + S.transpose())).eigenvalues();
  return s;
}

// How much the prior constrains span(N): |H U| / |H| for an orthonormal basis U of span(N) (unscaled:
// the Jacobi scaling would amplify round-off in blocks with little information).
double GaugeLeak(const Eigen::MatrixXd& H, const Eigen::MatrixXd& N) {
  const Eigen::MatrixXd U =
      Eigen::HouseholderQR<Eigen::MatrixXd>(N).householderQ() * Eigen::MatrixXd::Identity(N.rows(), N.cols());
  return (H * U).norm() / H.norm();
}

// Numerical zero and the smallest eigenvalue an observed direction has here (relative to the largest,
// Jacobi-scaled). Observed: gauge ~1e-16..1e-14, weakest observed direction (accelerometer bias against
// attitude over a 2.5 s window) ~1e-8.
constexpr double kZero = 1e-12, kObserved = 1e-10;

TEST(MarginalizationGauge, WholeWindowPriorHasExactlyTheFourGaugeDirectionsFree) {
  Window w = MakeWindow(6, 0.5, 3);
  ASSERT_GT(w.features.size(), 50u);
  MarginalizationInfo info;
  AddWindow(w, Scope::kWholeWindow, &info);
  std::string why;
  ASSERT_TRUE(info.Marginalize(&why)) << why;
  ASSERT_EQ(info.tangent_dim(), 5 * 15);  // states 1..5: pose (6) + speed-bias (9)
  const Eigen::MatrixXd H = info.Hessian();
  const Spectrum s = ScaledSpectrum(H);
  const double top = s.eigenvalues(s.eigenvalues.size() - 1);
  std::printf("scaled eigenvalues / largest: %.3g %.3g %.3g %.3g | %.3g %.3g\n", s.eigenvalues(0) / top,
              s.eigenvalues(1) / top, s.eigenvalues(2) / top, s.eigenvalues(3) / top, s.eigenvalues(4) / top,
              s.eigenvalues(5) / top);
  // Four (numerically) zero eigenvalues, then a clear gap: the fifth direction is observed.
  EXPECT_LT(s.eigenvalues(3) / top, kZero);
  EXPECT_GT(s.eigenvalues(4) / top, kObserved);
  // And the free directions are translation and yaw.
  const Eigen::MatrixXd N = GaugeBasis(info, Eigen::Vector3d::Zero());
  EXPECT_LT(GaugeLeak(H, N), 1e-9);
}

TEST(MarginalizationGauge, SlidingWindowPriorLeavesPositionAndYawFree) {
  // What the estimator does when the oldest keyframe leaves: only the factors touching it.
  for (unsigned seed : {3u, 11u}) {
    Window w = MakeWindow(6, 0.5, seed);
    MarginalizationInfo info;
    AddWindow(w, Scope::kOldestOnly, &info);
    std::string why;
    ASSERT_TRUE(info.Marginalize(&why)) << why;
    ASSERT_GE(info.kept_sizes().size(), 3u);  // pose 1, speed-bias 1 and later poses sharing features
    const Eigen::MatrixXd H = info.Hessian();
    const Spectrum s = ScaledSpectrum(H);
    const double top = s.eigenvalues(s.eigenvalues.size() - 1);
    const Eigen::MatrixXd N = GaugeBasis(info, Eigen::Vector3d(3.0, -2.0, 1.0));  // any yaw axis
    EXPECT_LT(GaugeLeak(H, N), 1e-9) << "seed " << seed;
    int rank = 0;
    for (int i = 0; i < s.eigenvalues.size(); ++i) rank += s.eigenvalues(i) > kZero * top;
    EXPECT_GE(rank, 15) << "the prior carries information (pose 1 and speed-bias 1 at least)";
    EXPECT_LE(rank, info.tangent_dim() - 4);
  }
}

// Negative control: an absolute position on state 2 fixes translation; only the yaw about that
// position stays free, and the gauge measurement must see the three translations constrained.
struct AbsolutePosition {
  Eigen::Vector3d p;
  template <typename T>
  bool operator()(const T* pose, T* r) const {
    for (int k = 0; k < 3; ++k) r[k] = T(10.0) * (pose[k] - T(p[k]));
    return true;
  }
};

TEST(MarginalizationGauge, AnAbsolutePositionLeavesOnlyYawAboutIt) {
  Window w = MakeWindow(6, 0.5, 3);
  MarginalizationInfo info;
  AddWindow(w, Scope::kWholeWindow, &info);
  const Eigen::Vector3d fix(w.pose[2][0], w.pose[2][1], w.pose[2][2]);
  info.AddResidualBlock(new ceres::AutoDiffCostFunction<AbsolutePosition, 3, 7>(new AbsolutePosition{fix}), nullptr,
                        {w.pose[2].data()}, {});
  std::string why;
  ASSERT_TRUE(info.Marginalize(&why)) << why;
  const Eigen::MatrixXd H = info.Hessian();
  const Spectrum s = ScaledSpectrum(H);
  const double top = s.eigenvalues(s.eigenvalues.size() - 1);
  EXPECT_LT(s.eigenvalues(0) / top, kZero);
  EXPECT_GT(s.eigenvalues(1) / top, kObserved);
  const Eigen::MatrixXd N = GaugeBasis(info, fix);
  EXPECT_LT(GaugeLeak(H, N.rightCols(1)), 1e-9);  // yaw about the fixed point: free
  // Along a translation u, the prior's information is exactly the fix's: 100 |u at pose 2|^2 (the rest of
  // the window is invariant along u, and the eliminated state 0 just follows it).
  int off = 0;
  for (size_t b = 0; b < info.kept_addresses().size() && info.kept_addresses()[b] != w.pose[2].data(); ++b)
    off += info.kept_tangent_sizes()[b];
  for (int k = 0; k < 3; ++k) {
    const Eigen::VectorXd u = N.col(k).normalized();
    const double expected = 100.0 * u.segment<3>(off).squaredNorm();
    EXPECT_NEAR(u.dot(H * u), expected, 1e-3 * expected) << "translation " << k;
  }
  const Eigen::VectorXd yaw = N.col(3).normalized();
  EXPECT_LT(std::abs(yaw.dot(H * yaw)), 1e-6);
}

// After the oldest state left, the next solve moves the kept states; the remaining factors are then
// linearized at new values while the prior keeps its Jacobian at the old ones. Without first-estimate
// Jacobians the sum observes yaw, which no measurement does (spurious information, the classic
// inconsistency of a sliding-window prior); with them it stays free. Translations stay free either way
// (no Jacobian depends on them). Only positions and velocities move, so the prior's own Jacobian in
// the current tangent is exactly its J0 and the comparison is about the other factors alone.
TEST(MarginalizationGauge, FirstEstimateJacobiansKeepYawFreeAfterTheStatesMove) {
  double fourth[2] = {0.0, 0.0};
  for (bool use_fej : {false, true}) {
    Window w = MakeWindow(6, 0.5, 3);
    auto prior = std::make_shared<MarginalizationInfo>();
    AddWindow(w, Scope::kOldestOnly, prior.get());
    std::string why;
    ASSERT_TRUE(prior->Marginalize(&why)) << why;
    FirstEstimates fej;
    for (size_t b = 0; b < prior->kept_addresses().size(); ++b)
      fej.Record(prior->kept_addresses()[b], prior->kept_values()[b].data(), prior->kept_sizes()[b]);
    std::mt19937 rng(5);
    std::normal_distribution<double> noise(0.0, 0.05);  // 5 cm, 5 cm/s
    for (size_t k = 1; k < w.pose.size(); ++k)
      for (int i = 0; i < 3; ++i) {
        w.pose[k][i] += noise(rng);
        w.sb[k][i] += noise(rng);
      }
    auto wrap = [&](ceres::CostFunction* c, const std::vector<double*>& blocks) {
      return use_fej ? fej.Wrap(c, blocks) : c;
    };
    MarginalizationInfo all;  // prior + the factors on states 1..5, depths eliminated
    all.AddResidualBlock(CreateMarginalizationFactor(prior), nullptr, prior->KeptBlocks({}), {});
    for (size_t k = 1; k + 1 < w.pose.size(); ++k) {
      const std::vector<double*> blocks = {w.pose[k].data(), w.sb[k].data(), w.pose[k + 1].data(), w.sb[k + 1].data()};
      all.AddResidualBlock(wrap(CreateImuFactor(w.pre[k].get()), blocks), nullptr, blocks, {});
    }
    for (Feature& f : w.features) {
      if (f.anchor == 0) continue;
      for (const auto& [j, pt] : f.others) {
        const std::vector<double*> blocks = {w.pose[f.anchor].data(), w.pose[j].data(), &f.inv_depth};
        all.AddResidualBlock(wrap(new ProjectionFactor(f.pt_anchor, pt, w.q_b_c, w.p_b_c, w.sqrt_info), blocks),
                             new ceres::CauchyLoss(1.0), blocks, {2});
      }
    }
    ASSERT_TRUE(all.Marginalize(&why)) << why;
    ASSERT_EQ(all.tangent_dim(), 5 * 15);
    const Spectrum s = ScaledSpectrum(all.Hessian());
    const double top = s.eigenvalues(s.eigenvalues.size() - 1);
    fourth[use_fej] = s.eigenvalues(3) / top;
    std::printf("%s: scaled eigenvalues / largest %.3g %.3g %.3g %.3g | %.3g\n", use_fej ? "FEJ" : "no FEJ",
                s.eigenvalues(0) / top, s.eigenvalues(1) / top, s.eigenvalues(2) / top, s.eigenvalues(3) / top,
                s.eigenvalues(4) / top);
    EXPECT_LT(s.eigenvalues(2) / top, kZero) << "translations are free";
  }
  EXPECT_GT(fourth[0], kZero) << "without FEJ the moved states observe yaw (negative control)";
  EXPECT_LT(fourth[1], kZero) << "with FEJ yaw stays free";
}

}  // namespace
}  // namespace skygvins::vio

namespace skygvins::vio {
namespace {

// r = M x - c over blocks of 3 doubles (all Euclidean): a linear system of any rank.
class LinearCost : public ceres::CostFunction {
 public:
  LinearCost(Eigen::MatrixXd M, Eigen::VectorXd c, int blocks) : M_(std::move(M)), c_(std::move(c)) {
    set_num_residuals(static_cast<int>(M_.rows()));
    for (int b = 0; b < blocks; ++b) mutable_parameter_block_sizes()->push_back(3);
  }
  bool Evaluate(double const* const* x, double* r, double** jac) const override {
    const int nb = static_cast<int>(parameter_block_sizes().size());
    Eigen::VectorXd xa(3 * nb);
    for (int b = 0; b < nb; ++b) xa.segment<3>(3 * b) = Eigen::Map<const Eigen::Vector3d>(x[b]);
    Eigen::Map<Eigen::VectorXd>(r, M_.rows()) = M_ * xa - c_;
    if (jac)
      for (int b = 0; b < nb; ++b)
        if (jac[b])
          Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(jac[b], M_.rows(), 3) =
              M_.middleCols<3>(3 * b);
    return true;
  }

 private:
  Eigen::MatrixXd M_;
  Eigen::VectorXd c_;
};

// A rank-deficient window (the fused GNSS-VIO window keeps a 4-dimensional gauge, as VIO) with
// badly scaled columns (metres of anchor next to radians of yaw): whatever the pivoted LDLT does
// with its tiny pivots, the prior must reproduce the Schur complement A (J^T J = A), its gradient
// on the range of A (J^T r0 = g there) and its cost (|r0|^2 = g^T A^+ g). Zeroing a tiny pivot in
// the middle of the LDLT broke all three (street01 gvins: a prior cost of 4700 instead of < 2).
TEST(MarginalizationPrior, RankDeficientWindowKeepsSchurComplementGradientAndCost) {
  constexpr int kDrop = 5, kKept = 26, kBlocks = kKept + kDrop, kDim = 3 * kBlocks, kRows = kDim;
  int bad = 0;
  for (int seed = 0; seed < 40; ++seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n01(0.0, 1.0);
    // Information spread over 10^1..10^8.5 (a window's: metres of anchor and clock next to
    // radians and pixels), one exact null direction (a gauge) and weak ones at 4e-4 and 7e-4 (the
    // height-clock and yaw directions of a canyon window), along random directions.
    Eigen::MatrixXd R(kDim, kDim);
    for (int i = 0; i < R.size(); ++i) R.data()[i] = n01(rng);
    const Eigen::MatrixXd Q = R.householderQr().householderQ();
    Eigen::VectorXd lam(kDim);
    for (int i = 0; i < kDim; ++i) lam(i) = std::pow(10.0, 1.0 + 7.5 * (i + 0.5) / kDim);
    lam(0) = 0.0;
    lam(1) = 4e-4;
    lam(2) = 7e-4;
    const Eigen::MatrixXd M = lam.cwiseSqrt().asDiagonal() * Q.transpose();
    Eigen::VectorXd c(kRows);
    for (int i = 0; i < kRows; ++i) c(i) = n01(rng);
    std::vector<std::array<double, 3>> x(kBlocks);
    for (auto& b : x)
      for (double& v : b) v = n01(rng);
    std::vector<double*> blocks;
    for (auto& b : x) blocks.push_back(b.data());
    MarginalizationInfo info;
    info.AddResidualBlock(new LinearCost(M, c, kBlocks), nullptr, blocks, {0, 1, 2, 3, 4});
    std::string why;
    ASSERT_TRUE(info.Marginalize(&why)) << why;

    // Expected: Schur complement of block 0 in H = M^T M, g = M^T r at x.
    Eigen::VectorXd xa(kDim);
    for (int b = 0; b < kBlocks; ++b) xa.segment<3>(3 * b) = Eigen::Map<const Eigen::Vector3d>(x[b].data());
    const Eigen::VectorXd r = M * xa - c;
    const Eigen::MatrixXd H = M.transpose() * M;
    const Eigen::VectorXd g = M.transpose() * r;
    constexpr int m = 3 * kDrop;
    const Eigen::MatrixXd Hdd_inv = H.topLeftCorner(m, m).inverse();
    const int n = 3 * kKept;
    const Eigen::MatrixXd A = H.bottomRightCorner(n, n) - H.bottomLeftCorner(n, m) * Hdd_inv * H.topRightCorner(m, n);
    const Eigen::VectorXd gk = g.tail(n) - H.bottomLeftCorner(n, m) * Hdd_inv * g.head(m);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A);
    Eigen::VectorXd inv = es.eigenvalues();
    // Eigenvalues at the rounding level of A are its nullspace.
    const double floor = n * std::numeric_limits<double>::epsilon() * A.diagonal().maxCoeff();
    for (int i = 0; i < n; ++i) inv(i) = inv(i) > floor ? 1.0 / inv(i) : 0.0;
    const Eigen::MatrixXd Vr = es.eigenvectors();
    const Eigen::VectorXd g_range = Vr * (inv.array() > 0).cast<double>().matrix().asDiagonal() * Vr.transpose() * gk;
    const double cost = gk.dot(Vr * inv.asDiagonal() * Vr.transpose() * gk);

    ASSERT_EQ(info.tangent_dim(), n);
    const double h_err = (info.Hessian() - A).norm() / A.norm();
    const double g_err = (info.jacobian().transpose() * info.residual() - g_range).norm() / gk.norm();
    const double c_err = std::abs(info.residual().squaredNorm() - cost) / std::max(cost, 1.0);
    const bool ok = h_err < 1e-6 && g_err < 1e-5 && c_err < 1e-2;
    bad += !ok;
    EXPECT_TRUE(ok) << "seed " << seed << ": |J^T J - A| / |A| = " << h_err << ", |J^T r0 - g| / |g| = " << g_err
                    << ", |r0|^2 = " << info.residual().squaredNorm() << " vs g^T A^+ g = " << cost;
  }
  EXPECT_EQ(bad, 0);
}

// The Schur complement and gradient of a real window (street01 seed 1, gvins, the oldest keyframe
// leaving at 64.9 s; dumped as n, the n x n matrix A and g): rank 77 of 78, weak directions at 4e-4
// and 7e-4 beside 3e8. Eigen's LDLT made a prior of cost 4700 from it (|J^T J - A| / |A| = 2e-6);
// the expected 0.5 g^T A^+ g is 31.2 (eigen-decomposition).
TEST(MarginalizationPrior, RealCanyonWindowGivesTheEigenDecompositionCost) {
  std::ifstream f(std::string(SKYGVINS_SOURCE_DIR) + "/tests/estimator/vio/data/prior_street01_s1_gvins.txt");
  ASSERT_TRUE(f.good());
  int n = 0;
  f >> n;
  ASSERT_EQ(n, 78);
  Eigen::MatrixXd A(n, n);
  Eigen::VectorXd g(n);
  for (int i = 0; i < n * n; ++i) f >> A(i / n, i % n);
  for (int i = 0; i < n; ++i) f >> g(i);
  ASSERT_TRUE(f.good());
  Eigen::MatrixXd J;
  Eigen::VectorXd r0;
  EXPECT_EQ(FactorPrior(A, g, &J, &r0), 77);
  EXPECT_LT((J.transpose() * J - A).norm() / A.norm(), 1e-12);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A);
  const double floor = n * std::numeric_limits<double>::epsilon() * A.diagonal().maxCoeff();
  const Eigen::VectorXd p = es.eigenvectors().transpose() * g;
  double cost = 0.0;
  Eigen::VectorXd g_range = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    if (es.eigenvalues()(i) <= floor) continue;
    cost += 0.5 * p(i) * p(i) / es.eigenvalues()(i);
    g_range += p(i) * es.eigenvectors().col(i);
  }
  EXPECT_NEAR(cost, 31.2, 0.1);
  EXPECT_NEAR(0.5 * r0.squaredNorm(), cost, 1e-3 * cost);
  EXPECT_LT((J.transpose() * r0 - g_range).norm(), 1e-6 * g.norm());
}

}  // namespace
}  // namespace skygvins::vio
