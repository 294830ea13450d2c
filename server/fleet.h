#pragma once
// The robots the server knows. A robot appears when it first publishes a valid sample, if it is
// allowed (robots.allowed) and the limit (robots.max_robots) is not reached; otherwise its samples
// are rejected UNKNOWN_ROBOT / ROBOT_LIMIT and counted under the robot label "_other" (so a
// spoofing publisher cannot grow the metrics without bound).
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "server/config.h"
#include "server/event_hub.h"
#include "server/robot.h"

namespace skygvins::server {

class Fleet {
 public:
  // Makes a robot's estimator (MakeEstimatorPort in the server; injected so the core does not link it).
  using PortFactory = std::function<std::unique_ptr<EstimatorPort>(const ServerConfig&, std::string* error)>;
  Fleet(const ServerConfig& config, EventHub* hub, PortFactory factory)
      : config_(config), hub_(hub), factory_(std::move(factory)) {}
  ~Fleet() { StopAll(); }

  // Finds or creates the robot; nullptr with *why when not admitted (or the estimator failed).
  std::shared_ptr<Robot> Admit(const std::string& robot_id, Verdict* why);
  std::shared_ptr<Robot> Find(const std::string& robot_id) const;
  std::vector<std::shared_ptr<Robot>> All() const;

  // Rejections of samples that could not be attributed to an admitted robot.
  void CountOther(dds::Stream stream, Reject reason);
  std::map<std::pair<std::string, std::string>, int64_t> OtherRejections() const;  // (stream, reason) -> n

  void StopAll();

 private:
  const ServerConfig config_;
  EventHub* hub_;
  PortFactory factory_;
  mutable std::mutex mu_;
  std::map<std::string, std::shared_ptr<Robot>> robots_;
  std::map<std::pair<std::string, std::string>, int64_t> other_;
  bool stopped_ = false;
};

}  // namespace skygvins::server
