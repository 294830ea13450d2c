#pragma once
// ATE after Umeyama alignment (evo's definitions: SE3 or Sim3 alignment of positions),
// used by the VIO tests and bench runner. Pure math on matched position pairs.
#include <Eigen/Core>
#include <vector>

namespace skygvins::vio {

struct AteResult {
  double rmse = 0.0;        // m
  double max = 0.0;         // m
  double scale = 1.0;       // Sim3 scale (1 for SE3)
  double path_length = 0.0; // of the reference, m
  int n = 0;
};

// est[i] and ref[i] are matched positions. with_scale: Sim3, else SE3.
AteResult AlignedAte(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& ref,
                     bool with_scale);

}  // namespace skygvins::vio
