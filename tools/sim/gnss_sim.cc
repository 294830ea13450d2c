#include "tools/sim/sensor_hooks.h"

namespace skygvins::sim {

// GNSS observations need estimator/gnss (ephemerides, RINEX writers), not on main yet.
std::unique_ptr<SensorHook> MakeGnssHook(const SensorContext&, std::string* error) {
  if (error) *error = "GNSS simulation is not available in this build (needs estimator/gnss)";
  return nullptr;
}

}  // namespace skygvins::sim
