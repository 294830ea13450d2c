#pragma once
// When may a robot's reorder buffer release a sample early? Each sensor stream arrives in its own
// stamp order (one writer per stream), but streams overtake each other in transit: a 3.9 MB sky
// image (asynchronous writer, ~60 fragments, a reader thread that must reassemble it) reaches the
// server tens to hundreds of milliseconds after the 200 Hz IMU samples stamped with it. A fixed
// window holds every sample that long; this watermark releases a sample at t as soon as no active
// stream can still deliver anything older than t. Each stream's next stamp is predicted from its
// last stamp and its period (the smallest of its recent stamp steps, so lost samples do not
// lengthen it) with a margin for jitter. A stream silent for `inactive_after` stops holding the
// others back (its health is STALE by then); the fixed window stays the upper bound for a stream
// that stalls without going silent. Not thread-safe: owned by the robot's worker.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <limits>

namespace skygvins::server {

template <size_t N>
class StreamWatermark {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr size_t kSteps = 16;               // recent stamp steps kept per stream
  static constexpr double kPredictFraction = 0.8;    // next stamp >= last + 0.8 period (20 % jitter)
  static constexpr int64_t kNone = std::numeric_limits<int64_t>::max();

  explicit StreamWatermark(Clock::duration inactive_after) : inactive_after_(inactive_after) {}

  // The worker took a sample of stream `s` (< N) stamped t_ns at `now` (LATE ones included: a
  // stream's arrival pattern is what matters).
  void Observe(size_t s, int64_t t_ns, Clock::time_point now) {
    Stream& k = streams_[s];
    if (k.count > 0 && t_ns > k.last) {
      k.steps[k.next] = t_ns - k.last;
      k.next = (k.next + 1) % kSteps;
      k.nsteps = std::min(k.nsteps + 1, kSteps);
    }
    if (k.count == 0 || t_ns > k.last) k.last = t_ns;
    ++k.count;
    k.seen = now;
  }

  // Largest stamp that can be released at `now`; kNone when no stream holds anything back.
  // A stream seen once (period unknown) holds everything after its stamp until its next sample.
  int64_t Watermark(Clock::time_point now) const {
    int64_t w = kNone;
    for (const Stream& k : streams_) {
      if (k.count == 0 || now - k.seen > inactive_after_) continue;
      int64_t period = 0;
      if (k.nsteps > 0) period = *std::min_element(k.steps.begin(), k.steps.begin() + static_cast<std::ptrdiff_t>(k.nsteps));
      w = std::min(w, k.last + static_cast<int64_t>(kPredictFraction * static_cast<double>(period)));
    }
    return w;
  }

  // Predicted period of stream s (ns), 0 while unknown.
  int64_t period(size_t s) const {
    const Stream& k = streams_[s];
    return k.nsteps == 0 ? 0 : *std::min_element(k.steps.begin(), k.steps.begin() + static_cast<std::ptrdiff_t>(k.nsteps));
  }

 private:
  struct Stream {
    int64_t last = 0;
    int64_t count = 0;
    std::array<int64_t, kSteps> steps{};
    size_t next = 0, nsteps = 0;
    Clock::time_point seen{};
  };
  Clock::duration inactive_after_;
  std::array<Stream, N> streams_{};
};

}  // namespace skygvins::server
