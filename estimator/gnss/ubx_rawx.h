#pragma once
// u-blox UBX binary reader for UBX-RXM-RAWX (class 0x02, id 0x15): raw code, carrier, Doppler,
// C/N0, standard deviations, lock time and tracking status per satellite and signal, converted to
// an ObsEpoch (u-blox interface description, RXM-RAWX; layout in ALGORITHMS.md).
//   gnssId 0 GPS, 1 SBAS, 2 Galileo, 3 BeiDou, 5 QZSS, 6 GLONASS; sigId mapped to RINEX 3 codes
//   (GPS 0->1C 3->2L 4->2S 6->5I 7->5Q; Galileo 0->1C 1->1B 3->5I 4->5Q 5->7I 6->7Q;
//    BeiDou 0,1->2I 2,3->7I 5->1P 7->5P; QZSS 0->1C 4->2S 5->2L; GLONASS 0->1C 2->2C; SBAS 0->1C).
//   Std devs: code 0.01*2^n m, carrier 0.004*n cycles, Doppler 0.002*2^n Hz.
//   trkStat: bit0 code valid (else pseudorange NaN), bit1 carrier valid (else carrier NaN), bit2
//   half-cycle valid, bit3 half cycle subtracted. GLONASS k = freqId - 7.
//   A cycle slip (lock time 0 or decreasing) sets RINEX LLI bit 0 (the reader keeps lock times).
#include <cstdint>
#include <istream>
#include <map>
#include <string>

#include "estimator/gnss/observation.h"
#include "estimator/gnss/read_error.h"

namespace skygvins::gnss {

struct RawxInfo {
  double rcv_tow_s = 0.0;  // receiver time of week (GPST)
  int week = 0;
  int leap_seconds = 0;    // GPS - UTC as reported
  bool leap_valid = false;  // recStat bit 0
  bool clock_reset = false; // recStat bit 1
  int num_meas = 0;
  int version = 0;
  int skipped_signals = 0;  // measurements of unknown gnssId/sigId (counted, not silently lost)
};

// Decodes one RXM-RAWX payload (without sync, class/id, length and checksum).
bool DecodeRawxPayload(const uint8_t* payload, size_t size, ObsEpoch* epoch, RawxInfo* info, std::string* error);

// Reads UBX frames from a stream. Frames of other classes/ids are skipped and counted.
// On a bad checksum or a truncated frame Next() returns false with *err (byte offset and field);
// calling Next() again resumes after the bad frame (a frame is read whole before its checksum is checked).
class UbxReader {
 public:
  UbxReader(std::istream& in, std::string source_name);
  // Next RXM-RAWX epoch. false at end of input (err->message empty) or on error.
  bool Next(ObsEpoch* epoch, RawxInfo* info, ReadError* err);

  long frames() const { return frames_; }
  long other_messages() const { return other_; }
  long garbage_bytes() const { return garbage_; }

 private:
  bool ReadByte(uint8_t* b);
  std::istream& in_;
  std::string name_;
  long offset_ = 0;
  long frames_ = 0, other_ = 0, garbage_ = 0;
  std::map<uint32_t, uint16_t> last_lock_ms_;  // (gnssId, svId, sigId) -> lock time
};

}  // namespace skygvins::gnss
