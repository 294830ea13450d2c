#include "estimator/gnss/rinex_obs.h"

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

bool ReadString(const std::string& text, RinexObsHeader* h, std::vector<ObsEpoch>* e, ReadError* err) {
  std::istringstream in(text);
  return ReadRinexObs(in, "test.obs", h, e, err);
}

TEST(RinexObs, ReadsEsbcRinex3WithSeptentrioTypeOrder) {
  const std::string path = testing::RinexDir() + "/" + testing::kEsbcObs;
  SKYGVINS_REQUIRE_FILE(path);
  std::ifstream f(path);
  RinexObsHeader h;
  std::vector<ObsEpoch> epochs;
  ReadError err;
  ASSERT_TRUE(ReadRinexObs(f, path, &h, &epochs, &err)) << err.ToString();
  EXPECT_NEAR(h.version, 3.05, 1e-9);
  EXPECT_EQ(h.marker_name, "ESBC00DNK");
  EXPECT_NEAR(h.approx_p_ecef.x(), 3582105.2910, 1e-6);
  EXPECT_EQ(h.obs_types.at('G').size(), 18u);
  EXPECT_EQ(h.obs_types.at('E').size(), 20u);
  EXPECT_EQ(h.glonass_freq_channel.at(10), -7);
  ASSERT_EQ(epochs.size(), 120u);
  std::map<char, int> per_sys;
  for (const ObsEpoch& e : epochs)
    for (const SatObs& s : e.sats) ++per_sys[SystemLetter(s.sat.system)];
  // Satellite-record counts stated in PROVENANCE.md.
  EXPECT_EQ(per_sys['G'], 1294);
  EXPECT_EQ(per_sys['R'], 1130);
  EXPECT_EQ(per_sys['E'], 1027);
  EXPECT_EQ(per_sys['C'], 1309);
  EXPECT_EQ(per_sys['S'], 518);
  // First record C05: C2I 40715949.461, D2I -2.196, L2I 212018673.071, S2I 34.500 (type order C..D..L..S).
  const SatObs* c05 = epochs[0].Find(SatId{GnssSystem::kBeidou, 5});
  ASSERT_NE(c05, nullptr);
  const SignalObs* b1 = c05->Find('2', 'I');
  ASSERT_NE(b1, nullptr);
  EXPECT_DOUBLE_EQ(b1->pseudorange_m, 40715949.461);
  EXPECT_DOUBLE_EQ(b1->doppler_hz, -2.196);
  EXPECT_DOUBLE_EQ(b1->carrier_cycles, 212018673.071);
  EXPECT_DOUBLE_EQ(b1->cn0_dbhz, 34.5);
  EXPECT_EQ(c05->Find('6', 'I'), nullptr) << "C6I is blank for C05 and must not appear";
  EXPECT_DOUBLE_EQ(epochs[1].time - epochs[0].time, 30.0);
}

TEST(RinexObs, ReadsGeonetRinex2OffGridEpochs) {
  const std::string path = testing::RinexDir() + "/07590920.05o";
  SKYGVINS_REQUIRE_FILE(path);
  std::ifstream f(path);
  RinexObsHeader h;
  std::vector<ObsEpoch> epochs;
  ReadError err;
  ASSERT_TRUE(ReadRinexObs(f, path, &h, &epochs, &err)) << err.ToString();
  EXPECT_NEAR(h.version, 2.10, 1e-9);
  ASSERT_EQ(epochs.size(), 120u);
  ASSERT_EQ(epochs[0].sats.size(), 8u);
  EXPECT_EQ(epochs[0].sats[0].sat, (SatId{GnssSystem::kGps, 3}));
  const SignalObs* c1 = epochs[0].sats[0].Find('1', 'C');
  ASSERT_NE(c1, nullptr);
  EXPECT_DOUBLE_EQ(c1->pseudorange_m, 24767686.375);
  EXPECT_DOUBLE_EQ(c1->carrier_cycles, 55923622.160);
  const SignalObs* p2 = epochs[0].sats[0].Find('2', 'W');
  ASSERT_NE(p2, nullptr);
  EXPECT_DOUBLE_EQ(p2->pseudorange_m, 24767684.822);
  EXPECT_EQ(p2->lli, 4);  // RINEX 2.10 LLI bit 2: L2 under anti-spoofing
  // Receiver clock not steered: the last epoch is not on the 30 s grid.
  const double tow = epochs.back().time.ToWeekTow().tow_s;
  EXPECT_GT(std::abs(tow - std::round(tow)), 1e-4);
}

TEST(RinexObs, TruncatedEpochIsAnErrorWithLine) {
  const std::string path = testing::RinexDir() + "/" + testing::kEsbcObs;
  SKYGVINS_REQUIRE_FILE(path);
  std::string text = Slurp(path);
  // Cut in the middle of the third epoch's satellite records.
  size_t pos = text.find("> 2020 06 25 00 01 00");
  ASSERT_NE(pos, std::string::npos);
  for (int i = 0; i < 10; ++i) pos = text.find('\n', pos + 1);
  text.resize(pos + 1);
  RinexObsHeader h;
  std::vector<ObsEpoch> e;
  ReadError err;
  EXPECT_FALSE(ReadString(text, &h, &e, &err));
  EXPECT_NE(err.message.find("truncated"), std::string::npos) << err.ToString();
  EXPECT_EQ(err.source, "test.obs");
  EXPECT_GT(err.line, 100);
}

TEST(RinexObs, CorruptedValueNamesSatelliteAndType) {
  const std::string path = testing::RinexDir() + "/" + testing::kEsbcObs;
  SKYGVINS_REQUIRE_FILE(path);
  std::string text = Slurp(path);
  const size_t pos = text.find("40715949.461");
  ASSERT_NE(pos, std::string::npos);
  text[pos + 3] = 'x';
  RinexObsHeader h;
  std::vector<ObsEpoch> e;
  ReadError err;
  EXPECT_FALSE(ReadString(text, &h, &e, &err));
  EXPECT_EQ(err.field, "C05 C2I");
  EXPECT_EQ(err.line, 57);
  EXPECT_NE(err.ToString().find("test.obs:57"), std::string::npos);
}

TEST(RinexObs, HeaderErrors) {
  RinexObsHeader h;
  std::vector<ObsEpoch> e;
  ReadError err;
  EXPECT_FALSE(ReadString("", &h, &e, &err));
  EXPECT_EQ(err.field, "RINEX VERSION / TYPE");
  EXPECT_FALSE(ReadString("     3.04           OBSERVATION DATA    M                   RINEX VERSION / TYPE\n", &h, &e, &err));
  EXPECT_EQ(err.field, "END OF HEADER");
  EXPECT_FALSE(ReadString("     3.04           NAVIGATION DATA     M                   RINEX VERSION / TYPE\n", &h, &e, &err));
  EXPECT_EQ(err.field, "RINEX VERSION / TYPE.type");
  const std::string bad_pos =
      "     3.04           OBSERVATION DATA    M                   RINEX VERSION / TYPE\n"
      "  3582105.2910   53258?.7313  5232754.8054                  APPROX POSITION XYZ\n";
  EXPECT_FALSE(ReadString(bad_pos, &h, &e, &err));
  EXPECT_EQ(err.field, "APPROX POSITION XYZ");
  EXPECT_EQ(err.line, 2);
}

TEST(RinexObs, BadEpochLineAndSatelliteId) {
  const std::string head =
      "     3.04           OBSERVATION DATA    M                   RINEX VERSION / TYPE\n"
      "G    2 C1C L1C                                              SYS / # / OBS TYPES\n"
      "                                                            END OF HEADER\n";
  RinexObsHeader h;
  std::vector<ObsEpoch> e;
  ReadError err;
  EXPECT_FALSE(ReadString(head + "> 2020 13 25 00 00  0.0000000  0  1\nG01  20000000.000\n", &h, &e, &err));
  EXPECT_EQ(err.field, "epoch.month");
  EXPECT_EQ(err.line, 4);
  EXPECT_FALSE(ReadString(head + "> 2020 06 25 00 00  0.0000000  0  1\nX01  20000000.000\n", &h, &e, &err));
  EXPECT_EQ(err.field, "satellite");
  EXPECT_EQ(err.line, 5);
  ASSERT_TRUE(ReadString(head + "> 2020 06 25 00 00  0.0000000  0  1\nG01  20000000.000\n", &h, &e, &err)) << err.ToString();
  ASSERT_EQ(e.size(), 1u);
  EXPECT_DOUBLE_EQ(e[0].sats[0].signals[0].pseudorange_m, 20000000.0);
}

}  // namespace
}  // namespace skygvins::gnss
