#include "server/rate_limiter.h"

#include <algorithm>
#include <cmath>

namespace skygvins::server {

bool RateLimiter::Allow(const std::string& key, Clock::time_point now, int* retry_after_s) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = buckets_.find(key);
  if (it == buckets_.end()) {
    if (buckets_.size() >= max_keys_) {
      // Forget idle keys first; if none, the oldest.
      auto oldest = buckets_.begin();
      for (auto b = buckets_.begin(); b != buckets_.end();) {
        if (now - b->second.last > std::chrono::seconds(60)) {
          b = buckets_.erase(b);
          continue;
        }
        if (b->second.last < oldest->second.last) oldest = b;
        ++b;
      }
      if (buckets_.size() >= max_keys_ && !buckets_.empty()) buckets_.erase(oldest);
    }
    it = buckets_.emplace(key, Bucket{burst_, now}).first;
  }
  Bucket& b = it->second;
  const double dt = std::chrono::duration<double>(now - b.last).count();
  if (dt > 0) {
    b.tokens = std::min(burst_, b.tokens + dt * rate_);
    b.last = now;
  }
  if (b.tokens >= 1.0) {
    b.tokens -= 1.0;
    return true;
  }
  *retry_after_s = std::max(1, static_cast<int>(std::ceil((1.0 - b.tokens) / rate_)));
  return false;
}

size_t RateLimiter::keys() const {
  std::lock_guard<std::mutex> lock(mu_);
  return buckets_.size();
}

}  // namespace skygvins::server
