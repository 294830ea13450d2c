// First-estimate Jacobians of the window (first_estimates.h): which blocks have one, and the
// wrapping of the window's factors.
#include <cmath>

#include "estimator/vio/vio_estimator_impl.h"

namespace skygvins::vio {

ceres::CostFunction* VioEstimator::Impl::Fej(ceres::CostFunction* cost,
                                             const std::vector<double*>& blocks) const {
  return opt_.first_estimate_jacobians ? fej_.Wrap(cost, blocks) : cost;
}

const double* VioEstimator::Impl::FejPoint(const double* block) const {
  const double* first = opt_.first_estimate_jacobians ? fej_.Find(block) : nullptr;
  return first ? first : block;
}

void VioEstimator::Impl::RecordFirstEstimates(const std::vector<const double*>& leaving,
                                              const std::unordered_map<const double*, double*>& shift) {
  if (!opt_.first_estimate_jacobians || !prior_) return;
  fej_.Slide(leaving, shift);
  if (t_[N_] < fej_from_ns_) return;
  // A block entering the prior keeps the value it was linearized at: the window's own pose and
  // speed-bias blocks, and the providers' blocks when their factors use the first estimates too.
  const std::vector<double*> kept = prior_->KeptBlocks(shift);
  for (size_t b = 0; b < kept.size(); ++b) {
    bool own = false;
    for (int i = 0; i <= N_ && !own; ++i) own = kept[b] == pose_par_[i].data() || kept[b] == sb_par_[i].data();
    if (!own && !opt_.provider_first_estimates) continue;
    const double* x = prior_->kept_values()[b].data();
    if (!fej_.RelinearizeIfFar(kept[b], x, prior_->kept_sizes()[b], opt_.first_estimate_max_rotation_deg * M_PI / 180.0,
                               opt_.first_estimate_max_velocity))
      fej_.Record(kept[b], x, prior_->kept_sizes()[b]);
  }
}

}  // namespace skygvins::vio
