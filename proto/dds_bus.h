#pragma once
// Fast DDS participant, topics, writers and readers for the Sky-GVINS streams: one place that knows
// the topic names, the QoS profile names (proto/qos/skygvins_qos.xml) and how transports are
// restricted (shared memory and/or UDP on listed interfaces, loopback by default).
// Only server/ and tools/ include this (it pulls in Fast DDS and the generated types).
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include "dds_featuresPubSubTypes.h"
#include "dds_gnssPubSubTypes.h"
#include "dds_imagePubSubTypes.h"
#include "dds_imuPubSubTypes.h"
#include "dds_truthPubSubTypes.h"

namespace skygvins::dds {

enum class TransportKind { kShm, kUdp, kShmAndUdp };
std::optional<TransportKind> ParseTransport(std::string_view s);  // "shm", "udp", "shm+udp"
const char* TransportName(TransportKind k);

// UDP discovery reaches participant ids 0..kMaxParticipantsPerHost-1 on each listed interface
// (7400 + 250 * 232 + 11 + 2 * 31 < 65535 for the largest domain id).
inline constexpr int kMaxParticipantsPerHost = 32;

struct BusOptions {
  int domain_id = 0;                                // 0..232 (RTPS port mapping limit)
  TransportKind transport = TransportKind::kShmAndUdp;
  std::vector<std::string> interfaces = {"127.0.0.1"};  // UDP interface whitelist (IPv4)
  std::string qos_file;                              // empty: the embedded proto/qos profile
  std::string participant_name = "skygvins";
  // Shared-memory segment of this participant: every sample it sends occupies it until the readers
  // have copied it out. 32 MiB holds ~8 sky images (1280x1024 BGR, 3.9 MB); a publisher of several
  // robots' images needs proportionally more (`skygvins replay` uses 32 MiB per robot).
  uint32_t shm_segment_bytes = 32u * 1024 * 1024;
};
// Empty when valid; otherwise a message naming the offending field.
std::string ValidateBusOptions(const BusOptions& o);

// The embedded copy of proto/qos/skygvins_qos.xml (generated at build time).
const char* EmbeddedQosXml();

// kGroundTruth: evaluation only (replayed datasets); never fed to an estimator.
enum class Stream { kImu, kImage, kFeatures, kSkyImage, kGnssObs, kKeplerEph, kGlonassEph, kIono, kGroundTruth };
inline constexpr int kNumStreams = 9;
const char* TopicName(Stream s);    // "skygvins/imu", ...
const char* StreamName(Stream s);   // "imu", "image", "features", "sky_image", "gnss_obs", ...

// Stream <-> generated type.
template <class T> struct StreamOf;
template <> struct StreamOf<skygvins_dds::ImuSample> { static constexpr Stream value = Stream::kImu; };
template <> struct StreamOf<skygvins_dds::CameraImage> { static constexpr Stream value = Stream::kImage; };
template <> struct StreamOf<skygvins_dds::FeatureFrame> { static constexpr Stream value = Stream::kFeatures; };
template <> struct StreamOf<skygvins_dds::SkyImage> { static constexpr Stream value = Stream::kSkyImage; };
template <> struct StreamOf<skygvins_dds::GnssObsEpoch> { static constexpr Stream value = Stream::kGnssObs; };
template <> struct StreamOf<skygvins_dds::KeplerEphemeris> { static constexpr Stream value = Stream::kKeplerEph; };
template <> struct StreamOf<skygvins_dds::GlonassEphemeris> { static constexpr Stream value = Stream::kGlonassEph; };
template <> struct StreamOf<skygvins_dds::KlobucharIono> { static constexpr Stream value = Stream::kIono; };
template <> struct StreamOf<skygvins_dds::GroundTruthPose> { static constexpr Stream value = Stream::kGroundTruth; };

// Wall clock (CLOCK_REALTIME) in ns, as written into StampHeader::publish_ns.
int64_t WallClockNs();

// One participant with one publisher and one subscriber. Entities are deleted in the destructor.
class Bus {
 public:
  static std::unique_ptr<Bus> Create(const BusOptions& options, std::string* error);
  ~Bus();
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  // Writer/reader for a stream with the stream's QoS profile. nullptr and *error on failure.
  eprosima::fastdds::dds::DataWriter* MakeWriter(Stream s, std::string* error);
  eprosima::fastdds::dds::DataReader* MakeReader(Stream s, eprosima::fastdds::dds::DataReaderListener* listener,
                                                 std::string* error);
  // Number of readers currently matched with this writer.
  static int MatchedReaders(eprosima::fastdds::dds::DataWriter* w);

 private:
  Bus() = default;
  eprosima::fastdds::dds::Topic* TopicFor(Stream s, std::string* error);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skygvins::dds
