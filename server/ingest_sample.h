#pragma once
// One validated DDS sample on its way from a reader thread to a robot's worker.
#include <chrono>
#include <cstdint>
#include <memory>
#include <variant>

#include "dds_featuresPubSubTypes.h"
#include "dds_gnssPubSubTypes.h"
#include "dds_imagePubSubTypes.h"
#include "dds_imuPubSubTypes.h"
#include "proto/dds_bus.h"

namespace skygvins::server {

// Images travel as shared_ptr so queues and the latest-sky-image slot never copy pixels.
using Payload = std::variant<skygvins_dds::ImuSample, std::shared_ptr<const skygvins_dds::CameraImage>,
                             skygvins_dds::FeatureFrame, std::shared_ptr<const skygvins_dds::SkyImage>,
                             skygvins_dds::GnssObsEpoch, skygvins_dds::KeplerEphemeris, skygvins_dds::GlonassEphemeris,
                             skygvins_dds::KlobucharIono>;

struct IngestSample {
  dds::Stream stream = dds::Stream::kImu;
  std::string sensor_id;
  int64_t stamp_ns = 0;     // sensor time
  int64_t publish_ns = 0;   // publisher wall clock (for latency)
  uint32_t seq = 0;         // writer sequence number (gaps = best-effort loss)
  int64_t transit_ns = 0;   // publish_ns -> DDS reader (wall clock, same host)
  std::chrono::steady_clock::time_point received;  // enqueued by the reader thread
  std::chrono::steady_clock::time_point popped;    // taken from the queue by the worker
  Payload payload;
  bool heavy() const { return stream == dds::Stream::kImage || stream == dds::Stream::kSkyImage; }
};

}  // namespace skygvins::server
