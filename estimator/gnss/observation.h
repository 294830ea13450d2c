#pragma once
// One receiver epoch of raw GNSS observations, per satellite and signal. The fields are what a
// u-blox F9P UBX-RXM-RAWX reports (and what RINEX 3 can carry); absent values are NaN.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "estimator/common/sat_id.h"
#include "estimator/gnss/gnss_time.h"

namespace skygvins::gnss {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr int kNoFreqChannel = -100;  // GLONASS frequency channel unknown

// Tracking-status flags (RAWX trkStat semantics; RINEX readers set kCodeValid/kCarrierValid when present).
enum ObsFlags : uint8_t {
  kCodeValid = 1,          // pseudorange valid
  kCarrierValid = 2,       // carrier phase valid
  kHalfCycleValid = 4,     // half-cycle ambiguity resolved
  kHalfCycleSubtracted = 8 // half cycle subtracted from phase
};

struct SignalObs {
  // RINEX 3 signal code: band '1'..'9' and attribute ('C', 'W', 'I', 'Q', 'X', ...): "1C" = L1 C/A.
  char band = '1';
  char attr = 'C';
  double pseudorange_m = kNaN;
  double carrier_cycles = kNaN;
  double doppler_hz = kNaN;  // positive when the satellite approaches (RINEX/RAWX sign)
  double cn0_dbhz = kNaN;
  double pseudorange_std_m = kNaN;
  double carrier_std_cycles = kNaN;
  double doppler_std_hz = kNaN;
  double lock_time_s = kNaN;  // continuous carrier lock time
  uint8_t lli = 0;            // RINEX loss-of-lock indicator bits (bit 0: slip possible; bit 1: half-cycle)
  uint8_t flags = 0;          // ObsFlags

  std::string Code() const { return std::string{band, attr}; }
  bool HasPseudorange() const { return !std::isnan(pseudorange_m); }
};

struct SatObs {
  SatId sat;
  int glo_freq_channel = kNoFreqChannel;  // GLONASS k in [-7, 6] when known from the source
  std::vector<SignalObs> signals;

  const SignalObs* Find(char band, char attr) const {
    for (const SignalObs& s : signals)
      if (s.band == band && s.attr == attr) return &s;
    return nullptr;
  }
  SignalObs* FindOrAdd(char band, char attr) {
    for (SignalObs& s : signals)
      if (s.band == band && s.attr == attr) return &s;
    signals.push_back(SignalObs{});
    signals.back().band = band;
    signals.back().attr = attr;
    return &signals.back();
  }
};

struct ObsEpoch {
  GnssTime time;                  // receiver time of reception, as GPST instant
  int flag = 0;                   // RINEX epoch flag: 0 ok, 1 power failure before this epoch
  double rcv_clock_offset_s = 0;  // receiver-reported clock offset (RINEX optional field)
  std::vector<SatObs> sats;

  const SatObs* Find(const SatId& id) const {
    for (const SatObs& s : sats)
      if (s.sat == id) return &s;
    return nullptr;
  }
};

// Carrier frequency (Hz) of a signal band for a system (GLONASS FDMA bands need k; returns NaN if unknown).
double CarrierFrequencyHz(GnssSystem sys, char band, int glo_freq_channel = kNoFreqChannel);

}  // namespace skygvins::gnss
