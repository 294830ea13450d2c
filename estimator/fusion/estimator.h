#pragma once
// skygvins::Estimator — the one facade the server and the tools call (issue 6).
//
// Feed timestamped inputs in any arrival order: an input is held in a reorder buffer until it is
// older than the newest input by options.reorder_window_ns, then processed in time order. Anything
// older than what was already processed is rejected LATE. Every Add* returns an InputStatus with a
// machine-readable reason; nothing non-finite gets past it. The estimator never waits for a
// sensor: it runs on what it has (IMU + camera as VIO, GNSS when present and fresh, the sky mask
// when a sky image is near the GNSS epoch) and says in Snapshot().state_reason / health why it is
// in the state it is in.
//
// Not thread-safe: one owner thread per estimator (the server's per-robot worker). No I/O.
// Heavy headers (Ceres, OpenCV) stay out of this header on purpose.
#include <memory>
#include <string>
#include <vector>

#include "estimator/fusion/options.h"
#include "estimator/fusion/types.h"
#include "estimator/gnss/ephemeris.h"
#include "estimator/gnss/observation.h"
#include "estimator/vio/vio_types.h"

namespace skygvins::fusion {

// Input counters (accepted and rejected per sensor and reason) for health and metrics.
struct InputCounters {
  struct PerSensor {
    int64_t accepted = 0;
    int64_t rejected[kNumInputReasons] = {};  // indexed by InputReason
  };
  PerSensor imu, features, image, gnss, ephemeris, sky;
};

class Estimator {
 public:
  // Options must Validate(); use Create() for a checked construction that reports why not.
  explicit Estimator(const EstimatorOptions& options);
  ~Estimator();
  Estimator(const Estimator&) = delete;
  Estimator& operator=(const Estimator&) = delete;

  // nullptr and *why (naming the field) if the options are invalid.
  static std::unique_ptr<Estimator> Create(const EstimatorOptions& options, std::string* why);

  InputStatus AddImu(const ImuSample& sample);
  InputStatus AddFeatureFrame(const FeatureFrame& frame);
  InputStatus AddImage(const ImageView& image);          // grayscale forward image (raw front end)
  InputStatus AddGnssEpoch(const gnss::ObsEpoch& epoch);
  InputStatus AddEphemeris(const gnss::KeplerEphemeris& eph);   // GPS / Galileo / BeiDou / QZSS
  InputStatus AddEphemeris(const gnss::GlonassEphemeris& eph);
  // Broadcast ionosphere coefficients (nav header / SFRBX); without them Klobuchar uses documented
  // defaults and GNSS health says so.
  InputStatus AddIonosphere(const gnss::KlobucharParams& gps_iono);
  InputStatus AddSkyImage(const ImageView& image);       // up-looking fisheye, grey or colour

  // Processes every buffered input regardless of the reorder window (end of a stream / replay).
  void Flush();

  // Latest estimate, satellites, state and health. Health ages are measured in sensor time
  // against the newest input seen; pass now_ns (same clock as the inputs) to age against a
  // wall-clock-derived time instead (the server does, so a stopped stream turns STALE).
  EstimatorSnapshot Snapshot() const;
  EstimatorSnapshot Snapshot(TimeNs now_ns) const;

  // Poses produced since the last call, one per processed camera frame (or per GNSS epoch when
  // no camera is running), oldest first. Used by `skygvins run` and the server's stream.
  std::vector<PoseEstimate> TakeNewPoses();

  // Latest sky mask used for verdicts (255 = sky, 0 = not sky), empty when none. For display.
  struct SkyMask {
    TimeNs t_ns = 0;
    int width = 0;
    int height = 0;
    std::vector<uint8_t> data;  // row-major, width * height
    bool valid = false;
    std::string reason;         // why the mask is invalid (too dark, uniform, ...)
  };
  const SkyMask& LastSkyMask() const;

  const InputCounters& counters() const;
  const EstimatorOptions& options() const;
  // Every window solve so far (build, solve, marginalization times, Ceres iterations), oldest
  // first, for `skygvins run` and benchmarks; empty before the VIO runs. A copy.
  std::vector<vio::SolveTiming> SolveTimings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skygvins::fusion

namespace skygvins {
using Estimator = fusion::Estimator;
using EstimatorOptions = fusion::EstimatorOptions;
using EstimatorSnapshot = fusion::EstimatorSnapshot;
}  // namespace skygvins
