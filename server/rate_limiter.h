#pragma once
// Token-bucket rate limit per client key (the remote address). A request costs one token; the
// bucket refills at `rate_per_s` up to `burst`. When empty, the request gets 429 with a
// Retry-After of the seconds until one token is back. Keys idle for a minute are forgotten, and
// at most max_keys are tracked (the oldest is dropped first) so memory stays bounded.
#include <chrono>
#include <mutex>
#include <string>
#include <unordered_map>

namespace skygvins::server {

class RateLimiter {
 public:
  using Clock = std::chrono::steady_clock;
  RateLimiter(double rate_per_s, double burst, size_t max_keys = 4096)
      : rate_(rate_per_s), burst_(burst), max_keys_(max_keys) {}

  // True if allowed; otherwise *retry_after_s is set (>= 1).
  bool Allow(const std::string& key, Clock::time_point now, int* retry_after_s);
  bool Allow(const std::string& key, int* retry_after_s) { return Allow(key, Clock::now(), retry_after_s); }
  size_t keys() const;

 private:
  struct Bucket {
    double tokens;
    Clock::time_point last;
  };
  double rate_;
  double burst_;
  size_t max_keys_;
  mutable std::mutex mu_;
  std::unordered_map<std::string, Bucket> buckets_;
};

}  // namespace skygvins::server
