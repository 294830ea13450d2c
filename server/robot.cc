#include "server/robot.h"

#include <algorithm>
#include <cmath>
#include <deque>

#include "client_sdk/api_json.h"
#include "server/reorder_buffer.h"
#include "server/stream_watermark.h"

namespace skygvins::server {

namespace {
int64_t SteadyNs(SteadyClock::time_point t) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}
double Seconds(SteadyClock::duration d) { return std::chrono::duration<double>(d).count(); }
constexpr size_t kLatencySamples = 4096;
void AtomicMax(std::atomic<int64_t>& a, int64_t v) {
  int64_t cur = a.load();
  while (v > cur && !a.compare_exchange_weak(cur, v)) {
  }
}
}  // namespace

std::string RobotView::PoseJson(SteadyClock::time_point now) const {
  const double age = std::max(0.0, Seconds(now - pose_produced));
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f", age);
  return pose_json_head + buf + pose_json_tail;
}

Robot::Robot(std::string id, const ServerConfig& config, std::unique_ptr<EstimatorPort> port, EventHub* hub)
    : id_(std::move(id)),
      config_(config),
      port_(std::move(port)),
      hub_(hub),
      queue_(static_cast<size_t>(config.ingest.queue_capacity), static_cast<size_t>(config.ingest.image_queue_capacity)) {
  auto v = std::make_shared<RobotView>();
  v->robot_id = id_;
  v->health.robot_id = id_;
  v->health.state = "INITIALIZING";
  v->health.waiting_for = "no data yet";
  v->health_json = api::ToJson(v->health);
  v->satellites.robot_id = id_;
  v->satellites_json = api::ToJson(v->satellites);
  v->published = SteadyClock::now();
  view_.store(v);
  thread_ = std::thread([this] { Run(); });
}

Robot::~Robot() { Stop(); }

void Robot::Stop() {
  stop_ = true;
  queue_.Close();
  if (thread_.joinable()) thread_.join();
}

void Robot::CountArrival(dds::Stream stream, uint32_t seq, int64_t publish_ns) {
  const size_t i = static_cast<size_t>(stream);
  auto& c = counters_[i];
  c.received++;
  c.last_seen_ns = SteadyNs(SteadyClock::now());
  if (publish_ns > 0) AtomicMax(c.transit_max_ns, dds::WallClockNs() - publish_ns);
  if (have_seq_[i].exchange(true)) {
    const uint32_t prev = last_seq_[i].exchange(seq);
    const uint32_t gap = seq - prev;  // unsigned: wraps correctly
    if (gap > 1 && gap < (1u << 20)) c.lost += gap - 1;
  } else {
    last_seq_[i] = seq;
  }
}

void Robot::AddTruth(int64_t t_ns, const std::array<double, 3>& p_ecef_m, uint32_t seq) {
  CountArrival(dds::Stream::kGroundTruth, seq, 0);
  std::lock_guard<std::mutex> lock(truth_mu_);
  has_truth_ = true;
  if (!truth_.empty() && t_ns <= truth_.back().t_ns) return;
  truth_.push_back(api::TruthPoint{t_ns, p_ecef_m});
  while (truth_.size() > kTruthCapacity) truth_.pop_front();
}

bool Robot::Truth(int64_t since_ns, std::vector<api::TruthPoint>* out) const {
  std::lock_guard<std::mutex> lock(truth_mu_);
  auto it = std::upper_bound(truth_.begin(), truth_.end(), since_ns,
                             [](int64_t t, const api::TruthPoint& p) { return t < p.t_ns; });
  out->assign(it, truth_.end());
  return has_truth_;
}

bool Robot::Offer(IngestSample&& s) {
  const size_t i = static_cast<size_t>(s.stream);
  auto& c = counters_[i];
  CountArrival(s.stream, s.seq, s.publish_ns);
  const std::string sensor = s.sensor_id;
  const dds::Stream stream = s.stream;
  const bool heavy = s.heavy();
  const int64_t stamp = s.stamp_ns;
  if (!queue_.TryPush(std::move(s), heavy)) {
    c.dropped++;
    AtomicMax(dropped_stamp_ns_[i], stamp);
    CountReject(sensor, stream, RejectName(Reject::kQueueFull), "ingest queue full (drop-newest)");
    return false;
  }
  return true;
}

void Robot::CountReject(const std::string& sensor_id, dds::Stream stream, const std::string& reason,
                        const std::string& message) {
  std::lock_guard<std::mutex> lock(reject_mu_);
  rejections_[RejectKey{sensor_id, dds::StreamName(stream), reason}]++;
  last_reject_message_ = std::string(dds::StreamName(stream)) + "/" + sensor_id + ": " + reason + ": " + message;
  last_reject_time_ = SteadyClock::now();
}

std::map<Robot::RejectKey, int64_t> Robot::Rejections() const {
  std::lock_guard<std::mutex> lock(reject_mu_);
  return rejections_;
}

std::vector<double> Robot::Latencies() const {
  std::lock_guard<std::mutex> lock(latency_mu_);
  std::vector<double> out;
  out.reserve(traces_.size());
  for (const PoseTrace& t : traces_) out.push_back(t.total);
  return out;
}

std::vector<PoseTrace> Robot::Traces() const {
  std::lock_guard<std::mutex> lock(latency_mu_);
  return traces_;
}

void Robot::Run() {
  const int64_t window_ns = static_cast<int64_t>(config_.ingest.reorder_window_s * 1e9);
  ReorderBuffer<IngestSample> reorder(window_ns, static_cast<size_t>(config_.ingest.reorder_capacity));
  // Early release once every active stream is past a sample (see stream_watermark.h). For the
  // first window of sensor time only the window applies, so every stream can show up first.
  StreamWatermark<dds::kNumStreams> watermark(std::chrono::duration_cast<SteadyClock::duration>(
      std::chrono::duration<double>(config_.robots.stale_after_s)));
  int64_t first_stamp = 0;
  std::deque<IngestSample> batch;
  const auto idle_flush = std::chrono::duration<double>(std::max(0.2, 2 * config_.ingest.reorder_window_s));
  SteadyClock::time_point last_input = SteadyClock::now();
  SteadyClock::time_point last_publish{};
  const auto snapshot_interval = std::chrono::duration<double>(config_.estimator.snapshot_interval_s);
  // A batch can hold seconds of input when the worker fell behind; poses it produces become
  // visible at the snapshot interval while it is processed, not only after the whole batch.
  const auto maybe_publish = [&] {
    const auto t = SteadyClock::now();
    if (t - last_publish >= snapshot_interval) {
      Publish(t);
      last_publish = t;
    }
  };
  // One release can feed many samples (several VIO solves): check the snapshot after each.
  const auto feed = [&](IngestSample&& s) {
    Feed(std::move(s));
    maybe_publish();
  };
  bool flushed = true;
  std::array<int64_t, dds::kNumStreams> dropped{};
  while (true) {
    // Stamps refused by the full queue so far: read before taking the queue, applied after the
    // batch (so every sample queued before a drop is in the reorder buffer first).
    for (size_t i = 0; i < dropped.size(); ++i) dropped[i] = dropped_stamp_ns_[i].exchange(0);
    const bool open = queue_.PopAll(&batch, std::chrono::milliseconds(20));
    const auto now = SteadyClock::now();
    for (auto& s : batch) {
      s.popped = SteadyClock::now();  // the worker turns to it (after the batch's earlier items)
      const size_t i = static_cast<size_t>(s.stream);
      // Ephemerides are not sensor-timed (their stamp is the decode time); they skip the
      // clock checks and the reorder buffer: the estimator needs them before the epochs they serve.
      if (s.stream == dds::Stream::kKeplerEph || s.stream == dds::Stream::kGlonassEph || s.stream == dds::Stream::kIono) {
        Feed(std::move(s));
        continue;
      }
      if (newest_stamp_ns_ > 0 && s.stamp_ns > newest_stamp_ns_ + static_cast<int64_t>(config_.ingest.max_future_s * 1e9)) {
        CountReject(s.sensor_id, s.stream, RejectName(Reject::kClockJump),
                    "stamp " + std::to_string(s.stamp_ns) + " is more than ingest.max_future_s ahead of the newest sample");
        continue;
      }
      const int64_t forced_before = reorder.forced();
      const std::string sensor = s.sensor_id;
      const dds::Stream stream = s.stream;
      const int64_t stamp = s.stamp_ns;
      if (newest_stamp_ns_ > stamp) AtomicMax(counters_[i].lag_max_ns, newest_stamp_ns_ - stamp);
      watermark.Observe(i, stamp, now);
      if (first_stamp == 0) first_stamp = stamp;
      if (reorder.Push(stamp, std::move(s), feed) == ReorderBuffer<IngestSample>::PushResult::kLate) {
        CountReject(sensor, stream, RejectName(Reject::kLate), "stamp " + std::to_string(stamp) + " older than already processed input");
      } else if (stamp > newest_stamp_ns_) {
        newest_stamp_ns_ = stamp;
        newest_wall_ = now;
      }
      reorder_forced_ += reorder.forced() - forced_before;
      maybe_publish();
    }
    // After this batch, which holds everything queued before those drops.
    for (size_t i = 0; i < dropped.size(); ++i) {
      if (dropped[i] > 0) watermark.Observe(i, dropped[i], now);
    }
    if (!batch.empty()) {
      last_input = now;
      flushed = false;
      if (config_.ingest.watermark && newest_stamp_ns_ - first_stamp >= window_ns) {
        const int64_t forced_before = reorder.forced();
        reorder.ReleaseUpTo(watermark.Watermark(now), feed);
        reorder_forced_ += reorder.forced() - forced_before;
      }
    }
    batch.clear();
    if (!flushed && now - last_input > idle_flush) {
      reorder.Flush(feed);
      port_->Flush();
      flushed = true;
    }
    maybe_publish();
    if (!open || stop_.load()) break;
  }
}

void Robot::Feed(IngestSample&& s) {
  const auto t0 = SteadyClock::now();
  const Verdict v = port_->Feed(s);
  const auto t1 = SteadyClock::now();
  auto& c = counters_[static_cast<size_t>(s.stream)];
  const int64_t feed_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count();
  c.feed_ns_total += feed_ns;
  AtomicMax(c.feed_max_ns, feed_ns);
  if (s.stream == dds::Stream::kFeatures || s.stream == dds::Stream::kGnssObs || s.stream == dds::Stream::kImage) {
    input_by_stamp_[s.stamp_ns] = InputTrace{s.publish_ns, s.transit_ns, s.received, s.popped, t0, t1};
    while (input_by_stamp_.size() > 512) input_by_stamp_.erase(input_by_stamp_.begin());
  }
  if (v.ok()) {
    c.accepted++;
    return;
  }
  // Estimator reasons come as "NAME: message"; the name is the reason label.
  std::string reason = RejectName(v.reason);
  std::string message = v.message;
  if (v.reason == Reject::kEstimator) {
    const size_t colon = v.message.find(':');
    if (colon != std::string::npos) {
      reason = v.message.substr(0, colon);
      message = v.message.substr(std::min(v.message.size(), colon + 2));
    }
  }
  CountReject(s.sensor_id, s.stream, reason, message);
}

api::HealthComponent Robot::IngestHealth(SteadyClock::time_point now) const {
  api::HealthComponent c;
  c.name = "ingest";
  int64_t dropped = 0, lost = 0;
  double newest_age = 1e9;
  for (size_t i = 0; i < counters_.size(); ++i) {
    const auto& k = counters_[i];
    dropped += k.dropped.load();
    lost += k.lost.load();
    if (k.received.load() > 0 && i != static_cast<size_t>(dds::Stream::kKeplerEph) &&
        i != static_cast<size_t>(dds::Stream::kGlonassEph) && i != static_cast<size_t>(dds::Stream::kIono) &&
        i != static_cast<size_t>(dds::Stream::kGroundTruth)) {
      const double age = static_cast<double>(SteadyNs(now) - k.last_seen_ns.load()) * 1e-9;
      newest_age = std::min(newest_age, age);
      const std::string n = dds::StreamName(static_cast<dds::Stream>(i));
      c.values[n + "_age_s"] = age;
      c.values[n + "_received"] = static_cast<double>(k.received.load());
      c.values[n + "_lag_max_s"] = static_cast<double>(k.lag_max_ns.load()) * 1e-9;
    }
  }
  int64_t rejected = 0;
  std::string last_msg;
  double last_reject_age = -1;
  {
    std::lock_guard<std::mutex> lock(reject_mu_);
    for (const auto& [k, n] : rejections_) rejected += n;
    last_msg = last_reject_message_;
    if (rejected > 0) last_reject_age = Seconds(now - last_reject_time_);
  }
  c.values["queue_depth"] = static_cast<double>(queue_.size());
  c.values["queue_capacity"] = static_cast<double>(queue_.capacity());
  c.values["dropped"] = static_cast<double>(dropped);
  c.values["lost"] = static_cast<double>(lost);
  c.values["rejected"] = static_cast<double>(rejected);
  c.values["reorder_forced"] = static_cast<double>(reorder_forced_.load());
  if (newest_age >= config_.robots.stale_after_s) {
    c.level = api::Level::kStale;
    char buf[96];
    std::snprintf(buf, sizeof(buf), "no sample for %.1f s (robots.stale_after_s = %.1f)", newest_age, config_.robots.stale_after_s);
    c.message = buf;
  } else if (last_reject_age >= 0 && last_reject_age < 10.0) {
    c.level = api::Level::kWarn;
    c.message = "recent rejection: " + last_msg;
  } else if (queue_.size() * 2 > queue_.capacity()) {
    c.level = api::Level::kWarn;
    c.message = "ingest queue over half full";
  } else {
    c.message = "receiving";
  }
  return c;
}

void Robot::Publish(SteadyClock::time_point now) {
  const auto t_begin = SteadyClock::now();
  // The robot's sensor clock, extrapolated by wall time since the newest sample, so that a stopped
  // stream ages (and turns STALE) even though no new sensor time arrives.
  const int64_t sensor_now = newest_stamp_ns_ == 0 ? 0 : newest_stamp_ns_ + (SteadyNs(now) - SteadyNs(newest_wall_));
  PortOutput out = port_->Output(sensor_now);
  last_solve_ms_ = out.last_solve_ms;
  auto prev = view_.load();
  auto v = std::make_shared<RobotView>();
  v->robot_id = id_;
  v->version = ++version_;
  v->published = now;
  v->state = out.state;
  v->t_ns = out.has_pose ? out.pose.t_ns : 0;
  if (out.has_pose) {
    out.pose.robot_id = id_;
    v->has_pose = true;
    v->pose = out.pose;
    v->pose_produced = (prev->has_pose && prev->pose.t_ns == out.pose.t_ns) ? prev->pose_produced : now;
    out.pose.age_s = 0.0;
    const std::string j = api::ToJson(out.pose);
    const std::string key = "\"age_s\":";
    const size_t at = j.find(key);
    const size_t end = j.find_first_of(",}", at + key.size());
    v->pose_json_head = j.substr(0, at + key.size());
    v->pose_json_tail = j.substr(end);
  }
  out.satellites.robot_id = id_;
  v->satellites = out.satellites;
  v->satellites_json = api::ToJson(out.satellites);
  v->sky = out.sky;
  int64_t last_seen = 0;
  for (const auto& c : counters_) last_seen = std::max(last_seen, c.last_seen_ns.load());
  v->last_seen_s = last_seen == 0 ? -1 : static_cast<double>(SteadyNs(now) - last_seen) * 1e-9;

  api::RobotHealth& h = v->health;
  h.robot_id = id_;
  h.state = out.state;
  h.waiting_for = out.waiting_for;
  h.components = std::move(out.components);
  h.components.push_back(IngestHealth(now));
  h.level = api::Level::kOk;
  for (const auto& c : h.components) h.level = api::Worst(h.level, c.level);
  v->level = h.level;
  v->health_json = api::ToJson(h);

  view_.store(v);
  // Publish->API-visible latency: the pose's stamp is the stamp of the input that produced it.
  const int64_t wall_ns = dds::WallClockNs();
  const auto visible = SteadyClock::now();
  for (auto& p : out.new_poses) {
    p.robot_id = id_;
    auto it = input_by_stamp_.find(p.t_ns);
    if (it == input_by_stamp_.end() || it->second.publish_ns <= 0) continue;
    const InputTrace& in = it->second;
    PoseTrace t;
    t.total = static_cast<double>(wall_ns - in.publish_ns) * 1e-9;
    t.transit = static_cast<double>(in.transit_ns) * 1e-9;
    t.queue = Seconds(in.popped - in.received);
    t.reorder = Seconds(in.fed_begin - in.popped);
    t.feed = Seconds(in.fed_end - in.fed_begin);
    t.visible = Seconds(visible - in.fed_end);
    std::lock_guard<std::mutex> lock(latency_mu_);
    if (traces_.size() < kLatencySamples) {
      traces_.push_back(t);
    } else {
      traces_[latency_next_] = t;
      latency_next_ = (latency_next_ + 1) % kLatencySamples;
    }
  }
  if (hub_ != nullptr) {
    for (const auto& p : out.new_poses) hub_->Publish(id_, "pose", api::ToJson(p));
    // Every new GNSS epoch's satellites (and any later change to them), so a client can follow
    // every epoch without polling /satellites (opt-in: /v1/stream?events=...,satellites).
    if (v->satellites.t_ns > 0 && v->satellites_json != prev->satellites_json) hub_->Publish(id_, "satellites", v->satellites_json);
    if (now - last_health_event_ >= std::chrono::seconds(1)) {
      hub_->Publish(id_, "health", v->health_json);
      last_health_event_ = now;
    }
  }
  const int64_t took = std::chrono::duration_cast<std::chrono::nanoseconds>(SteadyClock::now() - t_begin).count();
  publish_ns_total_ += took;
  AtomicMax(publish_max_ns_, took);
}

}  // namespace skygvins::server
