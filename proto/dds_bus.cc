#include "proto/dds_bus.h"

#include <array>
#include <chrono>
#include <cstring>
#include <mutex>

#include <arpa/inet.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

namespace skygvins::dds {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

struct StreamInfo {
  const char* name;
  const char* topic;
  const char* writer_profile;
  const char* reader_profile;
};

// Profile names as in proto/qos/skygvins_qos.xml.
constexpr std::array<StreamInfo, kNumStreams> kStreams = {{
    {"imu", "skygvins/imu", "skygvins_stream_writer", "skygvins_stream_reader"},
    {"image", "skygvins/image", "skygvins_image_writer", "skygvins_image_reader"},
    {"features", "skygvins/features", "skygvins_stream_writer", "skygvins_stream_reader"},
    {"sky_image", "skygvins/sky_image", "skygvins_image_writer", "skygvins_image_reader"},
    {"gnss_obs", "skygvins/gnss_obs", "skygvins_stream_writer", "skygvins_stream_reader"},
    {"eph_kepler", "skygvins/eph_kepler", "skygvins_ephemeris_writer", "skygvins_ephemeris_reader"},
    {"eph_glonass", "skygvins/eph_glonass", "skygvins_ephemeris_writer", "skygvins_ephemeris_reader"},
    {"iono", "skygvins/iono", "skygvins_ephemeris_writer", "skygvins_ephemeris_reader"},
    {"groundtruth", "skygvins/groundtruth", "skygvins_stream_writer", "skygvins_stream_reader"},
}};

const StreamInfo& Info(Stream s) { return kStreams[static_cast<size_t>(s)]; }

fdds::TopicDataType* NewType(Stream s) {
  switch (s) {
    case Stream::kImu: return new skygvins_dds::ImuSamplePubSubType();
    case Stream::kImage: return new skygvins_dds::CameraImagePubSubType();
    case Stream::kFeatures: return new skygvins_dds::FeatureFramePubSubType();
    case Stream::kSkyImage: return new skygvins_dds::SkyImagePubSubType();
    case Stream::kGnssObs: return new skygvins_dds::GnssObsEpochPubSubType();
    case Stream::kKeplerEph: return new skygvins_dds::KeplerEphemerisPubSubType();
    case Stream::kGlonassEph: return new skygvins_dds::GlonassEphemerisPubSubType();
    case Stream::kIono: return new skygvins_dds::KlobucharIonoPubSubType();
    case Stream::kGroundTruth: return new skygvins_dds::GroundTruthPosePubSubType();
  }
  return nullptr;
}

// Loading the profiles is process-wide in Fast DDS; do it once per distinct source.
bool LoadProfiles(const std::string& qos_file, std::string* error) {
  auto* f = fdds::DomainParticipantFactory::get_instance();
  static std::mutex mu;
  static std::string loaded;  // "" never loaded; "<embedded>" or a path
  std::lock_guard<std::mutex> lock(mu);
  const std::string key = qos_file.empty() ? "<embedded>" : qos_file;
  if (loaded == key) return true;
  ReturnCode_t rc = qos_file.empty()
                        ? f->load_XML_profiles_string(EmbeddedQosXml(), std::strlen(EmbeddedQosXml()))
                        : f->load_XML_profiles_file(qos_file);
  if (rc != ReturnCode_t::RETCODE_OK) {
    *error = "dds.qos_file: cannot load QoS profiles from " + key;
    return false;
  }
  loaded = key;
  return true;
}

}  // namespace

std::optional<TransportKind> ParseTransport(std::string_view s) {
  if (s == "shm") return TransportKind::kShm;
  if (s == "udp") return TransportKind::kUdp;
  if (s == "shm+udp") return TransportKind::kShmAndUdp;
  return std::nullopt;
}

const char* TransportName(TransportKind k) {
  switch (k) {
    case TransportKind::kShm: return "shm";
    case TransportKind::kUdp: return "udp";
    case TransportKind::kShmAndUdp: return "shm+udp";
  }
  return "?";
}

std::string ValidateBusOptions(const BusOptions& o) {
  // RTPS well-known ports: 7400 + 250 * domain + 11 + 2 * participant id must stay below 65535
  // (RTPS 2.2 section 9.6.1.1) for participant ids up to kMaxParticipantsPerHost.
  if (o.domain_id < 0 || o.domain_id > 232) return "dds.domain_id: must be in 0..232, got " + std::to_string(o.domain_id);
  if (o.transport != TransportKind::kShm) {
    if (o.interfaces.empty()) return "dds.interfaces: at least one IPv4 interface address is required for UDP";
    for (const auto& a : o.interfaces) {
      in_addr addr{};
      if (inet_pton(AF_INET, a.c_str(), &addr) != 1) return "dds.interfaces: not an IPv4 address: '" + a + "'";
    }
  }
  if (o.participant_name.empty()) return "dds.participant_name: must not be empty";
  if (o.shm_segment_bytes < 1024 * 1024 || o.shm_segment_bytes > 1024u * 1024 * 1024)
    return "dds shared-memory segment: must be 1 MiB..1 GiB, got " + std::to_string(o.shm_segment_bytes) + " bytes";
  return "";
}

const char* TopicName(Stream s) { return Info(s).topic; }
const char* StreamName(Stream s) { return Info(s).name; }

int64_t WallClockNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

struct Bus::Impl {
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* publisher = nullptr;
  fdds::Subscriber* subscriber = nullptr;
  std::array<fdds::Topic*, kNumStreams> topics{};
  std::array<fdds::TypeSupport, kNumStreams> types{};
  std::mutex mu;
};

std::unique_ptr<Bus> Bus::Create(const BusOptions& o, std::string* error) {
  if (std::string msg = ValidateBusOptions(o); !msg.empty()) {
    *error = msg;
    return nullptr;
  }
  if (!LoadProfiles(o.qos_file, error)) return nullptr;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos pq = factory->get_default_participant_qos();
  pq.name(o.participant_name);
  pq.transport().use_builtin_transports = false;
  pq.transport().user_transports.clear();
  if (o.transport != TransportKind::kUdp) {
    auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    shm->segment_size(o.shm_segment_bytes);
    // Messages a listening port queues before a sender drops best-effort data (Fast DDS default
    // 512). A 3.9 MB sky image is ~60 fragments of 64 KB; four robots' images and IMU bursts
    // overflowed 512 on a loaded machine (IMU samples counted lost). Descriptors are small.
    shm->port_queue_capacity(4096);
    pq.transport().user_transports.push_back(shm);
  }
  if (o.transport != TransportKind::kShm) {
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    for (const auto& a : o.interfaces) udp->interfaceWhiteList.push_back(a);
    // Room for a few fragmented images in flight (the kernel caps this at net.core.[rw]mem_max).
    udp->sendBufferSize = 4 * 1024 * 1024;
    udp->receiveBufferSize = 4 * 1024 * 1024;
    // Discovery on loopback is unicast only (lo has no MULTICAST flag in containers): a participant
    // is found only when its id is within the initial peers range (Fast DDS default 4, ids 0..3).
    // The server has two participants, each replay one, and a participant whose port is taken moves
    // to the next id: two robots already used all four, and one clash left a replay undiscovered.
    udp->maxInitialPeersRange = kMaxParticipantsPerHost;
    pq.transport().user_transports.push_back(udp);
    // Unicast discovery peers on the listed interfaces (participant ids 0..maxInitialPeersRange).
    for (const auto& a : o.interfaces) {
      eprosima::fastrtps::rtps::Locator_t peer;
      eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, a);
      pq.wire_protocol().builtin.initialPeersList.push_back(peer);
    }
  }
  std::unique_ptr<Bus> bus(new Bus());
  bus->impl_ = std::make_unique<Impl>();
  auto& im = *bus->impl_;
  im.participant = factory->create_participant(static_cast<fdds::DomainId_t>(o.domain_id), pq);
  if (im.participant == nullptr) {
    *error = "dds: cannot create participant on domain " + std::to_string(o.domain_id);
    return nullptr;
  }
  im.publisher = im.participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  im.subscriber = im.participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (im.publisher == nullptr || im.subscriber == nullptr) {
    *error = "dds: cannot create publisher/subscriber";
    return nullptr;
  }
  return bus;
}

Bus::~Bus() {
  if (!impl_ || impl_->participant == nullptr) return;
  impl_->participant->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(impl_->participant);
}

fdds::Topic* Bus::TopicFor(Stream s, std::string* error) {
  auto& im = *impl_;
  const size_t i = static_cast<size_t>(s);
  if (im.topics[i] != nullptr) return im.topics[i];
  im.types[i] = fdds::TypeSupport(NewType(s));
  if (im.types[i].register_type(im.participant) != ReturnCode_t::RETCODE_OK) {
    *error = std::string("dds: cannot register type for ") + Info(s).name;
    return nullptr;
  }
  im.topics[i] = im.participant->create_topic(Info(s).topic, im.types[i].get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (im.topics[i] == nullptr) *error = std::string("dds: cannot create topic ") + Info(s).topic;
  return im.topics[i];
}

fdds::DataWriter* Bus::MakeWriter(Stream s, std::string* error) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  fdds::Topic* t = TopicFor(s, error);
  if (t == nullptr) return nullptr;
  fdds::DataWriter* w = impl_->publisher->create_datawriter_with_profile(t, Info(s).writer_profile);
  if (w == nullptr) *error = std::string("dds: cannot create writer with profile ") + Info(s).writer_profile;
  return w;
}

fdds::DataReader* Bus::MakeReader(Stream s, fdds::DataReaderListener* listener, std::string* error) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  fdds::Topic* t = TopicFor(s, error);
  if (t == nullptr) return nullptr;
  fdds::DataReader* r = impl_->subscriber->create_datareader_with_profile(t, Info(s).reader_profile, listener);
  if (r == nullptr) *error = std::string("dds: cannot create reader with profile ") + Info(s).reader_profile;
  return r;
}

int Bus::MatchedReaders(fdds::DataWriter* w) {
  eprosima::fastdds::dds::PublicationMatchedStatus st;
  if (w == nullptr || w->get_publication_matched_status(st) != ReturnCode_t::RETCODE_OK) return 0;
  return st.current_count;
}

}  // namespace skygvins::dds
