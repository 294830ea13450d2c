#pragma once
// The one place where the server meets the estimator: a robot's worker feeds every sample in
// timestamp order into an EstimatorPort and reads its output. fusion_port.cc implements it with
// skygvins::Estimator (estimator/fusion); nothing else in server/ includes estimator headers.
#include <memory>
#include <string>
#include <vector>

#include "client_sdk/api_types.h"
#include "server/config.h"
#include "server/ingest_sample.h"
#include "server/validate.h"

namespace skygvins::server {

// Latest sky mask and the image it came from, for /sky.png.
struct SkyFrame {
  std::shared_ptr<const skygvins_dds::SkyImage> image;
  int mask_width = 0, mask_height = 0;
  std::vector<uint8_t> mask;  // 255 sky, 0 not sky; empty when none
  bool mask_valid = false;
  std::string mask_reason;
};

struct PortOutput {
  bool has_pose = false;
  api::Pose pose;                         // robot_id, age_s filled by the caller
  api::SatelliteList satellites;
  std::string state;                      // INITIALIZING, VIO, GNSS_VIO, DEGRADED, LOST
  std::string waiting_for;
  std::vector<api::HealthComponent> components;
  double last_solve_ms = 0;
  std::vector<api::Pose> new_poses;       // produced since the last Output() (for the stream)
  std::shared_ptr<const SkyFrame> sky;    // null until a sky image was seen
};

class EstimatorPort {
 public:
  virtual ~EstimatorPort() = default;
  // Feeds one sample (timestamp order). A refusal comes back as kEstimator with its reason.
  virtual Verdict Feed(const IngestSample& s) = 0;
  // Processes whatever the estimator still buffers (idle input).
  virtual void Flush() = 0;
  // Output aged against sensor_now_ns (the robot's sensor clock extrapolated by wall time).
  virtual PortOutput Output(int64_t sensor_now_ns) = 0;
};

// nullptr and *error when the estimator options derived from the config are invalid.
std::unique_ptr<EstimatorPort> MakeEstimatorPort(const ServerConfig& config, std::string* error);

}  // namespace skygvins::server
