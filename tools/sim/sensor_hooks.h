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

namespace skygvins::gnss {
class EphemerisStore;
}

namespace skygvins::sim {

struct SensorContext {
  const SimOptions& opt;
  const dataset::DatasetInfo& info;
  const World& world;
  const Trajectory& traj;
  const gnss::EphemerisStore* nav = nullptr;  // as read back from gnss/nav.rnx
};

// Builds the broadcast ephemerides (nominal or --nav shifted; may move opt->t_start_ns to the
// nav file's coverage), writes <out>/gnss/nav.rnx and reads it back into *store, so the simulator
// uses exactly the numbers a receiver reads.
bool PrepareGnssNav(SimOptions* opt, std::unique_ptr<gnss::EphemerisStore>* store, std::string* error);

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
