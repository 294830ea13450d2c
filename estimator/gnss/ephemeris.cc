#include "estimator/gnss/ephemeris.h"

#include <cmath>

namespace skygvins::gnss {

const char* EphStatusName(EphStatus s) {
  switch (s) {
    case EphStatus::kOk: return "OK";
    case EphStatus::kNoEphemeris: return "NO_EPHEMERIS";
    case EphStatus::kUnhealthy: return "UNHEALTHY";
    case EphStatus::kStale: return "STALE_EPHEMERIS";
  }
  return "?";
}

int EphemerisStore::Index(const SatId& sat) {
  if (sat.prn < 1 || sat.prn >= kMaxPrn) return -1;
  return static_cast<int>(sat.system) * kMaxPrn + sat.prn;
}

void EphemerisStore::Add(const KeplerEphemeris& eph) {
  const int i = Index(eph.sat);
  if (i < 0 || eph.sat.system == GnssSystem::kGlonass || eph.sat.system == GnssSystem::kSbas) return;
  kepler_[i].push_back(eph);
}

void EphemerisStore::Add(const GlonassEphemeris& eph) {
  if (eph.sat.system != GnssSystem::kGlonass || eph.sat.prn < 1 || eph.sat.prn >= kMaxPrn) return;
  glonass_[eph.sat.prn].push_back(eph);
}

void EphemerisStore::Merge(const EphemerisStore& o) {
  for (size_t i = 0; i < kepler_.size(); ++i) kepler_[i].insert(kepler_[i].end(), o.kepler_[i].begin(), o.kepler_[i].end());
  for (size_t i = 0; i < glonass_.size(); ++i)
    glonass_[i].insert(glonass_[i].end(), o.glonass_[i].begin(), o.glonass_[i].end());
  if (!iono_gps.valid) iono_gps = o.iono_gps;
  if (!iono_beidou.valid) iono_beidou = o.iono_beidou;
  if (leap_seconds < 0) leap_seconds = o.leap_seconds;
}

namespace {
bool GalileoInav(const KeplerEphemeris& e) { return (e.data_source & 0x5) != 0 || e.data_source == 0; }
bool KeplerHealthy(const KeplerEphemeris& e) {
  if (e.sat.system == GnssSystem::kGalileo) {
    // SV health bits: E1-B DVS (0), E1-B HS (1-2), E5a DVS (3), E5a HS (4-5), E5b DVS (6), E5b HS (7-8).
    // E1 users look at the E1-B and E5b bits of I/NAV, E5a bits of F/NAV.
    const int mask = GalileoInav(e) ? 0x1C7 : 0x38;
    return (e.health & mask) == 0;
  }
  return e.health == 0;
}
}  // namespace

const KeplerEphemeris* EphemerisStore::SelectKepler(const SatId& sat, const GnssTime& t, EphStatus* status) const {
  const int i = Index(sat);
  if (i < 0 || kepler_[i].empty()) {
    if (status) *status = EphStatus::kNoEphemeris;
    return nullptr;
  }
  double window = windows.gps_s;
  if (sat.system == GnssSystem::kGalileo) window = windows.galileo_s;
  if (sat.system == GnssSystem::kBeidou) window = windows.beidou_s;
  if (sat.system == GnssSystem::kQzss) window = windows.qzss_s;
  const KeplerEphemeris* best = nullptr;
  double best_dt = 1e300;
  int best_rank = 0;
  for (const KeplerEphemeris& e : kepler_[i]) {
    const double dt = std::abs(t - e.toe);
    if (dt > window) continue;
    // Galileo: I/NAV first (rank 0), F/NAV only when no I/NAV is valid; then the nearest toe.
    const int rank = (sat.system == GnssSystem::kGalileo && !GalileoInav(e)) ? 1 : 0;
    if (!best || rank < best_rank || (rank == best_rank && dt < best_dt)) {
      best = &e;
      best_dt = dt;
      best_rank = rank;
    }
  }
  if (!best) {
    if (status) *status = EphStatus::kStale;
    return nullptr;
  }
  if (!KeplerHealthy(*best)) {
    if (status) *status = EphStatus::kUnhealthy;
    return nullptr;
  }
  if (status) *status = EphStatus::kOk;
  return best;
}

const GlonassEphemeris* EphemerisStore::SelectGlonass(const SatId& sat, const GnssTime& t, EphStatus* status) const {
  if (sat.system != GnssSystem::kGlonass || sat.prn < 1 || sat.prn >= kMaxPrn || glonass_[sat.prn].empty()) {
    if (status) *status = EphStatus::kNoEphemeris;
    return nullptr;
  }
  const GlonassEphemeris* best = nullptr;
  double best_dt = 1e300;
  for (const GlonassEphemeris& e : glonass_[sat.prn]) {
    const double dt = std::abs(t - e.toe);
    if (dt <= windows.glonass_s && dt < best_dt) {
      best = &e;
      best_dt = dt;
    }
  }
  if (!best) {
    if (status) *status = EphStatus::kStale;
    return nullptr;
  }
  if (best->health != 0) {
    if (status) *status = EphStatus::kUnhealthy;
    return nullptr;
  }
  if (status) *status = EphStatus::kOk;
  return best;
}

int EphemerisStore::GlonassFreqChannel(int prn) const {
  if (prn < 1 || prn >= kMaxPrn || glonass_[prn].empty()) return -100;
  return glonass_[prn].front().freq_channel;
}

size_t EphemerisStore::NumKepler() const {
  size_t n = 0;
  for (const auto& v : kepler_) n += v.size();
  return n;
}
size_t EphemerisStore::NumGlonass() const {
  size_t n = 0;
  for (const auto& v : glonass_) n += v.size();
  return n;
}
const std::vector<KeplerEphemeris>& EphemerisStore::Kepler(const SatId& sat) const {
  const int i = Index(sat);
  return i < 0 ? no_kepler_ : kepler_[i];
}
const std::vector<GlonassEphemeris>& EphemerisStore::Glonass(int prn) const {
  return (prn < 1 || prn >= kMaxPrn) ? no_glonass_ : glonass_[prn];
}
std::vector<KeplerEphemeris> EphemerisStore::AllKepler() const {
  std::vector<KeplerEphemeris> out;
  for (const auto& v : kepler_) out.insert(out.end(), v.begin(), v.end());
  return out;
}
std::vector<GlonassEphemeris> EphemerisStore::AllGlonass() const {
  std::vector<GlonassEphemeris> out;
  for (const auto& v : glonass_) out.insert(out.end(), v.begin(), v.end());
  return out;
}

}  // namespace skygvins::gnss
