#pragma once
// One robot: its ingest queue (filled by DDS reader threads), its worker thread that owns the
// robot's estimator and consumes samples in timestamp order through a bounded reorder buffer, and
// the immutable view the worker publishes after every solve for the HTTP handlers (read with one
// atomic shared_ptr load, no lock on the hot path).
#include <array>
#include <atomic>
#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "client_sdk/api_types.h"
#include "server/bounded_queue.h"
#include "server/config.h"
#include "server/estimator_port.h"
#include "server/event_hub.h"
#include "server/ingest_sample.h"
#include "server/validate.h"

namespace skygvins::server {

using SteadyClock = std::chrono::steady_clock;

struct RobotView {
  std::string robot_id;
  uint64_t version = 0;
  SteadyClock::time_point published;
  std::string state = "INITIALIZING";
  api::Level level = api::Level::kOk;
  bool has_pose = false;
  api::Pose pose;
  SteadyClock::time_point pose_produced;
  std::string pose_json_head, pose_json_tail;  // pose JSON split around the age_s value
  api::SatelliteList satellites;
  std::string satellites_json;
  api::RobotHealth health;
  std::string health_json;
  std::shared_ptr<const SkyFrame> sky;
  double last_seen_s = 0;
  int64_t t_ns = 0;
  // Pose JSON with the age filled in at the time of the request.
  std::string PoseJson(SteadyClock::time_point now) const;
};

// Counters a robot keeps for health and /metrics.
struct StreamCounters {
  std::atomic<int64_t> received{0};   // samples offered (validated) for this stream
  std::atomic<int64_t> accepted{0};   // taken by the estimator
  std::atomic<int64_t> dropped{0};    // QUEUE_FULL
  std::atomic<int64_t> last_seen_ns{0};  // steady clock ns of the last sample
  std::atomic<int64_t> lost{0};       // gaps in the writer sequence numbers (best-effort loss)
  // Where lateness comes from: transit = reader wall clock - the publisher's publish_ns (same host
  // clock; DDS delivery incl. fragment repair), lag = how far the stamp trailed the robot's newest
  // stamp when the worker took it (> ingest.reorder_window_s means LATE). Maxima since start, ns.
  std::atomic<int64_t> transit_max_ns{0};
  std::atomic<int64_t> lag_max_ns{0};
  // Worker time spent in the estimator on this stream's samples (EstimatorPort::Feed), ns.
  std::atomic<int64_t> feed_ns_total{0};
  std::atomic<int64_t> feed_max_ns{0};
};

// Where one pose's publish -> API-visible latency went (seconds), for the input that produced it:
// transit (DDS, publisher -> reader thread), queue (reader -> the worker turns to it; the worker
// was busy with earlier input),
// reorder (held until every stream was past its stamp), feed (the estimator's processing of
// that input), visible (processed -> next snapshot published to the HTTP handlers).
struct PoseTrace {
  double total = 0, transit = 0, queue = 0, reorder = 0, feed = 0, visible = 0;
};

class Robot {
 public:
  Robot(std::string id, const ServerConfig& config, std::unique_ptr<EstimatorPort> port, EventHub* hub);
  ~Robot();
  Robot(const Robot&) = delete;
  Robot& operator=(const Robot&) = delete;

  // Reader threads. False if the queue refused it (counted as QUEUE_FULL).
  bool Offer(IngestSample&& s);
  // Counts a rejection per sensor and reason (reason label is RejectName or the estimator's reason).
  void CountReject(const std::string& sensor_id, dds::Stream stream, const std::string& reason, const std::string& message);

  std::shared_ptr<const RobotView> View() const { return view_.load(); }
  const std::string& id() const { return id_; }
  void Stop();

  struct RejectKey {
    std::string sensor;
    std::string stream;
    std::string reason;
    auto operator<=>(const RejectKey&) const = default;
  };
  std::map<RejectKey, int64_t> Rejections() const;
  const StreamCounters& counters(dds::Stream s) const { return counters_[static_cast<size_t>(s)]; }
  size_t queue_depth() const { return queue_.size(); }
  size_t queue_high_water() const { return queue_.high_water(); }
  int64_t reorder_forced() const { return reorder_forced_.load(); }
  // Publish->API-visible latency of poses (seconds) and its stages, most recent up to 4096.
  std::vector<double> Latencies() const;
  std::vector<PoseTrace> Traces() const;
  // Worker time (ns) in Publish() (estimator snapshot, JSON) since start, and the longest one.
  int64_t publish_ns_total() const { return publish_ns_total_.load(); }
  int64_t publish_max_ns() const { return publish_max_ns_.load(); }
  double last_solve_ms() const { return last_solve_ms_.load(); }

  // Ground truth a replay publishes (reader threads; never reaches the estimator). Bounded: the
  // newest kTruthCapacity points are kept; a point not newer than the last one is dropped.
  static constexpr size_t kTruthCapacity = 6000;  // 10 min at the replay's 10 Hz
  void AddTruth(int64_t t_ns, const std::array<double, 3>& p_ecef_m, uint32_t seq);
  // Points with t_ns > since_ns, oldest first; false when this robot never published truth.
  bool Truth(int64_t since_ns, std::vector<api::TruthPoint>* out) const;

 private:
  void Run();
  void CountArrival(dds::Stream stream, uint32_t seq, int64_t publish_ns);
  void Feed(IngestSample&& s);
  void Publish(SteadyClock::time_point now);
  api::HealthComponent IngestHealth(SteadyClock::time_point now) const;

  const std::string id_;
  const ServerConfig config_;
  std::unique_ptr<EstimatorPort> port_;
  EventHub* hub_;
  BoundedQueue<IngestSample> queue_;
  std::atomic<std::shared_ptr<const RobotView>> view_;
  std::atomic<bool> stop_{false};
  std::thread thread_;

  std::array<StreamCounters, dds::kNumStreams> counters_;
  std::array<std::atomic<uint32_t>, dds::kNumStreams> last_seq_{};
  // Newest stamp per stream refused by the full queue: the stream still advanced, so the worker's
  // watermark must not wait for that sample (it would hold every stream for the full window).
  std::array<std::atomic<int64_t>, dds::kNumStreams> dropped_stamp_ns_{};
  std::array<std::atomic<bool>, dds::kNumStreams> have_seq_{};
  mutable std::mutex reject_mu_;
  std::map<RejectKey, int64_t> rejections_;
  std::string last_reject_message_;
  SteadyClock::time_point last_reject_time_{};
  std::atomic<int64_t> reorder_forced_{0};
  std::atomic<double> last_solve_ms_{0};
  mutable std::mutex truth_mu_;
  std::deque<api::TruthPoint> truth_;
  bool has_truth_ = false;

  // Worker-thread state.
  int64_t newest_stamp_ns_ = 0;
  SteadyClock::time_point newest_wall_{};
  // Inputs that produce poses (feature frames, images, GNSS epochs) by stamp, for PoseTrace.
  struct InputTrace {
    int64_t publish_ns = 0, transit_ns = 0;
    SteadyClock::time_point received, popped, fed_begin, fed_end;
  };
  std::map<int64_t, InputTrace> input_by_stamp_;
  uint64_t version_ = 0;
  SteadyClock::time_point last_health_event_{};
  mutable std::mutex latency_mu_;
  std::vector<PoseTrace> traces_;
  size_t latency_next_ = 0;
  std::atomic<int64_t> publish_ns_total_{0};
  std::atomic<int64_t> publish_max_ns_{0};
};

}  // namespace skygvins::server
