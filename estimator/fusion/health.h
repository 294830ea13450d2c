#pragma once
// Health as pure functions (ROS diagnostic_updater levels; autoware-style boundary tests).
#include <cstdint>
#include <deque>
#include <string>

#include "estimator/common/time.h"
#include "estimator/fusion/types.h"

namespace skygvins::fusion {

// Rate of a stream over its last `capacity` timestamps (sensor time).
class RateMeter {
 public:
  explicit RateMeter(size_t capacity = 50) : capacity_(capacity) {}
  void Add(TimeNs t_ns);
  void Reset() { times_.clear(); }
  double RateHz() const;  // 0 with fewer than 2 samples
  bool Empty() const { return times_.empty(); }
  TimeNs Last() const { return times_.empty() ? 0 : times_.back(); }

 private:
  size_t capacity_;
  std::deque<TimeNs> times_;
};

struct StreamHealthInput {
  std::string name;
  bool expected = true;         // the configuration says this stream should be there
  bool seen = false;            // at least one sample accepted
  double age_s = 0.0;           // now - last accepted sample
  double rate_hz = 0.0;         // measured
  double nominal_rate_hz = 0.0; // 0 = unknown (no rate check)
  double stale_after_s = 1.0;   // age >= this -> STALE
  int64_t rejected = 0;         // rejected so far
  int64_t accepted = 0;
  std::string last_rejection;   // message of the last rejection
  double last_rejection_age_s = -1.0;  // -1: none; WARN while < recent_rejection_s
  double recent_rejection_s = 10.0;
};

// Levels: not expected and never seen -> OK "not configured"; expected and never seen -> STALE;
// age >= stale_after_s -> STALE; rate < 0.5 nominal or > 2 nominal -> WARN; a rejection less than
// recent_rejection_s ago -> WARN with the last reason; else OK.
ComponentHealth StreamHealth(const StreamHealthInput& in);

}  // namespace skygvins::fusion
