#pragma once
// Loads the real RINEX pairs once per test binary and runs SPP over them.
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "estimator/common/geodesy.h"
#include "estimator/gnss/rinex_nav.h"
#include "estimator/gnss/rinex_obs.h"
#include "estimator/gnss/spp.h"
#include "test_data.h"

namespace skygvins::gnss::testing {

struct Dataset {
  RinexObsHeader header;
  std::vector<ObsEpoch> epochs;
  EphemerisStore nav;
};

inline std::shared_ptr<const Dataset> LoadDataset(const std::string& obs, const std::string& nav) {
  auto d = std::make_shared<Dataset>();
  std::ifstream fo(RinexDir() + "/" + obs), fn(RinexDir() + "/" + nav);
  if (!fo || !fn) return nullptr;
  ReadError err;
  if (!ReadRinexObs(fo, obs, &d->header, &d->epochs, &err)) {
    ADD_FAILURE() << err.ToString();
    return nullptr;
  }
  if (!ReadRinexNav(fn, nav, &d->nav, &err)) {
    ADD_FAILURE() << err.ToString();
    return nullptr;
  }
  return d;
}

struct RunStats {
  int epochs = 0, valid = 0;
  double rms3d = 0.0, max3d = 0.0;
  Eigen::Vector3d mean_enu = Eigen::Vector3d::Zero();
  std::vector<SppSolution> solutions;
};

// Runs every epoch (seeded with the previous valid solution, as the command does) and measures the
// error against the header position in ENU.
inline RunStats RunSpp(const Dataset& d, const SppOptions& o) {
  RunStats s;
  const Eigen::Vector3d ref = d.header.approx_p_ecef;
  const Lla l = EcefToLla(ref);
  const Eigen::Matrix3d R = RotEnuFromEcef(l.lat_rad, l.lon_rad);
  Eigen::Vector3d prev;
  bool have = false;
  double sum2 = 0.0;
  for (const ObsEpoch& e : d.epochs) {
    SppSolution sol = SolveSpp(e, d.nav, o, have ? &prev : nullptr);
    ++s.epochs;
    if (sol.valid()) {
      ++s.valid;
      prev = sol.p_ecef;
      have = true;
      const Eigen::Vector3d enu = R * (sol.p_ecef - ref);
      sum2 += enu.squaredNorm();
      s.mean_enu += enu;
      s.max3d = std::max(s.max3d, enu.norm());
    }
    s.solutions.push_back(std::move(sol));
  }
  if (s.valid) {
    s.rms3d = std::sqrt(sum2 / s.valid);
    s.mean_enu /= s.valid;
  }
  return s;
}

inline SppOptions Systems(const std::string& letters) {
  SppOptions o;
  o.use_gps = letters.find('G') != std::string::npos;
  o.use_glonass = letters.find('R') != std::string::npos;
  o.use_galileo = letters.find('E') != std::string::npos;
  o.use_beidou = letters.find('C') != std::string::npos;
  return o;
}

}  // namespace skygvins::gnss::testing
