#include "proto/ubx_signals.h"

#include "dds_gnssPubSubTypes.h"

namespace skygvins::dds {

namespace {
struct SigRow {
  uint8_t gnss_id;
  uint8_t sig_id;
  char band;
  char attr;
};
// Canonical (forward) table: one RINEX code per u-blox signal.
constexpr SigRow kSignals[] = {
    {0, 0, '1', 'C'}, {0, 3, '2', 'L'}, {0, 4, '2', 'S'}, {0, 6, '5', 'I'}, {0, 7, '5', 'Q'},  // GPS
    {1, 0, '1', 'C'},                                                                          // SBAS
    {2, 0, '1', 'C'}, {2, 1, '1', 'B'}, {2, 3, '5', 'I'}, {2, 4, '5', 'Q'}, {2, 5, '7', 'I'}, {2, 6, '7', 'Q'},  // Galileo
    {3, 0, '2', 'I'}, {3, 1, '2', 'I'}, {3, 2, '7', 'I'}, {3, 3, '7', 'I'}, {3, 5, '1', 'P'}, {3, 7, '5', 'P'},  // BeiDou
    {5, 0, '1', 'C'}, {5, 1, '1', 'Z'}, {5, 4, '2', 'S'}, {5, 5, '2', 'L'}, {5, 8, '5', 'I'}, {5, 9, '5', 'Q'},  // QZSS
    {6, 0, '1', 'C'}, {6, 2, '2', 'C'},                                                                        // GLONASS
};
// Extra reverse mappings for combined (I+Q / D+P) RINEX codes.
constexpr SigRow kCombined[] = {
    {0, 3, '2', 'X'}, {0, 7, '5', 'X'}, {2, 0, '1', 'X'}, {2, 4, '5', 'X'}, {2, 6, '7', 'X'},
    {3, 5, '1', 'X'}, {3, 7, '5', 'X'}, {3, 0, '2', 'X'}, {3, 2, '7', 'X'}, {5, 5, '2', 'X'}, {5, 9, '5', 'X'},
};
}  // namespace

std::optional<GnssSystem> SystemFromGnssId(uint8_t id) {
  switch (id) {
    case skygvins_dds::GNSS_ID_GPS: return GnssSystem::kGps;
    case skygvins_dds::GNSS_ID_SBAS: return GnssSystem::kSbas;
    case skygvins_dds::GNSS_ID_GALILEO: return GnssSystem::kGalileo;
    case skygvins_dds::GNSS_ID_BEIDOU: return GnssSystem::kBeidou;
    case skygvins_dds::GNSS_ID_QZSS: return GnssSystem::kQzss;
    case skygvins_dds::GNSS_ID_GLONASS: return GnssSystem::kGlonass;
    default: return std::nullopt;
  }
}

uint8_t GnssIdFromSystem(GnssSystem sys) {
  switch (sys) {
    case GnssSystem::kGps: return skygvins_dds::GNSS_ID_GPS;
    case GnssSystem::kSbas: return skygvins_dds::GNSS_ID_SBAS;
    case GnssSystem::kGalileo: return skygvins_dds::GNSS_ID_GALILEO;
    case GnssSystem::kBeidou: return skygvins_dds::GNSS_ID_BEIDOU;
    case GnssSystem::kQzss: return skygvins_dds::GNSS_ID_QZSS;
    case GnssSystem::kGlonass: return skygvins_dds::GNSS_ID_GLONASS;
  }
  return 255;
}

bool SigIdToRinex(uint8_t gnss_id, uint8_t sig_id, char* band, char* attr) {
  for (const auto& r : kSignals) {
    if (r.gnss_id == gnss_id && r.sig_id == sig_id) {
      *band = r.band;
      *attr = r.attr;
      return true;
    }
  }
  return false;
}

std::optional<uint8_t> RinexToSigId(uint8_t gnss_id, char band, char attr, bool beidou_geo) {
  for (const auto& r : kSignals) {
    if (r.gnss_id == gnss_id && r.band == band && r.attr == attr) {
      // BeiDou B1I/B2I: D1 (MEO/IGSO) and D2 (GEO) share the RINEX code.
      if (gnss_id == skygvins_dds::GNSS_ID_BEIDOU && (r.sig_id == 0 || r.sig_id == 2)) {
        return static_cast<uint8_t>(r.sig_id + (beidou_geo ? 1 : 0));
      }
      return r.sig_id;
    }
  }
  for (const auto& r : kCombined) {
    if (r.gnss_id == gnss_id && r.band == band && r.attr == attr) return r.sig_id;
  }
  return std::nullopt;
}

}  // namespace skygvins::dds
