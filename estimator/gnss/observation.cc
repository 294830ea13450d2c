#include "estimator/gnss/observation.h"

namespace skygvins::gnss {

double CarrierFrequencyHz(GnssSystem sys, char band, int k) {
  // IS-GPS-200/705, GLONASS ICD 5.1 (FDMA: 1602 + k 0.5625 MHz, 1246 + k 0.4375 MHz; G3 CDMA 1202.025),
  // Galileo OS SIS ICD, BDS ICDs (B1I 1561.098, B1C 1575.42, B2a 1176.45, B2I/B2b 1207.14, B3I 1268.52).
  switch (sys) {
    case GnssSystem::kGps: case GnssSystem::kQzss: case GnssSystem::kSbas:
      if (band == '1') return 1575.42e6;
      if (band == '2') return 1227.60e6;
      if (band == '5') return 1176.45e6;
      if (band == '6') return 1278.75e6;
      return kNaN;
    case GnssSystem::kGlonass:
      if (band == '3') return 1202.025e6;
      if (k == kNoFreqChannel) return kNaN;
      if (band == '1') return 1602.0e6 + k * 0.5625e6;
      if (band == '2') return 1246.0e6 + k * 0.4375e6;
      return kNaN;
    case GnssSystem::kGalileo:
      if (band == '1') return 1575.42e6;
      if (band == '5') return 1176.45e6;
      if (band == '7') return 1207.14e6;
      if (band == '8') return 1191.795e6;
      if (band == '6') return 1278.75e6;
      return kNaN;
    case GnssSystem::kBeidou:
      if (band == '2') return 1561.098e6;
      if (band == '1') return 1575.42e6;
      if (band == '5') return 1176.45e6;
      if (band == '7') return 1207.14e6;
      if (band == '8') return 1191.795e6;
      if (band == '6') return 1268.52e6;
      return kNaN;
  }
  return kNaN;
}

}  // namespace skygvins::gnss
