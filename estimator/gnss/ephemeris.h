#pragma once
// Broadcast ephemerides and the store that selects one per satellite and time.
//  - KeplerEphemeris: GPS LNAV, Galileo I/NAV or F/NAV, BeiDou D1/D2 (QZSS accepted by the store).
//  - GlonassEphemeris: PZ-90 state vector at tb with lunisolar acceleration.
// Units are SI (m, s, rad); times are full GnssTime instants (no week roll-over arithmetic left).
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "estimator/common/sat_id.h"
#include "estimator/gnss/gnss_time.h"

namespace skygvins::gnss {

struct KeplerEphemeris {
  SatId sat;
  GnssTime toc;  // clock reference time
  GnssTime toe;  // ephemeris reference time
  int week = 0;  // week of toe in the system's own numbering (GPS week for G/E per RINEX 3, BDT week for C)
  double toe_sow = 0.0;  // toe as seconds of that week (system time)
  double af0 = 0, af1 = 0, af2 = 0;     // s, s/s, s/s^2
  double iode = 0, iodc = 0;            // GPS IODE/IODC; Galileo IODnav; BeiDou AODE/AODC
  double crs = 0, crc = 0, cus = 0, cuc = 0, cis = 0, cic = 0;  // m, rad
  double delta_n = 0, m0 = 0, e = 0, sqrt_a = 0;                // rad/s, rad, -, sqrt(m)
  double omega0 = 0, i0 = 0, omega = 0, omega_dot = 0, idot = 0;  // rad, rad/s
  std::array<double, 2> tgd{0.0, 0.0};  // GPS: TGD,-; Galileo: BGD E5a/E1, BGD E5b/E1; BeiDou: TGD1 B1I, TGD2 B2I (s)
  int health = 0;                       // raw health word (0 = healthy for every system)
  double sv_accuracy_m = 0.0;           // URA (GPS/BDS) or SISA (Galileo), m
  double fit_interval_h = 0.0;          // GPS fit interval (0 = 4 h)
  int data_source = 0;                  // Galileo: bit 0 I/NAV E1-B, 1 F/NAV E5a, 2 I/NAV E5b, 8/9 clocks E5a/E5b
  int codes_on_l2 = 0;
  double transmission_sow = 0.0;
};

struct GlonassEphemeris {
  SatId sat;
  GnssTime toe;            // tb, as a GPST instant
  double tau_n = 0.0;      // s; satellite clock = -tau_n + gamma_n (t - tb)
  double gamma_n = 0.0;    // relative frequency bias
  Eigen::Vector3d p_pz90 = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d v_pz90 = Eigen::Vector3d::Zero();  // m/s
  Eigen::Vector3d a_pz90 = Eigen::Vector3d::Zero();  // m/s^2 lunisolar acceleration
  int health = 0;          // Bn (0 = healthy)
  int freq_channel = 0;    // k in [-7, 6]
  int age_days = 0;
  double frame_time_sow = 0.0;
};

// Why a satellite state could not be produced.
enum class EphStatus : uint8_t { kOk, kNoEphemeris, kUnhealthy, kStale };
const char* EphStatusName(EphStatus s);

// Klobuchar coefficients (alpha s, s/semicircle..., beta s ...), as broadcast.
struct KlobucharParams {
  std::array<double, 4> alpha{};
  std::array<double, 4> beta{};
  bool valid = false;
};

// Validity windows |t - toe| (s) per system, RTKLIB's MAXDTOE values (ALGORITHMS.md).
struct EphemerisWindows {
  double gps_s = 7200.0;
  double glonass_s = 1800.0;
  double galileo_s = 14400.0;
  double beidou_s = 21600.0;
  double qzss_s = 7200.0;
};

class EphemerisStore {
 public:
  void Add(const KeplerEphemeris& eph);
  void Add(const GlonassEphemeris& eph);
  // Append everything from another store (several nav files); iono taken if not already set.
  void Merge(const EphemerisStore& other);

  // Nearest-toe healthy ephemeris within the window. For Galileo, I/NAV is preferred over F/NAV
  // (single-frequency E1 users). Returns nullptr with status kNoEphemeris (none for this satellite),
  // kStale (none within the window) or kUnhealthy (the nearest valid one is flagged unhealthy).
  const KeplerEphemeris* SelectKepler(const SatId& sat, const GnssTime& t, EphStatus* status) const;
  const GlonassEphemeris* SelectGlonass(const SatId& sat, const GnssTime& t, EphStatus* status) const;

  // GLONASS frequency channel k for a slot from any of its ephemerides (kNoFreqChannel if none).
  int GlonassFreqChannel(int prn) const;

  size_t NumKepler() const;
  size_t NumGlonass() const;
  const std::vector<KeplerEphemeris>& Kepler(const SatId& sat) const;
  const std::vector<GlonassEphemeris>& Glonass(int prn) const;
  // Every stored record in insertion order per satellite, for writers.
  std::vector<KeplerEphemeris> AllKepler() const;
  std::vector<GlonassEphemeris> AllGlonass() const;

  EphemerisWindows windows;
  KlobucharParams iono_gps;     // from the nav header (GPSA/GPSB, ION ALPHA/BETA)
  KlobucharParams iono_beidou;  // BDSA/BDSB when present
  int leap_seconds = -1;        // from the nav header (-1 unknown)

 private:
  static int Index(const SatId& sat);  // -1 if not storable
  static constexpr int kMaxPrn = 64;
  std::vector<std::vector<KeplerEphemeris>> kepler_ = std::vector<std::vector<KeplerEphemeris>>(6 * kMaxPrn);
  std::vector<std::vector<GlonassEphemeris>> glonass_ = std::vector<std::vector<GlonassEphemeris>>(kMaxPrn);
  std::vector<KeplerEphemeris> no_kepler_;    // returned for ids that cannot be stored
  std::vector<GlonassEphemeris> no_glonass_;
};

}  // namespace skygvins::gnss
