#include "estimator/vio/trajectory_metrics.h"

#include <Eigen/Dense>
#include <cmath>

namespace skygvins::vio {

AteResult AlignedAte(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& ref,
                     bool with_scale) {
  AteResult r;
  const size_t n = std::min(est.size(), ref.size());
  r.n = static_cast<int>(n);
  if (n < 3) return r;
  Eigen::Matrix3Xd X(3, n), Y(3, n);
  for (size_t i = 0; i < n; ++i) {
    X.col(i) = est[i];
    Y.col(i) = ref[i];
    if (i > 0) r.path_length += (ref[i] - ref[i - 1]).norm();
  }
  // Umeyama 1991: Y ≈ s R X + t.
  const Eigen::Matrix4d T = Eigen::umeyama(X, Y, with_scale);
  const Eigen::Matrix3d sR = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T.topRightCorner<3, 1>();
  r.scale = with_scale ? std::cbrt(sR.determinant()) : 1.0;
  double sum = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double e = (sR * X.col(i) + t - Y.col(i)).norm();
    sum += e * e;
    r.max = std::max(r.max, e);
  }
  r.rmse = std::sqrt(sum / n);
  return r;
}

}  // namespace skygvins::vio
