#pragma once
// Internal interface between the simulator loop and the heavier sensor models (GNSS, sky camera),
// which live in their own translation units.
#include <memory>
#include <string>

#include "estimator/common/time.h"
#include "tools/dataset/dataset_info.h"
#include "tools/sim/simulator.h"
#include "tools/sim/trajectory.h"
#include "tools/sim/world.h"

namespace skygvins::sim {

struct SensorContext {
  const SimOptions& opt;
  const dataset::DatasetInfo& info;
  const World& world;
  const Trajectory& traj;
};

class SensorHook {
 public:
  virtual ~SensorHook() = default;
  virtual bool Step(TimeNs t_ns, std::string* error) = 0;  // one epoch / frame at t_ns
  virtual bool Finish(std::string* error) = 0;            // flush and close files
};

// nullptr with *error set on failure.
std::unique_ptr<SensorHook> MakeGnssHook(const SensorContext& ctx, std::string* error);
std::unique_ptr<SensorHook> MakeSkyHook(const SensorContext& ctx, std::string* error);

}  // namespace skygvins::sim
