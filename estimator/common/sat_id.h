#pragma once
// Satellite identity shared by every module (gnss, sky, fusion, server).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace skygvins {

enum class GnssSystem : uint8_t { kGps = 0, kGlonass = 1, kGalileo = 2, kBeidou = 3, kQzss = 4, kSbas = 5 };
inline constexpr int kNumClockSystems = 4;  // G, R, E, C each get a receiver clock.

// RINEX system letter: G R E C J S.
char SystemLetter(GnssSystem sys);
std::optional<GnssSystem> SystemFromLetter(char c);

struct SatId {
  GnssSystem system = GnssSystem::kGps;
  int prn = 0;  // 1-based PRN / slot number as in RINEX.

  // "G05", "C60". Parse returns nullopt on anything else.
  std::string ToString() const;
  static std::optional<SatId> Parse(std::string_view s);

  friend bool operator==(const SatId&, const SatId&) = default;
  friend auto operator<=>(const SatId&, const SatId&) = default;
};

// BeiDou geostationary satellites: C01-C05 and C59-C63 (ALGORITHMS.md; gnss_comm only handles <= 5).
bool IsBeidouGeo(const SatId& id);

}  // namespace skygvins
