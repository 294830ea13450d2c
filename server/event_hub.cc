#include "server/event_hub.h"

namespace skygvins::server {

void EventHub::Publish(std::string robot_id, std::string event, std::string data) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    ring_.push_back(HubEvent{next_seq_++, std::move(robot_id), std::move(event), std::move(data)});
    while (ring_.size() > capacity_) ring_.pop_front();
  }
  cv_.notify_all();
}

void EventHub::Wait(uint64_t* cursor, std::vector<HubEvent>* out, uint64_t* missed, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait_for(lock, timeout, [&] { return closed_ || (!ring_.empty() && ring_.back().seq > *cursor); });
  if (ring_.empty()) return;
  if (ring_.front().seq > *cursor + 1) {
    *missed += ring_.front().seq - *cursor - 1;
    *cursor = ring_.front().seq - 1;
  }
  for (const auto& e : ring_) {
    if (e.seq > *cursor) out->push_back(e);
  }
  *cursor = ring_.back().seq;
}

uint64_t EventHub::head() const {
  std::lock_guard<std::mutex> lock(mu_);
  return next_seq_ - 1;
}

void EventHub::Close() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    closed_ = true;
  }
  cv_.notify_all();
}

bool EventHub::closed() const {
  std::lock_guard<std::mutex> lock(mu_);
  return closed_;
}

}  // namespace skygvins::server
