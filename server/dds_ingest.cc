#include "server/dds_ingest.h"

#include <atomic>
#include <vector>

#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "proto/dds_bus.h"
#include "server/validate.h"

namespace skygvins::server {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

template <class T>
Payload Wrap(T&& v) {
  return Payload(std::forward<T>(v));
}
Payload Wrap(skygvins_dds::CameraImage&& v) { return Payload(std::make_shared<const skygvins_dds::CameraImage>(std::move(v))); }
Payload Wrap(skygvins_dds::SkyImage&& v) { return Payload(std::make_shared<const skygvins_dds::SkyImage>(std::move(v))); }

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
      T sample;
      if (reader->take_next_sample(&sample, &info) != ReturnCode_t::RETCODE_OK) break;
      if (!info.valid_data) continue;
      samples++;
      Handle(std::move(sample));
    }
  }

 private:
  void Handle(T&& s) {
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
      Enqueue(*robot, std::move(s), sensor_id);
    }
  }

  void Enqueue(Robot& robot, T&& s, const std::string& sensor_id) {
    constexpr dds::Stream kStream = dds::StreamOf<T>::value;
    const auto& h = s.header();
    IngestSample in;
    in.stream = kStream;
    in.sensor_id = sensor_id;
    in.stamp_ns = h.stamp_ns();
    in.publish_ns = h.publish_ns();
    in.seq = h.seq();
    in.received = std::chrono::steady_clock::now();
    in.payload = Wrap(std::move(s));
    robot.Offer(std::move(in));
  }

  Fleet* fleet_;
};

}  // namespace

struct DdsIngest::Impl {
  std::unique_ptr<dds::Bus> bus;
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
  auto add = [&](dds::Stream s, std::unique_ptr<ListenerBase> l) {
    fdds::DataReader* r = im.bus->MakeReader(s, l.get(), error);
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
  impl_->bus.reset();  // deletes readers and the participant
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
