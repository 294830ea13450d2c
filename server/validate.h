#pragma once
// Validation of every DDS sample at the server boundary (before it reaches a queue): finite
// values, sane sizes, ids and timestamps. Each rejection carries a machine-readable reason and the
// offending field, and is counted per robot, sensor and reason by the caller.
#include <cstdint>
#include <string>
#include <string_view>

#include "dds_featuresPubSubTypes.h"
#include "dds_gnssPubSubTypes.h"
#include "dds_imagePubSubTypes.h"
#include "dds_imuPubSubTypes.h"
#include "dds_truthPubSubTypes.h"

namespace skygvins::server {

enum class Reject : uint8_t {
  kNone = 0,
  kNonFinite,      // NaN/Inf in a field
  kBadTimestamp,   // zero, negative or beyond the representable sensor-time range
  kInvalidSize,    // image/step/pixel-count or sequence length inconsistent or out of bounds
  kInvalidValue,   // finite but physically impossible
  kInvalidId,      // robot or sensor id not [A-Za-z0-9_.-]{1,64}
  kUnknownRobot,   // robot not in robots.allowed
  kRobotLimit,     // robots.max_robots reached
  kQueueFull,      // the robot's ingest queue is full (drop-newest policy)
  kLate,           // older than what the reorder buffer already released
  kClockJump,      // far ahead of the robot's newest sample (ingest.max_future_s)
  kEstimator,      // the estimator refused it (its own reason is kept in the message)
};
inline constexpr int kNumRejects = 12;
const char* RejectName(Reject r);  // "NON_FINITE", ...

struct Verdict {
  Reject reason = Reject::kNone;
  std::string message;  // names the field: "imu.gyro_radps.x = nan"
  bool ok() const { return reason == Reject::kNone; }
};

// Robot and sensor ids: 1..64 chars of [A-Za-z0-9_.-].
bool ValidRobotId(std::string_view id);

// Largest sensor timestamp accepted: 2100-01-01 in GPST ns (2^62 ~ year 2126 would also do; we
// keep a round, documented date: 3'755'289'600 s after 1980-01-06).
inline constexpr int64_t kMaxStampNs = 3'755'289'600LL * 1'000'000'000LL;

Verdict Validate(const skygvins_dds::ImuSample& s);
Verdict Validate(const skygvins_dds::CameraImage& s);
Verdict Validate(const skygvins_dds::SkyImage& s);
Verdict Validate(const skygvins_dds::FeatureFrame& s);
Verdict Validate(const skygvins_dds::GnssObsEpoch& s);
Verdict Validate(const skygvins_dds::KeplerEphemeris& s);
Verdict Validate(const skygvins_dds::GlonassEphemeris& s);
Verdict Validate(const skygvins_dds::KlobucharIono& s);
Verdict Validate(const skygvins_dds::GroundTruthPose& s);

}  // namespace skygvins::server
