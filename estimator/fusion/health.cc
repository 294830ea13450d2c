#include "estimator/fusion/health.h"

#include <sstream>

namespace skygvins::fusion {

void RateMeter::Add(TimeNs t_ns) {
  if (!times_.empty() && t_ns <= times_.back()) return;
  times_.push_back(t_ns);
  while (times_.size() > capacity_) times_.pop_front();
}

double RateMeter::RateHz() const {
  if (times_.size() < 2) return 0.0;
  const double span = NsToSec(times_.back() - times_.front());
  return span > 0.0 ? static_cast<double>(times_.size() - 1) / span : 0.0;
}

ComponentHealth StreamHealth(const StreamHealthInput& in) {
  ComponentHealth h;
  h.name = in.name;
  h.values = {{"rate_hz", in.rate_hz},
              {"age_s", in.seen ? in.age_s : -1.0},
              {"accepted", static_cast<double>(in.accepted)},
              {"rejected", static_cast<double>(in.rejected)}};
  std::ostringstream os;
  if (!in.seen) {
    h.level = in.expected ? HealthLevel::kStale : HealthLevel::kOk;
    h.message = in.expected ? "no data received yet" : "not configured";
    return h;
  }
  if (in.age_s >= in.stale_after_s) {
    h.level = HealthLevel::kStale;
    os << "no data for " << in.age_s << " s (stale after " << in.stale_after_s << " s)";
    h.message = os.str();
    return h;
  }
  if (in.nominal_rate_hz > 0.0 && (in.rate_hz < 0.5 * in.nominal_rate_hz || in.rate_hz > 2.0 * in.nominal_rate_hz)) {
    h.level = HealthLevel::kWarn;
    os << "rate " << in.rate_hz << " Hz outside [0.5, 2] x nominal " << in.nominal_rate_hz << " Hz";
    h.message = os.str();
    return h;
  }
  if (in.last_rejection_age_s >= 0.0 && in.last_rejection_age_s < in.recent_rejection_s) {
    h.level = HealthLevel::kWarn;
    os << in.rejected << " rejected, last: " << in.last_rejection;
    h.message = os.str();
    return h;
  }
  h.level = HealthLevel::kOk;
  h.message = "ok";
  return h;
}

}  // namespace skygvins::fusion
