#pragma once
// Fan-out of stream events (pose, health) from robot workers to SSE clients. A bounded ring of the
// most recent events: producers never block; a client that falls more than `capacity` events
// behind skips ahead (policy drop-oldest for that client) and is told how many it missed.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

namespace skygvins::server {

struct HubEvent {
  uint64_t seq = 0;
  std::string robot_id;
  std::string event;  // "pose" | "health" | "satellites"
  std::string data;   // JSON
};

class EventHub {
 public:
  explicit EventHub(size_t capacity = 2048) : capacity_(capacity) {}

  void Publish(std::string robot_id, std::string event, std::string data);

  // Events with seq > *cursor (appended to out), waiting up to `timeout`. *cursor advances;
  // *missed counts events that fell out of the ring before this client read them.
  void Wait(uint64_t* cursor, std::vector<HubEvent>* out, uint64_t* missed, std::chrono::milliseconds timeout);
  uint64_t head() const;
  void Close();
  bool closed() const;

 private:
  const size_t capacity_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<HubEvent> ring_;
  uint64_t next_seq_ = 1;
  bool closed_ = false;
};

}  // namespace skygvins::server
