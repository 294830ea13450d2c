#pragma once
// Multi-producer single-consumer bounded queue between DDS reader threads and a robot's worker.
// Policy: drop-newest. When the queue holds `capacity` items, or `heavy_capacity` heavy items
// (images), a new item is refused and the producer counts it as QUEUE_FULL; what is queued keeps
// its order and nothing already accepted is discarded. Memory is bounded by
// capacity * small item + heavy_capacity * largest image.
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>

namespace skygvins::server {

template <class T>
class BoundedQueue {
 public:
  BoundedQueue(size_t capacity, size_t heavy_capacity) : capacity_(capacity), heavy_capacity_(heavy_capacity) {}

  // False when full (the item is not taken).
  bool TryPush(T item, bool heavy) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (closed_ || items_.size() >= capacity_ || (heavy && heavy_ >= heavy_capacity_)) return false;
      items_.push_back(Slot{std::move(item), heavy});
      if (heavy) ++heavy_;
      if (items_.size() > high_water_) high_water_ = items_.size();
    }
    cv_.notify_one();
    return true;
  }

  // Moves everything queued into `out` (appending); waits up to `timeout` when empty.
  // Returns false once closed and drained.
  template <class Rep, class Period>
  bool PopAll(std::deque<T>* out, std::chrono::duration<Rep, Period> timeout) {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait_for(lock, timeout, [this] { return closed_ || !items_.empty(); });
    for (auto& s : items_) out->push_back(std::move(s.item));
    items_.clear();
    heavy_ = 0;
    return !(closed_ && out->empty());
  }

  void Close() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      closed_ = true;
    }
    cv_.notify_all();
  }

  size_t size() const {
    std::lock_guard<std::mutex> lock(mu_);
    return items_.size();
  }
  size_t high_water() const {
    std::lock_guard<std::mutex> lock(mu_);
    return high_water_;
  }
  size_t capacity() const { return capacity_; }

 private:
  struct Slot {
    T item;
    bool heavy;
  };
  const size_t capacity_;
  const size_t heavy_capacity_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Slot> items_;
  size_t heavy_ = 0;
  size_t high_water_ = 0;
  bool closed_ = false;
};

}  // namespace skygvins::server
