#include "server/fleet.h"

#include <algorithm>

namespace skygvins::server {

std::shared_ptr<Robot> Fleet::Admit(const std::string& robot_id, Verdict* why) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = robots_.find(robot_id);
  if (it != robots_.end()) return it->second;
  if (stopped_) {
    *why = Verdict{Reject::kUnknownRobot, "server stopping"};
    return nullptr;
  }
  if (!config_.robots.allowed.empty() &&
      std::find(config_.robots.allowed.begin(), config_.robots.allowed.end(), robot_id) == config_.robots.allowed.end()) {
    *why = Verdict{Reject::kUnknownRobot, "robot '" + robot_id + "' is not in robots.allowed"};
    return nullptr;
  }
  if (static_cast<int>(robots_.size()) >= config_.robots.max_robots) {
    *why = Verdict{Reject::kRobotLimit, "robots.max_robots = " + std::to_string(config_.robots.max_robots) + " reached"};
    return nullptr;
  }
  std::string error;
  auto port = factory_(config_, &error);
  if (!port) {
    *why = Verdict{Reject::kEstimator, "ESTIMATOR_INIT: " + error};
    return nullptr;
  }
  auto r = std::make_shared<Robot>(robot_id, config_, std::move(port), hub_);
  robots_[robot_id] = r;
  return r;
}

std::shared_ptr<Robot> Fleet::Find(const std::string& robot_id) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = robots_.find(robot_id);
  return it == robots_.end() ? nullptr : it->second;
}

std::vector<std::shared_ptr<Robot>> Fleet::All() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::shared_ptr<Robot>> out;
  for (const auto& [k, r] : robots_) out.push_back(r);
  return out;
}

void Fleet::CountOther(dds::Stream stream, Reject reason) {
  std::lock_guard<std::mutex> lock(mu_);
  other_[{dds::StreamName(stream), RejectName(reason)}]++;
}

std::map<std::pair<std::string, std::string>, int64_t> Fleet::OtherRejections() const {
  std::lock_guard<std::mutex> lock(mu_);
  return other_;
}

void Fleet::StopAll() {
  std::vector<std::shared_ptr<Robot>> robots;
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopped_ = true;
    for (const auto& [k, r] : robots_) robots.push_back(r);
  }
  for (auto& r : robots) r->Stop();
}

}  // namespace skygvins::server
