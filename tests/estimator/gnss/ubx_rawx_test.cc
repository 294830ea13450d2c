#include "estimator/gnss/ubx_rawx.h"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

#include "test_data.h"

namespace skygvins::gnss {
namespace {

std::string Slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

const std::string kUbx = "pygpsdata-RXMRAWX.log";

TEST(UbxRawx, DecodesTheRealLog) {
  const std::string path = testing::UbxDir() + "/" + kUbx;
  SKYGVINS_REQUIRE_FILE(path);
  std::ifstream f(path, std::ios::binary);
  UbxReader r(f, path);
  ObsEpoch e;
  RawxInfo info;
  ReadError err;
  std::vector<ObsEpoch> epochs;
  std::vector<RawxInfo> infos;
  while (r.Next(&e, &info, &err)) {
    epochs.push_back(e);
    infos.push_back(info);
  }
  ASSERT_TRUE(err.message.empty()) << err.ToString();
  // PROVENANCE.md: 14 RXM-RAWX messages, week 2327, rcvTow 223793-223806 s, leapS 18, 21-23 measurements.
  ASSERT_EQ(epochs.size(), 14u);
  EXPECT_EQ(r.frames(), 14);
  EXPECT_EQ(r.garbage_bytes(), 0);
  EXPECT_EQ(infos[0].week, 2327);
  EXPECT_NEAR(infos[0].rcv_tow_s, 223793.0, 1.0);
  EXPECT_NEAR(infos[13].rcv_tow_s, 223806.0, 1.0);
  EXPECT_EQ(infos[0].leap_seconds, 18);
  // (PROVENANCE says 21-23; an independent decode finds 20 in the epoch at 223805 s.)
  for (size_t k = 0; k < infos.size(); ++k) {
    EXPECT_GE(infos[k].num_meas, 20);
    EXPECT_LE(infos[k].num_meas, 23);
    size_t signals = 0;
    for (const SatObs& s : epochs[k].sats) signals += s.signals.size();
    EXPECT_EQ(signals + infos[k].skipped_signals, static_cast<size_t>(infos[k].num_meas));
  }
  EXPECT_EQ(infos[12].num_meas, 20);
  EXPECT_EQ(epochs[0].time.ToWeekTow().week, 2327);
  EXPECT_NEAR(epochs[1].time - epochs[0].time, 1.0, 1e-3);
  std::map<GnssSystem, int> per_sys;
  for (const SatObs& s : epochs[0].sats) ++per_sys[s.sat.system];
  EXPECT_EQ(per_sys[GnssSystem::kGps], 4);
  EXPECT_EQ(per_sys[GnssSystem::kGlonass], 8);
  EXPECT_EQ(per_sys[GnssSystem::kGalileo], 5);
  EXPECT_EQ(per_sys[GnssSystem::kBeidou], 6);
  // First measurement: GPS sv11 sig0 pr 21431659.961 m, cp 112624126.092 cyc, Doppler 366.011 Hz, C/N0 43.
  const SatObs* g11 = epochs[0].Find(SatId{GnssSystem::kGps, 11});
  ASSERT_NE(g11, nullptr);
  const SignalObs* l1 = g11->Find('1', 'C');
  ASSERT_NE(l1, nullptr);
  EXPECT_NEAR(l1->pseudorange_m, 21431659.961, 1e-3);
  EXPECT_NEAR(l1->carrier_cycles, 112624126.092, 1e-3);
  EXPECT_NEAR(l1->doppler_hz, 366.011, 1e-3);
  EXPECT_DOUBLE_EQ(l1->cn0_dbhz, 43.0);
  EXPECT_TRUE(l1->flags & kCodeValid);
  EXPECT_GT(l1->pseudorange_std_m, 0.0);
  EXPECT_GE(l1->lock_time_s, 0.0);
  // Every GLONASS satellite carries its frequency channel.
  for (const SatObs& s : epochs[0].sats)
    if (s.sat.system == GnssSystem::kGlonass) {
      EXPECT_GE(s.glo_freq_channel, -7);
      EXPECT_LE(s.glo_freq_channel, 6);
    }
}

TEST(UbxRawx, TruncatedFrameIsAnErrorWithOffset) {
  const std::string path = testing::UbxDir() + "/" + kUbx;
  SKYGVINS_REQUIRE_FILE(path);
  std::string bytes = Slurp(path);
  bytes.resize(bytes.size() - 100);
  std::istringstream in(bytes);
  UbxReader r(in, "cut.ubx");
  ObsEpoch e;
  RawxInfo info;
  ReadError err;
  int n = 0;
  while (r.Next(&e, &info, &err)) ++n;
  EXPECT_EQ(n, 13);
  EXPECT_NE(err.message.find("truncated"), std::string::npos) << err.ToString();
  EXPECT_GT(err.byte_offset, 0);
  EXPECT_EQ(err.source, "cut.ubx");
}

TEST(UbxRawx, CorruptedByteFailsChecksumThenResumes) {
  const std::string path = testing::UbxDir() + "/" + kUbx;
  SKYGVINS_REQUIRE_FILE(path);
  std::string bytes = Slurp(path);
  bytes[100] = static_cast<char>(bytes[100] ^ 0x55);  // inside the first frame's payload
  std::istringstream in(bytes);
  UbxReader r(in, "bad.ubx");
  ObsEpoch e;
  RawxInfo info;
  ReadError err;
  EXPECT_FALSE(r.Next(&e, &info, &err));
  EXPECT_EQ(err.field, "checksum");
  EXPECT_EQ(err.byte_offset, 0);
  int n = 0;
  while (r.Next(&e, &info, &err)) ++n;
  EXPECT_EQ(n, 13);
  EXPECT_TRUE(err.message.empty());
}

TEST(UbxRawx, PayloadLengthMustMatchNumMeas) {
  std::vector<uint8_t> p(16 + 32, 0);
  p[11] = 2;  // claims two measurements, carries one
  ObsEpoch e;
  RawxInfo info;
  std::string err;
  EXPECT_FALSE(DecodeRawxPayload(p.data(), p.size(), &e, &info, &err));
  EXPECT_NE(err.find("numMeas"), std::string::npos);
  EXPECT_FALSE(DecodeRawxPayload(p.data(), 8, &e, &info, &err));
  p[11] = 1;
  p[16 + 20] = 0;  // GPS
  p[16 + 21] = 5;  // G05
  p[16 + 30] = 0;  // code not valid
  EXPECT_TRUE(DecodeRawxPayload(p.data(), p.size(), &e, &info, &err)) << err;
  ASSERT_EQ(e.sats.size(), 1u);
  EXPECT_TRUE(std::isnan(e.sats[0].signals[0].pseudorange_m));
}

// Found by libFuzzer + UBSan: week 64256 overflowed the int64 ns clock.
TEST(UbxRawx, ImplausibleWeekIsAnError) {
  std::vector<uint8_t> p(16, 0);
  p[8] = 0x00;
  p[9] = 0xFB;  // week 64256
  ObsEpoch e;
  RawxInfo info;
  std::string err;
  EXPECT_FALSE(DecodeRawxPayload(p.data(), p.size(), &e, &info, &err));
  EXPECT_NE(err.find("week 64256"), std::string::npos) << err;
  p[9] = 0x09;  // week 2304
  EXPECT_TRUE(DecodeRawxPayload(p.data(), p.size(), &e, &info, &err)) << err;
}

TEST(UbxRawx, GarbageBetweenFramesIsCounted) {
  const std::string path = testing::UbxDir() + "/" + kUbx;
  SKYGVINS_REQUIRE_FILE(path);
  const std::string bytes = std::string("\x01\x02\xB5\x00junk", 8) + Slurp(path);
  std::istringstream in(bytes);
  UbxReader r(in, "g.ubx");
  ObsEpoch e;
  RawxInfo info;
  ReadError err;
  int n = 0;
  while (r.Next(&e, &info, &err)) ++n;
  EXPECT_EQ(n, 14);
  EXPECT_EQ(r.garbage_bytes(), 8);
}

}  // namespace
}  // namespace skygvins::gnss
