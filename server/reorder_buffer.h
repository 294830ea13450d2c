#pragma once
// Bounded reorder buffer: items arrive in any order and leave in timestamp order once they are
// older than the newest item by `window_ns`, or earlier up to a watermark the owner knows is safe
// (ReleaseUpTo; see stream_watermark.h), or on Flush(). An item older than the last released
// one is refused (LATE). When full, the oldest pending item is released early (policy
// "release-oldest": nothing is lost, ordering may be imperfect for that item) and counted.
// Ties keep arrival order. Not thread-safe: owned by one worker.
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <vector>

namespace skygvins::server {

template <class T>
class ReorderBuffer {
 public:
  ReorderBuffer(int64_t window_ns, size_t capacity) : window_ns_(window_ns), capacity_(capacity) {}

  enum class PushResult { kOk, kLate };

  // `out` receives items released by this push (forced release when at capacity, or ready items).
  PushResult Push(int64_t t_ns, T item, const std::function<void(T&&)>& out) {
    if (released_any_ && t_ns < last_released_) {
      ++late_;
      return PushResult::kLate;
    }
    heap_.push(Entry{t_ns, seq_++, std::move(item)});
    if (t_ns > newest_) newest_ = t_ns;
    while (heap_.size() > capacity_) {
      ++forced_;
      Release(out);
    }
    Drain(out);
    return PushResult::kOk;
  }

  // Releases every item older than newest - window.
  void Drain(const std::function<void(T&&)>& out) {
    while (!heap_.empty() && heap_.top().t_ns <= newest_ - window_ns_) Release(out);
  }

  // Releases every item stamped <= t_ns (a watermark: nothing older can still arrive).
  void ReleaseUpTo(int64_t t_ns, const std::function<void(T&&)>& out) {
    while (!heap_.empty() && heap_.top().t_ns <= t_ns) Release(out);
  }

  // Releases everything (idle input, end of stream).
  void Flush(const std::function<void(T&&)>& out) {
    while (!heap_.empty()) Release(out);
  }

  size_t size() const { return heap_.size(); }
  size_t capacity() const { return capacity_; }
  int64_t late() const { return late_; }
  int64_t forced() const { return forced_; }
  int64_t last_released() const { return last_released_; }

 private:
  struct Entry {
    int64_t t_ns;
    uint64_t seq;
    T item;
  };
  struct Later {
    bool operator()(const Entry& a, const Entry& b) const { return a.t_ns != b.t_ns ? a.t_ns > b.t_ns : a.seq > b.seq; }
  };

  void Release(const std::function<void(T&&)>& out) {
    // priority_queue::top() is const; the entry is popped right after, so moving from it is safe.
    Entry& e = const_cast<Entry&>(heap_.top());
    const int64_t t = e.t_ns;
    T item = std::move(e.item);
    heap_.pop();
    if (!released_any_ || t > last_released_) last_released_ = t;
    released_any_ = true;
    out(std::move(item));
  }

  int64_t window_ns_;
  size_t capacity_;
  std::priority_queue<Entry, std::vector<Entry>, Later> heap_;
  uint64_t seq_ = 0;
  int64_t newest_ = std::numeric_limits<int64_t>::min() / 2;
  int64_t last_released_ = 0;
  bool released_any_ = false;
  int64_t late_ = 0;
  int64_t forced_ = 0;
};

}  // namespace skygvins::server
