// The fuzz seed corpora (tests/fuzz/corpus) must contain inputs that parse fully, so that fuzzing
// starts deep inside the readers, and broken variants that fail with a located error.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "estimator/gnss/rinex_nav.h"
#include "estimator/gnss/rinex_obs.h"
#include "estimator/gnss/ubx_rawx.h"

namespace skygvins::gnss {
namespace {

std::string Corpus(const std::string& target, const std::string& file) {
  return std::string(SKYGVINS_SOURCE_DIR) + "/tests/fuzz/corpus/" + target + "/" + file;
}

bool ReadObs(const std::string& file, size_t* epochs, ReadError* err) {
  std::ifstream f(Corpus("fuzz_rinex_obs", file));
  RinexObsHeader h;
  std::vector<ObsEpoch> e;
  const bool ok = ReadRinexObs(f, file, &h, &e, err);
  *epochs = e.size();
  return ok;
}

TEST(CorpusSeeds, ObservationSeeds) {
  size_t n = 0;
  ReadError err;
  for (const char* ok : {"v3_valid.rnx", "v3_crlf.rnx", "v2_valid.o", "v2_offgrid.o"}) {
    EXPECT_TRUE(ReadObs(ok, &n, &err)) << ok << ": " << err.ToString();
    EXPECT_GE(n, 1u) << ok;
  }
  EXPECT_TRUE(ReadObs("v3_event.rnx", &n, &err)) << err.ToString();
  EXPECT_EQ(n, 3u);  // the flag-4 record is skipped, the epochs around it are kept
  for (const char* bad : {"v3_truncated_epoch.rnx", "v3_truncated_header.rnx", "v3_bad_value.rnx", "v3_bad_epoch.rnx",
                          "v3_bad_count.rnx", "v2_truncated.o", "v2_bad_sat.o", "empty.rnx"}) {
    err = ReadError{};
    EXPECT_FALSE(ReadObs(bad, &n, &err)) << bad;
    EXPECT_FALSE(err.message.empty()) << bad;
  }
}

TEST(CorpusSeeds, NavigationSeeds) {
  auto read = [](const std::string& file, EphemerisStore* s, ReadError* err, RinexNavStats* st) {
    std::ifstream f(Corpus("fuzz_rinex_nav", file));
    return ReadRinexNav(f, file, s, err, st);
  };
  EphemerisStore s;
  ReadError err;
  RinexNavStats st;
  ASSERT_TRUE(read("v3_mixed.rnx", &s, &err, &st)) << err.ToString();
  EXPECT_EQ(st.gps, 1);
  EXPECT_EQ(st.galileo, 1);
  EXPECT_EQ(st.beidou, 1);
  EXPECT_EQ(st.glonass, 1);
  EXPECT_EQ(st.ignored, 1);
  ASSERT_TRUE(read("v2_gps.n", &s, &err, &st)) << err.ToString();
  EXPECT_EQ(st.gps, 1);
  ASSERT_TRUE(read("v2_glonass.g", &s, &err, &st)) << err.ToString();
  EXPECT_EQ(st.glonass, 1);
  for (const char* bad : {"v3_truncated.rnx", "v3_bad_field.rnx", "v3_bad_sqrta.rnx", "v3_unknown_system.rnx",
                          "v2_truncated.n"}) {
    EphemerisStore t;
    err = ReadError{};
    EXPECT_FALSE(read(bad, &t, &err, &st)) << bad;
    EXPECT_GT(err.line, 0) << bad;
  }
}

TEST(CorpusSeeds, UbxSeeds) {
  std::ifstream f(Corpus("fuzz_ubx_rawx", "rawx_two_epochs.ubx"), std::ios::binary);
  UbxReader r(f, "seed");
  ObsEpoch e;
  RawxInfo info;
  ReadError err;
  int n = 0;
  while (r.Next(&e, &info, &err)) {
    ++n;
    EXPECT_EQ(e.sats.size(), 4u);
  }
  EXPECT_TRUE(err.message.empty()) << err.ToString();
  EXPECT_EQ(n, 2);
  EXPECT_EQ(r.other_messages(), 1);
  // C60 (GEO) lock time 0 -> slip flagged.
  const SatObs* c60 = e.Find(SatId{GnssSystem::kBeidou, 60});
  ASSERT_NE(c60, nullptr);
  EXPECT_TRUE(c60->signals[0].lli & 1);
}

}  // namespace
}  // namespace skygvins::gnss
