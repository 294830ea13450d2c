#include "estimator/common/sat_id.h"

#include <charconv>
#include <cstdio>

namespace skygvins {

char SystemLetter(GnssSystem sys) {
  switch (sys) {
    case GnssSystem::kGps: return 'G';
    case GnssSystem::kGlonass: return 'R';
    case GnssSystem::kGalileo: return 'E';
    case GnssSystem::kBeidou: return 'C';
    case GnssSystem::kQzss: return 'J';
    case GnssSystem::kSbas: return 'S';
  }
  return '?';
}

std::optional<GnssSystem> SystemFromLetter(char c) {
  switch (c) {
    case 'G': case ' ': return GnssSystem::kGps;  // RINEX 2 allows a blank for GPS.
    case 'R': return GnssSystem::kGlonass;
    case 'E': return GnssSystem::kGalileo;
    case 'C': return GnssSystem::kBeidou;
    case 'J': return GnssSystem::kQzss;
    case 'S': return GnssSystem::kSbas;
    default: return std::nullopt;
  }
}

std::string SatId::ToString() const {
  char buf[8];
  std::snprintf(buf, sizeof(buf), "%c%02d", SystemLetter(system), prn % 1000);
  return buf;
}

std::optional<SatId> SatId::Parse(std::string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  if (s.size() < 2 || s.size() > 4) return std::nullopt;
  auto sys = SystemFromLetter(s[0]);
  if (!sys) return std::nullopt;
  std::string_view digits = s.substr(1);
  while (!digits.empty() && digits.front() == ' ') digits.remove_prefix(1);
  int prn = 0;
  auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), prn);
  if (ec != std::errc() || ptr != digits.data() + digits.size() || prn <= 0) return std::nullopt;
  return SatId{*sys, prn};
}

bool IsBeidouGeo(const SatId& id) {
  return id.system == GnssSystem::kBeidou && ((id.prn >= 1 && id.prn <= 5) || (id.prn >= 59 && id.prn <= 63));
}

}  // namespace skygvins
