#pragma once
// Paths to the shared real data used by the GNSS tests (skipped when the folder is absent).
#include <filesystem>
#include <string>

namespace skygvins::gnss::testing {

inline std::string RinexDir() { return std::string(SKYGVINS_SHARED_DATA_DIR) + "/gnss_rinex"; }
inline std::string UbxDir() { return std::string(SKYGVINS_SHARED_DATA_DIR) + "/gnss_ubx"; }
inline bool Exists(const std::string& p) { return std::filesystem::exists(p); }

inline constexpr const char* kEsbcObs = "ESBC00DNK_R_20201770000_01H_30S_MO.rnx";
inline constexpr const char* kEsbcNav = "ESBC00DNK_R_20201770000_01D_MN.rnx";

}  // namespace skygvins::gnss::testing

#define SKYGVINS_REQUIRE_FILE(path)                                                   \
  do {                                                                                \
    if (!::skygvins::gnss::testing::Exists(path)) GTEST_SKIP() << "missing data file " << (path); \
  } while (0)
