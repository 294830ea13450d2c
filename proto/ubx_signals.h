#pragma once
// u-blox identifiers used by the GNSS DDS types (proto/idl/dds_gnss.idl) and their RINEX 3
// equivalents. Tables from the u-blox F9 HPG interface description (UBX-18010854, "GNSS
// identifiers" and "Signal identifiers") and RINEX 3.04 section 5.1 (observation codes).
#include <cstdint>
#include <optional>

#include "estimator/common/sat_id.h"

namespace skygvins::dds {

std::optional<GnssSystem> SystemFromGnssId(uint8_t gnss_id);
uint8_t GnssIdFromSystem(GnssSystem sys);

// u-blox sigId -> RINEX band/attribute ("1C"). False if the pair is not in the table.
bool SigIdToRinex(uint8_t gnss_id, uint8_t sig_id, char* band, char* attr);
// RINEX code -> u-blox sigId (combined "X" codes map to the pilot/data signal u-blox tracks).
// beidou_geo selects D2 (GEO) rather than D1 sigIds for B1I/B2I.
std::optional<uint8_t> RinexToSigId(uint8_t gnss_id, char band, char attr, bool beidou_geo = false);

}  // namespace skygvins::dds
