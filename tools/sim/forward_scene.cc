#include "tools/sim/forward_scene.h"

#include "tools/sim/scenario.h"
#include "tools/sim/simulator.h"

namespace skygvins::sim {

ForwardScene::ForwardScene(const std::string& scenario, uint64_t seed, double duration_s) {
  ScenarioParams sp;
  if (!GetScenario(scenario, &sp)) {
    why = "unknown scenario '" + scenario + "'";
    return;
  }
  BuildScenario(sp, seed, duration_s * sp.speed_mps + 100, &world, &route);
  TrajectoryOptions topt;
  topt.speed_mps = sp.speed_mps;
  topt.seed = seed;
  traj = std::make_unique<Trajectory>(route, duration_s, topt);
  SimOptions so;
  so.scenario = scenario;
  so.seed = seed;
  so.duration_s = duration_s;
  info = MakeDatasetInfo(so);
  cam = std::make_unique<ForwardCameraSim>(world, *traj, info.forward, seed, CameraSimOptions{});
  renderer = ForwardRenderer::Create(world, *traj, *cam, info.forward.intrinsics, ForwardLook{}, &why);
}

Eigen::Isometry3d ForwardScene::T_w_b(double t) const {
  const TrajectoryState st = traj->At(t);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = st.q_w_b.toRotationMatrix();
  T.translation() = st.p_w;
  return T;
}

}  // namespace skygvins::sim
