#pragma once
// Bounded reorder buffer: inputs are held until they are older than the newest input by the
// window, then released in (time, arrival) order. Tracks the release watermark (LATE) and recent
// (sensor, t_ns) pairs (DUPLICATE). Generic over the payload so it is testable on its own.
#include <cstdint>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "estimator/common/time.h"
#include "estimator/fusion/types.h"

namespace skygvins::fusion {

template <typename Payload>
class ReorderBuffer {
 public:
  struct Item {
    TimeNs t_ns = 0;
    int sensor = 0;
    Payload payload;
  };

  ReorderBuffer(TimeNs window_ns, size_t capacity) : window_ns_(window_ns), capacity_(capacity) {}

  // Checks LATE / DUPLICATE for (sensor, t_ns) without inserting.
  InputReason Check(int sensor, TimeNs t_ns) const {
    auto it = seen_.find(sensor);
    if (it != seen_.end() && it->second.count(t_ns)) return InputReason::kDuplicate;
    if (released_any_ && t_ns < watermark_) return InputReason::kLate;
    return InputReason::kAccepted;
  }

  // Inserts (after Check passed). Returns true if an old item had to be dropped (capacity).
  bool Push(int sensor, TimeNs t_ns, Payload payload) {
    seen_[sensor].insert(t_ns);
    items_.emplace(Key{t_ns, seq_++}, Item{t_ns, sensor, std::move(payload)});
    if (t_ns > newest_) newest_ = t_ns;
    bool dropped = false;
    while (items_.size() > capacity_) {
      watermark_ = std::max(watermark_, items_.begin()->first.first);
      released_any_ = true;
      items_.erase(items_.begin());
      dropped = true;
    }
    return dropped;
  }

  // Releases items with t_ns <= newest - window (all of them if flush), in order.
  std::vector<Item> Release(bool flush) {
    std::vector<Item> out;
    const TimeNs limit = newest_ - window_ns_;
    while (!items_.empty() && (flush || items_.begin()->first.first <= limit)) {
      auto node = items_.extract(items_.begin());
      watermark_ = std::max(watermark_, node.key().first);
      released_any_ = true;
      out.push_back(std::move(node.mapped()));
    }
    Prune();
    return out;
  }

  // Forget everything (explicit reset after a clock jump).
  void Reset() {
    items_.clear();
    seen_.clear();
    newest_ = 0;
    watermark_ = 0;
    released_any_ = false;
  }

  TimeNs newest() const { return newest_; }
  TimeNs watermark() const { return watermark_; }
  size_t size() const { return items_.size(); }

 private:
  using Key = std::pair<TimeNs, uint64_t>;
  void Prune() {
    // Keep duplicate memory for 2 windows below the watermark (older ones are LATE anyway).
    const TimeNs keep_from = watermark_ - 2 * window_ns_ - 1;
    for (auto& [sensor, set] : seen_) set.erase(set.begin(), set.lower_bound(keep_from));
  }

  TimeNs window_ns_;
  size_t capacity_;
  std::map<Key, Item> items_;
  std::map<int, std::set<TimeNs>> seen_;
  TimeNs newest_ = 0;
  TimeNs watermark_ = 0;
  bool released_any_ = false;
  uint64_t seq_ = 0;
};

}  // namespace skygvins::fusion
