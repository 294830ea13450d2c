#pragma once
// DDS readers of every stream. Listener threads only validate, admit the robot and enqueue;
// every rejection is counted per robot, sensor and reason.
#include <memory>
#include <string>

#include "server/config.h"
#include "server/fleet.h"

namespace skygvins::server {

class DdsIngest {
 public:
  // nullptr and *error if the participant or a reader cannot be created.
  static std::unique_ptr<DdsIngest> Start(const ServerConfig& config, Fleet* fleet, std::string* error);
  ~DdsIngest();
  // Deletes readers and the participant (no callbacks after this returns).
  void Stop();
  // Matched remote writers over all streams.
  int MatchedWriters() const;
  int64_t samples() const;

 private:
  DdsIngest() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skygvins::server
