// Fuzz target: UBX frame reader and RXM-RAWX decoder. Errors carry a byte offset; decoded epochs
// never hold more signals than the message announced.
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "estimator/gnss/ubx_rawx.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace skygvins::gnss;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  UbxReader r(in, "fuzz.ubx");
  ObsEpoch e;
  RawxInfo info;
  ReadError err;
  for (int guard = 0; guard < 10000; ++guard) {
    if (r.Next(&e, &info, &err)) {
      size_t n = 0;
      for (const SatObs& s : e.sats) n += s.signals.size();
      if (n > static_cast<size_t>(info.num_meas)) std::abort();
      continue;
    }
    if (err.message.empty()) break;  // end of input
    if (err.byte_offset < 0) std::abort();
  }
  // The payload decoder on raw bytes as well.
  ObsEpoch e2;
  std::string msg;
  DecodeRawxPayload(data, size, &e2, &info, &msg);
  return 0;
}
