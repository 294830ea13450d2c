#pragma once
// A scenario's world, trajectory, forward camera and renderer in memory, built as RunSimulation
// builds them, for tests and benchmarks of the forward-image renderer (tools/sim/forward_render.h).
#include <cstdint>
#include <memory>
#include <string>

#include <Eigen/Geometry>

#include "tools/dataset/dataset_info.h"
#include "tools/sim/camera_sim.h"
#include "tools/sim/forward_render.h"
#include "tools/sim/trajectory.h"
#include "tools/sim/world.h"

namespace skygvins::sim {

struct ForwardScene {
  // On an unknown scenario or a camera the renderer cannot draw, `renderer` stays null and `why`
  // says what was wrong.
  ForwardScene(const std::string& scenario, uint64_t seed, double duration_s);

  // Body and camera pose in the world at time t (s since the start).
  Eigen::Isometry3d T_w_b(double t) const;
  Eigen::Isometry3d T_w_c(double t) const { return T_w_b(t) * info.forward.T_b_c; }

  World world;
  Route route;
  std::unique_ptr<Trajectory> traj;
  dataset::DatasetInfo info;
  std::unique_ptr<ForwardCameraSim> cam;
  std::unique_ptr<ForwardRenderer> renderer;
  std::string why;
};

}  // namespace skygvins::sim
