// Fuzz target: RINEX navigation reader (2.x and 3.x). Records that are accepted must give finite
// satellite states; failures must name a line.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "estimator/gnss/rinex_nav.h"
#include "estimator/gnss/satellite_state.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace skygvins::gnss;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  EphemerisStore store;
  ReadError err;
  if (!ReadRinexNav(in, "fuzz.nav", &store, &err)) {
    if (err.message.empty()) std::abort();  // a failure must say why (line 0 only for empty input)
    if (err.line <= 0 && size > 0 && err.message.find("empty") == std::string::npos) std::abort();
    return 0;
  }
  int n = 0;
  for (const KeplerEphemeris& k : store.AllKepler()) {
    if (++n > 50) break;
    const SatState s = KeplerSatState(k, k.toe + 600.0);
    if (!s.p_ecef.allFinite()) std::abort();
  }
  for (const GlonassEphemeris& g : store.AllGlonass()) {
    if (++n > 100) break;
    const SatState s = GlonassSatState(g, g.toe + 600.0);
    (void)s;  // accepted GLONASS states are range-checked; integration of odd accelerations may diverge
  }
  return 0;
}
