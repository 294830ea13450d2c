// Ray casting against boxes and trees, facades, scenarios and the trajectory model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tools/sim/scenario.h"
#include "tools/sim/trajectory.h"
#include "tools/sim/world.h"

namespace skygvins::sim {
namespace {

World OneBoxOneTree() {
  World w;
  w.AddBox({{10, -5, 0}, {20, 5, 30}, ObjectKind::kBuilding, 0.5f, 1});
  Tree t;
  t.c = Eigen::Vector2d(-10, 0);
  t.radius = 2;
  t.z_lo = 3;
  t.z_hi = 8;
  w.AddTree(t);
  w.Finalize();
  return w;
}

TEST(World, RayHitsBoxFaceAtTheRightDistance) {
  const World w = OneBoxOneTree();
  RayHit h;
  ASSERT_TRUE(w.Cast({0, 0, 1}, {1, 0, 0}, 1000, &h));
  EXPECT_NEAR(h.t, 10.0, 1e-9);
  EXPECT_EQ(h.kind, ObjectKind::kBuilding);
  EXPECT_EQ(h.normal, Eigen::Vector3d(-1, 0, 0));
  // 45 deg up towards the box: enters the wall at height 11 (below the 30 m roof).
  const Eigen::Vector3d d = Eigen::Vector3d(1, 0, 1).normalized();
  ASSERT_TRUE(w.Cast({0, 0, 1}, d, 1000, &h));
  EXPECT_NEAR(h.t, 10 * std::sqrt(2.0), 1e-9);
  // Steep ray passes over the roof: at x = 10 it is already at 1 + 10 * tan(75 deg) = 38 m.
  const double el = 75 * M_PI / 180;
  EXPECT_FALSE(w.Occluded({0, 0, 1}, {std::cos(el), 0, std::sin(el)}, 1e7));
  // Stopping short of the wall: no hit.
  EXPECT_FALSE(w.Occluded({0, 0, 1}, {1, 0, 0}, 9.9));
}

TEST(World, RayHitsTreeCrownOnlyWithinItsHeight) {
  const World w = OneBoxOneTree();
  RayHit h;
  ASSERT_TRUE(w.Cast({0, 0, 5}, {-1, 0, 0}, 1000, &h));
  EXPECT_EQ(h.kind, ObjectKind::kTree);
  EXPECT_NEAR(h.t, 8.0, 1e-9);
  EXPECT_FALSE(w.Occluded({0, 0, 1}, {-1, 0, 0}, 1000));  // under the crown
  // From below the crown straight up: hits the crown's bottom cap at z = 3.
  ASSERT_TRUE(w.Cast({-10.5, 0.5, 1}, {0, 0, 1}, 1000, &h));
  EXPECT_NEAR(h.t, 2.0, 1e-9);
  EXPECT_EQ(h.normal, Eigen::Vector3d(0, 0, -1));
}

TEST(World, FacadesNearFaceThePoint) {
  const World w = OneBoxOneTree();
  std::vector<Facade> f;
  w.FacadesNear({0, 0, 1}, 50, &f);
  ASSERT_EQ(f.size(), 1u);  // only the west face (x = 10) faces the origin
  EXPECT_EQ(f[0].axis, 0);
  EXPECT_EQ(f[0].normal_sign, -1);
  EXPECT_DOUBLE_EQ(f[0].coord, 10);
  w.FacadesNear({15, 20, 1}, 50, &f);
  ASSERT_EQ(f.size(), 1u);  // north face
  EXPECT_EQ(f[0].axis, 1);
}

TEST(Scenario, EveryScenarioStartsInTheOpen) {
  for (const auto& name : ScenarioNames()) {
    ScenarioParams p;
    ASSERT_TRUE(GetScenario(name, &p));
    World w;
    Route r;
    BuildScenario(p, 1, 300, &w, &r);
    ASSERT_GE(r.waypoints.size(), 3u) << name;
    EXPECT_GT(w.boxes().size(), 5u) << name;
    // The first waypoint sees the sky above 65 deg elevation in every azimuth (street02's canyon
    // towers, 110 m at ~57 m, reach 62 deg from there).
    const Eigen::Vector3d p0 = r.waypoints[0] + Eigen::Vector3d(0, 0, 0.7);
    for (int az = 0; az < 360; az += 10) {
      const double a = az * M_PI / 180, el = 65 * M_PI / 180;
      EXPECT_FALSE(w.Occluded(p0, {std::cos(el) * std::sin(a), std::cos(el) * std::cos(a), std::sin(el)}, 1e6))
          << name << " az " << az;
    }
    // The first segment is straight (the first two waypoints span >= 40 m along x).
    EXPECT_GE((r.waypoints[1] - r.waypoints[0]).norm(), 40.0) << name;
  }
  ScenarioParams p;
  EXPECT_FALSE(GetScenario("street99", &p));
}

TEST(Scenario, DeterministicInSeed) {
  ScenarioParams p;
  ASSERT_TRUE(GetScenario("street01", &p));
  World a, b, c;
  Route ra, rb, rc;
  BuildScenario(p, 3, 500, &a, &ra);
  BuildScenario(p, 3, 500, &b, &rb);
  BuildScenario(p, 4, 500, &c, &rc);
  ASSERT_EQ(a.boxes().size(), b.boxes().size());
  for (size_t i = 0; i < a.boxes().size(); ++i) EXPECT_EQ(a.boxes()[i].hi, b.boxes()[i].hi);
  bool differs = a.boxes().size() != c.boxes().size();
  for (size_t i = 0; !differs && i < a.boxes().size(); ++i) differs = a.boxes()[i].hi != c.boxes()[i].hi;
  EXPECT_TRUE(differs);
}

TEST(Trajectory, SmoothDriveableAndConsistentDerivatives) {
  ScenarioParams p;
  ASSERT_TRUE(GetScenario("street01", &p));
  World w;
  Route r;
  BuildScenario(p, 1, 700, &w, &r);
  TrajectoryOptions o;
  o.speed_mps = p.speed_mps;
  const Trajectory tr(r, 300, o);
  double max_speed = 0, max_acc = 0, max_rate = 0, max_slip_deg = 0;
  double min_cruise = 1e9, max_cruise = 0;
  const double h = 1e-4;
  for (double t = 0.01; t < 299.9; t += 0.37) {
    const TrajectoryState s = tr.At(t), s1 = tr.At(t + h), s0 = tr.At(t - h);
    max_speed = std::max(max_speed, s.v_w.norm());
    max_acc = std::max(max_acc, s.a_w.norm());
    max_rate = std::max(max_rate, s.omega_b.norm());
    // Velocity and acceleration are the derivatives of position and velocity.
    EXPECT_LT(((s1.p_w - s0.p_w) / (2 * h) - s.v_w).norm(), 1e-5) << t;
    EXPECT_LT(((s1.v_w - s0.v_w) / (2 * h) - s.a_w).norm(), 1e-4) << t;
    // Angular velocity matches the orientation's derivative: R^T dR/dt = [omega]x.
    const Eigen::Matrix3d dR = (s1.q_w_b.toRotationMatrix() - s0.q_w_b.toRotationMatrix()) / (2 * h);
    const Eigen::Matrix3d W = s.q_w_b.toRotationMatrix().transpose() * dR;
    EXPECT_LT((Eigen::Vector3d(W(2, 1), W(0, 2), W(1, 0)) - s.omega_b).norm(), 1e-5) << t;
    // The body x axis points along the velocity up to the body sway (pitch sway <= 0.45 deg).
    const double c = std::clamp((s.q_w_b * Eigen::Vector3d::UnitX()).dot(s.v_w.normalized()), -1.0, 1.0);
    max_slip_deg = std::max(max_slip_deg, std::acos(c) * 180.0 / M_PI);
    if (t > o.ramp_s) {
      min_cruise = std::min(min_cruise, s.v_w.norm());
      max_cruise = std::max(max_cruise, s.v_w.norm());
    }
  }
  EXPECT_LT(max_slip_deg, 0.5);
  EXPECT_GT(max_slip_deg, 0.2);              // the body does sway
  EXPECT_LT(min_cruise, 0.9 * p.speed_mps);  // the speed varies around the cruise speed
  EXPECT_GT(max_cruise, 1.1 * p.speed_mps);
  EXPECT_LT(max_speed, 1.3 * p.speed_mps);  // ground-robot speeds
  EXPECT_LT(max_acc, 2.0);                   // m/s^2, gentle
  EXPECT_LT(max_rate, 1.0);                  // rad/s
  EXPECT_GT(max_rate, 0.1);                  // it does turn
  // Initial straight run in the open along +x.
  for (double t = 0; t < 20; t += 1) EXPECT_NEAR(tr.At(t).p_w.y(), 0.0, 1e-9);
}

}  // namespace
}  // namespace skygvins::sim
