// Fuzz target: RINEX observation reader (2.x and 3.x). Any input must end in a clean result or a
// ReadError naming a line; every decoded epoch must be self-consistent; also feeds the SPP.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "estimator/gnss/rinex_obs.h"
#include "estimator/gnss/spp.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace skygvins::gnss;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  RinexObsReader r(in, "fuzz.obs");
  ReadError err;
  if (!r.ReadHeader(&err)) {
    if (err.message.empty()) std::abort();  // a failure must say why
    return 0;
  }
  ObsEpoch e;
  EphemerisStore empty;
  SppOptions opt;
  int n = 0;
  while (n < 1000 && r.Next(&e, &err)) {
    for (const SatObs& s : e.sats)
      for (const SignalObs& g : s.signals)
        if (std::isinf(g.pseudorange_m)) std::abort();  // the reader never produces Inf
    const SppSolution sol = SolveSpp(e, empty, opt);
    if (sol.sats.size() != e.sats.size()) std::abort();
    ++n;
  }
  if (!err.message.empty() && err.line <= 0) std::abort();
  return 0;
}
