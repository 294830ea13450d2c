#include "server/dds_ingest.h"

#include <atomic>
#include <mutex>
#include <vector>

#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "proto/dds_bus.h"
#include "server/validate.h"

namespace skygvins::server {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

// Image samples (a 1280x1024 BGR sky image is 3.9 MB) are taken into recycled objects: Fast CDR
// deserializes a sequence with vector::resize, which zero-fills new memory, and a fresh multi-MB
// allocation page-faults every page on first touch. Zeroing, faults and the copy out of the DDS
// history were ~25 % of the server's CPU with 4 robots, all of it on the one transport thread that
// also delivers every IMU sample (profiled with perf). A recycled image already has its pixel
// buffer at the size of the last frame, so taking one is a single copy. Objects come back when the
// last holder (queue, estimator port, /sky.png frame) drops them; at most kMaxIdle are kept.
template <class Img>
class ImagePool {
 public:
  static constexpr size_t kMaxIdle = 8;
  static std::shared_ptr<ImagePool> Make() { return std::shared_ptr<ImagePool>(new ImagePool()); }

  std::unique_ptr<Img> Get() {
    std::lock_guard<std::mutex> lock(mu_);
    if (idle_.empty()) return std::make_unique<Img>();
    std::unique_ptr<Img> img = std::move(idle_.back());
    idle_.pop_back();
    return img;
  }
  // Shares `img`; when the last holder lets go it returns here (or is freed if the pool is full).
  static std::shared_ptr<const Img> Share(const std::shared_ptr<ImagePool>& pool, std::unique_ptr<Img> img) {
    std::weak_ptr<ImagePool> weak = pool;
    return std::shared_ptr<const Img>(img.release(), [weak](const Img* p) {
      std::unique_ptr<Img> owned(const_cast<Img*>(p));
      if (auto pl = weak.lock()) pl->Put(std::move(owned));
    });
  }

 private:
  ImagePool() = default;
  void Put(std::unique_ptr<Img> img) {
    std::lock_guard<std::mutex> lock(mu_);
    if (idle_.size() < kMaxIdle) idle_.push_back(std::move(img));
  }
  std::mutex mu_;
  std::vector<std::unique_ptr<Img>> idle_;
};

template <class T>
constexpr bool kIsImage = std::is_same_v<T, skygvins_dds::CameraImage> || std::is_same_v<T, skygvins_dds::SkyImage>;

class ListenerBase : public fdds::DataReaderListener {
 public:
  std::atomic<int> matched{0};
  std::atomic<int64_t> samples{0};
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& info) override {
    matched = info.current_count;
  }
};

template <class T>
class Listener final : public ListenerBase {
 public:
  explicit Listener(Fleet* fleet) : fleet_(fleet) {}

  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (true) {
      if constexpr (kIsImage<T>) {
        std::unique_ptr<T> img = pool_->Get();
        if (reader->take_next_sample(img.get(), &info) != ReturnCode_t::RETCODE_OK) {
          pool_->Share(pool_, std::move(img));  // straight back to the pool
          break;
        }
        if (!info.valid_data) {
          pool_->Share(pool_, std::move(img));
          continue;
        }
        samples++;
        Handle(*img, [&] { return Payload(ImagePool<T>::Share(pool_, std::move(img))); });
      } else {
        T sample;
        if (reader->take_next_sample(&sample, &info) != ReturnCode_t::RETCODE_OK) break;
        if (!info.valid_data) continue;
        samples++;
        Handle(sample, [&]() -> Payload {
          if constexpr (std::is_constructible_v<Payload, T&&>) return Payload(std::move(sample));
          else return Payload();  // ground truth: never enqueued
        });
      }
    }
  }

 private:
  // `wrap` moves the sample into the payload (called at most once, after validation).
  template <class Wrap>
  void Handle(const T& s, Wrap&& wrap) {
    constexpr dds::Stream kStream = dds::StreamOf<T>::value;
    const Verdict v = Validate(s);
    const auto& h = s.header();
    const std::string robot_id = h.robot_id().to_string(), sensor_id = h.sensor_id().to_string();
    if (!ValidRobotId(robot_id)) {  // unattributable
      fleet_->CountOther(kStream, Reject::kInvalidId);
      return;
    }
    Verdict why;
    std::shared_ptr<Robot> robot = fleet_->Admit(robot_id, &why);
    if (!robot) {
      fleet_->CountOther(kStream, why.reason);
      return;
    }
    if (!v.ok()) {
      robot->CountReject(ValidRobotId(sensor_id) ? sensor_id : "_invalid", kStream, RejectName(v.reason), v.message);
      return;
    }
    if constexpr (kStream == dds::Stream::kGroundTruth) {  // display only: never to the estimator
      robot->AddTruth(h.stamp_ns(), {s.p_ecef_m().x(), s.p_ecef_m().y(), s.p_ecef_m().z()}, h.seq());
    } else {
      Enqueue(*robot, s, sensor_id, wrap);
    }
  }

  template <class Wrap>
  void Enqueue(Robot& robot, const T& s, const std::string& sensor_id, Wrap&& wrap) {
    constexpr dds::Stream kStream = dds::StreamOf<T>::value;
    const auto& h = s.header();
    IngestSample in;
    in.stream = kStream;
    in.sensor_id = sensor_id;
    in.stamp_ns = h.stamp_ns();
    in.publish_ns = h.publish_ns();
    in.seq = h.seq();
    in.transit_ns = h.publish_ns() > 0 ? dds::WallClockNs() - h.publish_ns() : 0;
    in.received = std::chrono::steady_clock::now();
    in.payload = wrap();  // `s` is not used after this
    robot.Offer(std::move(in));
  }

  Fleet* fleet_;
  std::shared_ptr<ImagePool<T>> pool_ = ImagePool<T>::Make();
};

}  // namespace

struct DdsIngest::Impl {
  // Two participants: each has its own transport receive thread (Fast DDS 2.9: one per listening
  // port), and the readers' callbacks run on it. Images (fragmented, MBs to reassemble and copy)
  // get their own, so a burst of sky images never delays the 200 Hz IMU and the GNSS epochs
  // behind it: on one thread that delay overflowed the shared-memory port queue (IMU samples lost)
  // and held every robot's reorder buffer back (p99 publish -> pose of seconds).
  std::unique_ptr<dds::Bus> bus;
  std::unique_ptr<dds::Bus> image_bus;
  std::vector<std::unique_ptr<ListenerBase>> listeners;
  std::vector<fdds::DataReader*> readers;
};

std::unique_ptr<DdsIngest> DdsIngest::Start(const ServerConfig& config, Fleet* fleet, std::string* error) {
  std::unique_ptr<DdsIngest> in(new DdsIngest());
  in->impl_ = std::make_unique<Impl>();
  auto& im = *in->impl_;
  dds::BusOptions o = config.dds;
  im.bus = dds::Bus::Create(o, error);
  if (!im.bus) return nullptr;
  o.participant_name += "-images";
  im.image_bus = dds::Bus::Create(o, error);
  if (!im.image_bus) return nullptr;
  auto add = [&](dds::Stream s, std::unique_ptr<ListenerBase> l) {
    dds::Bus& bus = (s == dds::Stream::kImage || s == dds::Stream::kSkyImage) ? *im.image_bus : *im.bus;
    fdds::DataReader* r = bus.MakeReader(s, l.get(), error);
    if (r == nullptr) return false;
    im.readers.push_back(r);
    im.listeners.push_back(std::move(l));
    return true;
  };
  if (!add(dds::Stream::kImu, std::make_unique<Listener<skygvins_dds::ImuSample>>(fleet)) ||
      !add(dds::Stream::kImage, std::make_unique<Listener<skygvins_dds::CameraImage>>(fleet)) ||
      !add(dds::Stream::kFeatures, std::make_unique<Listener<skygvins_dds::FeatureFrame>>(fleet)) ||
      !add(dds::Stream::kSkyImage, std::make_unique<Listener<skygvins_dds::SkyImage>>(fleet)) ||
      !add(dds::Stream::kGnssObs, std::make_unique<Listener<skygvins_dds::GnssObsEpoch>>(fleet)) ||
      !add(dds::Stream::kKeplerEph, std::make_unique<Listener<skygvins_dds::KeplerEphemeris>>(fleet)) ||
      !add(dds::Stream::kGlonassEph, std::make_unique<Listener<skygvins_dds::GlonassEphemeris>>(fleet)) ||
      !add(dds::Stream::kIono, std::make_unique<Listener<skygvins_dds::KlobucharIono>>(fleet)) ||
      !add(dds::Stream::kGroundTruth, std::make_unique<Listener<skygvins_dds::GroundTruthPose>>(fleet))) {
    return nullptr;
  }
  return in;
}

DdsIngest::~DdsIngest() { Stop(); }

void DdsIngest::Stop() {
  if (!impl_) return;
  for (auto* r : impl_->readers) r->set_listener(nullptr);
  impl_->readers.clear();
  impl_->image_bus.reset();  // deletes readers and the participant
  impl_->bus.reset();
  impl_->listeners.clear();
}

int DdsIngest::MatchedWriters() const {
  int n = 0;
  if (impl_) for (const auto& l : impl_->listeners) n += l->matched.load();
  return n;
}

int64_t DdsIngest::samples() const {
  int64_t n = 0;
  if (impl_) for (const auto& l : impl_->listeners) n += l->samples.load();
  return n;
}

}  // namespace skygvins::server
