#pragma once
// The paper's Fig. 2 view of a robot's sky: the latest sky image, non-sky pixels of the mask
// tinted, each back-projected satellite drawn (green LOS, red NLOS, yellow UNKNOWN) and labelled.
#include <string>

#include "client_sdk/api_types.h"
#include "server/estimator_port.h"

namespace skygvins::server {

// PNG bytes into *png; false with *error when the frame has no usable image.
bool RenderSkyPng(const SkyFrame& frame, const api::SatelliteList& sats, std::string* png, std::string* error);

}  // namespace skygvins::server
