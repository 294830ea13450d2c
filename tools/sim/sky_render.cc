#include "tools/sim/sensor_hooks.h"

namespace skygvins::sim {

std::unique_ptr<SensorHook> MakeSkyHook(const SensorContext&, std::string* error) {
  if (error) *error = "sky rendering is not available in this build (needs estimator/camera)";
  return nullptr;
}

}  // namespace skygvins::sim
