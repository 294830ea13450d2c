#include "estimator/gnss/rinex_nav.h"

#include <fstream>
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

TEST(RinexNav, ReadsEsbcMixedRinex3) {
  const std::string path = testing::RinexDir() + "/" + testing::kEsbcNav;
  SKYGVINS_REQUIRE_FILE(path);
  std::ifstream f(path);
  EphemerisStore store;
  ReadError err;
  RinexNavStats st;
  ASSERT_TRUE(ReadRinexNav(f, path, &store, &err, &st)) << err.ToString();
  // Record counts stated in PROVENANCE.md: G 257, R 510, E 1602, C 357, J 15, S 2130.
  EXPECT_EQ(st.gps, 257);
  EXPECT_EQ(st.glonass, 510);
  EXPECT_EQ(st.galileo, 1602);
  EXPECT_EQ(st.beidou, 357);
  EXPECT_EQ(st.ignored, 15 + 2130);
  EXPECT_EQ(store.NumKepler(), 257u + 1602u + 357u);
  EXPECT_EQ(store.NumGlonass(), 510u);
  EXPECT_TRUE(store.iono_gps.valid);
  EXPECT_DOUBLE_EQ(store.iono_gps.alpha[0], 4.6566e-09);
  EXPECT_DOUBLE_EQ(store.iono_gps.beta[3], -5.2429e+05);
  EXPECT_EQ(store.leap_seconds, 18);
  // C05 (GEO): first record toc 2020-06-24 22:00:00 BDT, af0 -5.154609680176e-04, toe 338400 s BDT.
  const auto& c05 = store.Kepler(SatId{GnssSystem::kBeidou, 5});
  ASSERT_FALSE(c05.empty());
  EXPECT_DOUBLE_EQ(c05[0].af0, -5.154609680176e-04);
  EXPECT_DOUBLE_EQ(c05[0].toe_sow, 338400.0);
  EXPECT_EQ(c05[0].toe.ToWeekTow(TimeSystem::kBdt).tow_s, 338400.0);
  EXPECT_EQ(c05[0].toc, c05[0].toe);
  EXPECT_DOUBLE_EQ(c05[0].sqrt_a, 6.493378950119e+03);
  // GLONASS frequency channels come from the records.
  EXPECT_EQ(store.GlonassFreqChannel(10), -7);
  EXPECT_EQ(store.GlonassFreqChannel(1), 1);
}

TEST(RinexNav, ReadsGeonetRinex2WithIonoAndLeap) {
  const std::string path = testing::RinexDir() + "/07590920.05n";
  SKYGVINS_REQUIRE_FILE(path);
  std::ifstream f(path);
  EphemerisStore store;
  ReadError err;
  RinexNavStats st;
  ASSERT_TRUE(ReadRinexNav(f, path, &store, &err, &st)) << err.ToString();
  EXPECT_GT(st.gps, 100);
  EXPECT_EQ(st.glonass, 0);
  EXPECT_TRUE(store.iono_gps.valid);
  EXPECT_DOUBLE_EQ(store.iono_gps.alpha[0], 1.1180e-08);
  EXPECT_DOUBLE_EQ(store.iono_gps.beta[0], 8.8060e+04);
  EXPECT_EQ(store.leap_seconds, 13);
  const auto& g01 = store.Kepler(SatId{GnssSystem::kGps, 1});
  ASSERT_FALSE(g01.empty());
  EXPECT_DOUBLE_EQ(g01[0].af0, 3.966595977540e-04);
  EXPECT_EQ(g01[0].toe.ToWeekTow().week, 1316);
}

TEST(RinexNav, TruncatedRecordIsAnError) {
  const std::string path = testing::RinexDir() + "/" + testing::kEsbcNav;
  SKYGVINS_REQUIRE_FILE(path);
  std::string text = Slurp(path);
  size_t pos = text.find("\nC05 2020 06 24 23 00 00");
  ASSERT_NE(pos, std::string::npos);
  for (int i = 0; i < 4; ++i) pos = text.find('\n', pos + 1);
  text.resize(pos + 1);
  std::istringstream in(text);
  EphemerisStore store;
  ReadError err;
  EXPECT_FALSE(ReadRinexNav(in, "t.nav", &store, &err));
  EXPECT_NE(err.message.find("truncated"), std::string::npos) << err.ToString();
  EXPECT_EQ(err.field, "record");
}

TEST(RinexNav, CorruptedFieldIsNamed) {
  const std::string path = testing::RinexDir() + "/07590920.05n";
  SKYGVINS_REQUIRE_FILE(path);
  std::string text = Slurp(path);
  // Line 15 holds the first record's Cuc, e, Cus, sqrt(A): corrupt the eccentricity.
  size_t pos = 0;
  for (int i = 0; i < 14; ++i) pos = text.find('\n', pos) + 1;
  text[pos + 3 + 19 + 5] = '#';
  std::istringstream in(text);
  EphemerisStore store;
  ReadError err;
  EXPECT_FALSE(ReadRinexNav(in, "g.nav", &store, &err));
  EXPECT_EQ(err.field, "e");
  EXPECT_EQ(err.line, 15);
}

TEST(RinexNav, ImplausibleOrbitIsRejected) {
  const std::string path = testing::RinexDir() + "/07590920.05n";
  SKYGVINS_REQUIRE_FILE(path);
  std::string text = Slurp(path);
  size_t pos = 0;
  for (int i = 0; i < 14; ++i) pos = text.find('\n', pos) + 1;
  // sqrt(A) field (4th on the line) exponent +03 -> +01.
  const size_t sa = pos + 3 + 3 * 19;
  const size_t e = text.find("D+03", sa);
  ASSERT_LT(e, sa + 19);
  text[e + 3] = '1';
  std::istringstream in(text);
  EphemerisStore store;
  ReadError err;
  EXPECT_FALSE(ReadRinexNav(in, "g.nav", &store, &err));
  EXPECT_EQ(err.field, "sqrt_a");
}

// Found by libFuzzer + UBSan: a year far outside GPS time overflowed the int64 ns clock, and a
// huge float in an integer field (health) was cast to int. Both are now named errors.
TEST(RinexNav, ImplausibleYearAndIntegerFieldsAreNamedErrors) {
  const std::string path = testing::RinexDir() + "/07590920.05n";
  SKYGVINS_REQUIRE_FILE(path);
  const std::string text = Slurp(path);
  const size_t rec = text.find('\n', text.find("END OF HEADER")) + 1;  // first record line
  {
    // RINEX 3 (4-digit years; 2-digit RINEX 2 years map into 1980-2079 by definition).
    const std::string esbc = testing::RinexDir() + "/" + testing::kEsbcNav;
    SKYGVINS_REQUIRE_FILE(esbc);
    std::string bad = Slurp(esbc);
    const size_t r3 = bad.find('\n', bad.find("END OF HEADER")) + 1;
    bad.replace(r3 + 4, 4, "9999");
    std::istringstream in(bad);
    EphemerisStore store;
    ReadError err;
    EXPECT_FALSE(ReadRinexNav(in, "m.nav", &store, &err));
    EXPECT_EQ(err.field, "toc.year") << err.message;
  }
  {
    // Health is the 2nd field of broadcast-orbit line 6 (RINEX 2: 3 + 19 columns in).
    std::string bad = text;
    size_t pos = rec;
    for (int i = 0; i < 6; ++i) pos = text.find('\n', pos) + 1;
    const size_t f = pos + 3 + 19;
    bad.replace(f, 19, " 0.800000000000D+13");
    std::istringstream in(bad);
    EphemerisStore store;
    ReadError err;
    EXPECT_FALSE(ReadRinexNav(in, "g.nav", &store, &err));
    EXPECT_EQ(err.field, "health") << err.message;
  }
}

TEST(RinexNav, UnknownSystemLetterIsAnError) {
  const std::string text =
      "     3.04           N: GNSS NAV DATA    M: MIXED            RINEX VERSION / TYPE\n"
      "                                                            END OF HEADER\n"
      "X01 2020 06 25 00 00 00 1.0e-04 0.0 0.0\n";
  std::istringstream in(text);
  EphemerisStore store;
  ReadError err;
  EXPECT_FALSE(ReadRinexNav(in, "x.nav", &store, &err));
  EXPECT_EQ(err.line, 3);
  EXPECT_EQ(err.field, "satellite");
}

}  // namespace
}  // namespace skygvins::gnss
