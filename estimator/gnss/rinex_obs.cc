#include "estimator/gnss/rinex_obs.h"

#include <cmath>
#include <utility>

#include "estimator/gnss/rinex_util.h"

namespace skygvins::gnss {

using detail::Cols;
using detail::kMaxYear;
using detail::kMinYear;
using detail::LineSource;
using detail::Num;
using detail::NumRequired;
using detail::IntRequired;
using detail::ParseFailure;
using detail::Trim;

namespace {

struct Slot {
  char kind = 0;       // 'C', 'L', 'D', 'S' or 0 (ignored type)
  int signal = -1;     // index into SlotMap::signals
};
struct SlotMap {
  std::vector<Slot> slots;
  std::vector<std::pair<char, char>> signals;  // (band, attr)
};

SlotMap BuildSlotMap(const std::vector<std::string>& types) {
  SlotMap m;
  for (const std::string& t : types) {
    Slot s;
    if (t.size() == 3 && (t[0] == 'C' || t[0] == 'L' || t[0] == 'D' || t[0] == 'S')) {
      s.kind = t[0];
      const std::pair<char, char> sig{t[1], t[2]};
      int idx = -1;
      for (size_t i = 0; i < m.signals.size(); ++i)
        if (m.signals[i] == sig) idx = static_cast<int>(i);
      if (idx < 0) {
        idx = static_cast<int>(m.signals.size());
        m.signals.push_back(sig);
      }
      s.signal = idx;
    }
    m.slots.push_back(s);
  }
  return m;
}

// RINEX 2 observation type -> RINEX 3 code for a system (see header comment).
std::string MapV2Type(const std::string& t2, char sys) {
  if (t2.size() != 2) return "";
  const char k = t2[0], b = t2[1];
  char kind = k, attr = 'X';
  if (k == 'P') kind = 'C';
  if (kind != 'C' && kind != 'L' && kind != 'D' && kind != 'S') return "";
  if (b == '1') {
    if (k == 'P') attr = sys == 'R' ? 'P' : 'W';
    else attr = (sys == 'E') ? 'X' : 'C';
  } else if (b == '2') {
    if (k == 'P') attr = sys == 'R' ? 'P' : 'W';
    else if (k == 'C') attr = sys == 'R' ? 'C' : 'X';
    else attr = sys == 'R' ? 'P' : 'W';
  }
  return std::string{kind, b, attr};
}

TimeSystem TimeSystemFromName(const std::string& s, char file_system) {
  if (s == "GPS") return TimeSystem::kGpst;
  if (s == "GLO") return TimeSystem::kGlonass;
  if (s == "GAL") return TimeSystem::kGst;
  if (s == "BDT") return TimeSystem::kBdt;
  if (s == "UTC") return TimeSystem::kUtc;
  if (file_system == 'R') return TimeSystem::kGlonass;
  if (file_system == 'E') return TimeSystem::kGst;
  if (file_system == 'C') return TimeSystem::kBdt;
  return TimeSystem::kGpst;
}

Calendar ReadCalendar(const LineSource& src, std::string_view l, size_t y, size_t mo, size_t d, size_t h, size_t mi,
                      size_t s, size_t s_width, int year_digits) {
  Calendar c;
  c.year = IntRequired(src, l, y, year_digits, "epoch.year");
  if (year_digits == 2) c.year += c.year < 80 ? 2000 : 1900;
  c.month = IntRequired(src, l, mo, 2, "epoch.month");
  c.day = IntRequired(src, l, d, 2, "epoch.day");
  c.hour = IntRequired(src, l, h, 2, "epoch.hour");
  c.minute = IntRequired(src, l, mi, 2, "epoch.minute");
  c.second = NumRequired(src, l, s, s_width, "epoch.second");
  if (c.year < kMinYear || c.year > kMaxYear) src.Fail("epoch.year", "out of range: " + std::to_string(c.year));
  if (c.month < 1 || c.month > 12) src.Fail("epoch.month", "out of range: " + std::to_string(c.month));
  if (c.day < 1 || c.day > 31) src.Fail("epoch.day", "out of range: " + std::to_string(c.day));
  if (c.hour < 0 || c.hour > 23) src.Fail("epoch.hour", "out of range: " + std::to_string(c.hour));
  if (c.minute < 0 || c.minute > 59) src.Fail("epoch.minute", "out of range: " + std::to_string(c.minute));
  if (!(c.second >= 0.0 && c.second < 61.0)) src.Fail("epoch.second", "out of range");
  return c;
}

}  // namespace

struct RinexObsReader::Impl {
  Impl(std::istream& in, std::string name) : src(in, std::move(name)) {}
  LineSource src;
  RinexObsHeader header;
  bool header_read = false;
  std::map<char, SlotMap> maps;
  std::vector<std::string> v2_types;  // raw RINEX 2 types
  std::string line;

  void ParseHeader();
  bool ParseEpoch(ObsEpoch* epoch);
  void ParseSatValues(const SlotMap& m, std::string_view l, size_t first_col, size_t first_slot, size_t count,
                      SatObs* sat);
};

RinexObsReader::RinexObsReader(std::istream& in, std::string source_name)
    : impl_(std::make_unique<Impl>(in, std::move(source_name))) {}
RinexObsReader::~RinexObsReader() = default;
const RinexObsHeader& RinexObsReader::header() const { return impl_->header; }

void RinexObsReader::Impl::ParseHeader() {
  RinexObsHeader& h = header;
  bool first = true, end = false;
  char pending_sys = 0;
  int pending_count = 0;
  int v2_count = 0;
  while (src.Get(&line)) {
    const std::string label = Trim(Cols(line, 60, 20));
    if (first) {
      if (label != "RINEX VERSION / TYPE") src.Fail("RINEX VERSION / TYPE", "first header line must be RINEX VERSION / TYPE");
      h.version = NumRequired(src, line, 0, 9, "RINEX VERSION / TYPE.version");
      if (Cols(line, 20, 1) != "O") src.Fail("RINEX VERSION / TYPE.type", "not an observation file (type '" + std::string(Cols(line, 20, 1)) + "')");
      if (h.version < 2.0 || h.version >= 4.0) src.Fail("RINEX VERSION / TYPE.version", "unsupported version " + Trim(Cols(line, 0, 9)));
      const std::string_view s = Cols(line, 40, 1);
      h.file_system = s.empty() || s[0] == ' ' ? 'G' : s[0];
      first = false;
      continue;
    }
    if (label == "END OF HEADER") {
      end = true;
      break;
    } else if (label == "MARKER NAME") {
      h.marker_name = Trim(Cols(line, 0, 60));
    } else if (label == "REC # / TYPE / VERS") {
      h.receiver_type = Trim(Cols(line, 20, 20));
    } else if (label == "ANT # / TYPE") {
      h.antenna_type = Trim(Cols(line, 20, 20));
    } else if (label == "APPROX POSITION XYZ") {
      for (int i = 0; i < 3; ++i) h.approx_p_ecef[i] = NumRequired(src, line, 14 * i, 14, "APPROX POSITION XYZ");
      h.has_approx_position = h.approx_p_ecef.norm() > 0.0;
    } else if (label == "ANTENNA: DELTA H/E/N") {
      for (int i = 0; i < 3; ++i) h.antenna_delta_hen[i] = NumRequired(src, line, 14 * i, 14, "ANTENNA: DELTA H/E/N");
    } else if (label == "SYS / # / OBS TYPES") {
      const std::string_view sc = Cols(line, 0, 1);
      if (!sc.empty() && sc[0] != ' ') {
        pending_sys = sc[0];
        pending_count = IntRequired(src, line, 3, 3, "SYS / # / OBS TYPES.count");
        if (pending_count < 0 || pending_count > 999) src.Fail("SYS / # / OBS TYPES.count", "out of range");
        h.obs_types[pending_sys].clear();
      } else if (!pending_sys) {
        src.Fail("SYS / # / OBS TYPES", "continuation line without a system");
      }
      auto& v = h.obs_types[pending_sys];
      for (int i = 0; i < 13 && static_cast<int>(v.size()) < pending_count; ++i) {
        const std::string t = Trim(Cols(line, 7 + 4 * i, 3));
        if (t.empty()) src.Fail("SYS / # / OBS TYPES", "fewer types than the count " + std::to_string(pending_count));
        v.push_back(t);
      }
    } else if (label == "# / TYPES OF OBSERV") {
      const std::string cnt = Trim(Cols(line, 0, 6));
      if (!cnt.empty()) {
        v2_count = IntRequired(src, line, 0, 6, "# / TYPES OF OBSERV.count");
        if (v2_count < 0 || v2_count > 99) src.Fail("# / TYPES OF OBSERV.count", "out of range");
        v2_types.clear();
      }
      for (int i = 0; i < 9 && static_cast<int>(v2_types.size()) < v2_count; ++i) {
        const std::string t = Trim(Cols(line, 10 + 6 * i, 2));
        if (t.empty()) src.Fail("# / TYPES OF OBSERV", "fewer types than the count " + std::to_string(v2_count));
        v2_types.push_back(t);
      }
    } else if (label == "INTERVAL") {
      h.interval_s = Num(src, line, 0, 10, "INTERVAL", 0.0);
    } else if (label == "TIME OF FIRST OBS") {
      Calendar c;
      c.year = IntRequired(src, line, 0, 6, "TIME OF FIRST OBS.year");
      c.month = IntRequired(src, line, 6, 6, "TIME OF FIRST OBS.month");
      c.day = IntRequired(src, line, 12, 6, "TIME OF FIRST OBS.day");
      c.hour = IntRequired(src, line, 18, 6, "TIME OF FIRST OBS.hour");
      c.minute = IntRequired(src, line, 24, 6, "TIME OF FIRST OBS.minute");
      c.second = NumRequired(src, line, 30, 13, "TIME OF FIRST OBS.second");
      if (c.year < kMinYear || c.year > kMaxYear)
        src.Fail("TIME OF FIRST OBS.year", "out of range: " + std::to_string(c.year));
      h.time_system = TimeSystemFromName(Trim(Cols(line, 48, 3)), h.file_system);
      h.first_obs = GnssTime::FromCalendar(h.time_system, c);
      h.has_first_obs = true;
    } else if (label == "GLONASS SLOT / FRQ #") {
      if (!Trim(Cols(line, 0, 3)).empty()) IntRequired(src, line, 0, 3, "GLONASS SLOT / FRQ #.count");
      for (int i = 0; i < 8; ++i) {
        const std::string sat = Trim(Cols(line, 4 + 7 * i, 3));
        if (sat.empty()) break;
        auto id = SatId::Parse(sat);
        if (!id || id->system != GnssSystem::kGlonass) src.Fail("GLONASS SLOT / FRQ #", "bad slot '" + sat + "'");
        const int k = IntRequired(src, line, 8 + 7 * i, 2, "GLONASS SLOT / FRQ #.frequency");
        if (k < -7 || k > 13) src.Fail("GLONASS SLOT / FRQ #.frequency", "out of range: " + std::to_string(k));
        h.glonass_freq_channel[id->prn] = k;
      }
    } else if (label == "LEAP SECONDS") {
      h.leap_seconds = IntRequired(src, line, 0, 6, "LEAP SECONDS");
    }
  }
  if (first) src.Fail("RINEX VERSION / TYPE", "empty input: no RINEX header");
  if (!end) src.Fail("END OF HEADER", "header not terminated (input ends before END OF HEADER)");
  if (h.version < 3.0) {
    if (v2_types.empty()) src.Fail("# / TYPES OF OBSERV", "no observation types in the RINEX 2 header");
    for (char sys : {'G', 'R', 'E', 'S', 'C', 'J'}) {
      auto& v = h.obs_types[sys];
      v.clear();
      for (const std::string& t : v2_types) v.push_back(MapV2Type(t, sys));
    }
  } else if (h.obs_types.empty()) {
    src.Fail("SYS / # / OBS TYPES", "no observation types in the RINEX 3 header");
  }
  if (!h.has_first_obs) h.time_system = TimeSystemFromName("", h.file_system);
  for (const auto& [sys, types] : h.obs_types) maps[sys] = BuildSlotMap(types);
}

bool RinexObsReader::ReadHeader(ReadError* err) {
  try {
    impl_->ParseHeader();
    impl_->header_read = true;
    return true;
  } catch (const ParseFailure& f) {
    if (err) *err = f.error;
    return false;
  }
}

void RinexObsReader::Impl::ParseSatValues(const SlotMap& m, std::string_view l, size_t first_col, size_t first_slot,
                                          size_t count, SatObs* sat) {
  for (size_t k = 0; k < count; ++k) {
    const size_t si = first_slot + k;
    if (si >= m.slots.size()) break;
    const size_t col = first_col + 16 * k;
    if (col >= l.size()) break;
    const Slot& slot = m.slots[si];
    if (!slot.kind) continue;
    double v = 0.0;
    const std::string_view f = Cols(l, col, 14);
    const detail::NumStatus st = detail::ParseNumber(f, &v);
    if (st == detail::NumStatus::kBlank) continue;
    if (st == detail::NumStatus::kBad)
      src.Fail(sat->sat.ToString() + " " + header.obs_types[SystemLetter(sat->sat.system)][si],
               "not a number: '" + std::string(f) + "'");
    SignalObs& s = sat->signals[slot.signal];
    switch (slot.kind) {
      case 'C': s.pseudorange_m = v; s.flags |= kCodeValid; break;
      case 'L': {
        s.carrier_cycles = v;
        s.flags |= kCarrierValid;
        const std::string_view lli = Cols(l, col + 14, 1);
        if (!lli.empty() && lli[0] >= '0' && lli[0] <= '9') s.lli = static_cast<uint8_t>(lli[0] - '0');
        else if (!lli.empty() && lli[0] != ' ')
          src.Fail(sat->sat.ToString() + " " + header.obs_types[SystemLetter(sat->sat.system)][si] + ".LLI", "bad loss-of-lock indicator '" + std::string(lli) + "'");
        break;
      }
      case 'D': s.doppler_hz = v; break;
      case 'S': s.cn0_dbhz = v; break;
      default: break;
    }
  }
}

bool RinexObsReader::Impl::ParseEpoch(ObsEpoch* epoch) {
  const bool v3 = header.version >= 3.0;
  for (;;) {
    if (!src.Get(&line)) return false;
    if (line.find_first_not_of(' ') == std::string::npos) continue;  // blank line between records
    ObsEpoch& e = *epoch;
    e.sats.clear();
    e.rcv_clock_offset_s = 0.0;
    int flag = 0, nsat = 0;
    Calendar c;
    if (v3 && line[0] != '>')
      src.Fail("epoch", "expected an epoch line starting with '>', got '" + line.substr(0, 20) + "'");
    // Epoch flag and satellite count: columns 32 and 33-35 in RINEX 3, 29 and 30-32 in RINEX 2.
    flag = IntRequired(src, line, v3 ? 31 : 28, 1, "epoch.flag");
    nsat = IntRequired(src, line, v3 ? 32 : 29, 3, "epoch.num_satellites");
    if (nsat < 0 || nsat > 999) src.Fail("epoch.num_satellites", "out of range");
    if (flag >= 2 && flag <= 5) {  // special records follow: skip them
      for (int i = 0; i < nsat; ++i)
        if (!src.Get(&line)) src.Fail("epoch", "truncated special-event records");
      continue;
    }
    if (flag > 6) src.Fail("epoch.flag", "invalid epoch flag " + std::to_string(flag));
    if (v3) {
      c = ReadCalendar(src, line, 2, 7, 10, 13, 16, 18, 11, 4);
      e.rcv_clock_offset_s = Num(src, line, 41, 15, "epoch.receiver_clock_offset", 0.0);
    } else {
      c = ReadCalendar(src, line, 1, 4, 7, 10, 13, 15, 11, 2);
      e.rcv_clock_offset_s = Num(src, line, 68, 12, "epoch.receiver_clock_offset", 0.0);
    }
    e.flag = flag;
    e.time = GnssTime::FromCalendar(header.time_system, c);
    if (flag == 6) {  // cycle-slip records, same layout as observations: skip
      for (int i = 0; i < nsat; ++i)
        if (!src.Get(&line)) src.Fail("epoch", "truncated cycle-slip records");
      continue;
    }
    e.sats.reserve(nsat);
    if (v3) {
      for (int i = 0; i < nsat; ++i) {
        if (!src.Get(&line))
          src.Fail("epoch", "truncated: epoch announces " + std::to_string(nsat) + " satellites, input ends after " + std::to_string(i));
        if (!line.empty() && line[0] == '>') src.Fail("epoch", "truncated: epoch announces " + std::to_string(nsat) + " satellites, got " + std::to_string(i));
        const std::string id_str(Cols(line, 0, 3));
        auto id = SatId::Parse(id_str);
        if (!id) src.Fail("satellite", "bad satellite id '" + id_str + "'");
        auto it = maps.find(SystemLetter(id->system));
        if (it == maps.end()) src.Fail("satellite", "system of " + id_str + " has no SYS / # / OBS TYPES in the header");
        SatObs so;
        so.sat = *id;
        so.signals.resize(it->second.signals.size());
        for (size_t k = 0; k < it->second.signals.size(); ++k) {
          so.signals[k].band = it->second.signals[k].first;
          so.signals[k].attr = it->second.signals[k].second;
        }
        ParseSatValues(it->second, line, 3, 0, it->second.slots.size(), &so);
        e.sats.push_back(std::move(so));
      }
    } else {
      std::vector<SatId> ids;
      ids.reserve(nsat);
      std::string l = line;
      for (int i = 0; i < nsat; ++i) {
        if (i > 0 && i % 12 == 0) {
          if (!src.Get(&l)) src.Fail("epoch.satellites", "truncated satellite list");
        }
        std::string sid(Cols(l, 32 + 3 * (i % 12), 3));
        if (sid.size() < 3) src.Fail("epoch.satellites", "satellite list shorter than the count " + std::to_string(nsat));
        if (sid[0] == ' ') sid[0] = header.file_system == 'M' ? 'G' : header.file_system;
        auto id = SatId::Parse(sid);
        if (!id) src.Fail("epoch.satellites", "bad satellite id '" + sid + "'");
        ids.push_back(*id);
      }
      for (const SatId& id : ids) {
        auto it = maps.find(SystemLetter(id.system));
        if (it == maps.end()) src.Fail("satellite", "unsupported system for " + id.ToString());
        const SlotMap& m = it->second;
        SatObs so;
        so.sat = id;
        so.signals.resize(m.signals.size());
        for (size_t k = 0; k < m.signals.size(); ++k) {
          so.signals[k].band = m.signals[k].first;
          so.signals[k].attr = m.signals[k].second;
        }
        const size_t nlines = (m.slots.size() + 4) / 5;
        for (size_t j = 0; j < nlines; ++j) {
          if (!src.Get(&line))
            src.Fail("epoch", "truncated: observations of " + id.ToString() + " end early");
          ParseSatValues(m, line, 0, 5 * j, 5, &so);
        }
        e.sats.push_back(std::move(so));
      }
    }
    for (SatObs& so : e.sats) {
      // Drop signals with no value at all, attach the GLONASS channel from the header.
      std::erase_if(so.signals, [](const SignalObs& s) {
        return std::isnan(s.pseudorange_m) && std::isnan(s.carrier_cycles) && std::isnan(s.doppler_hz) &&
               std::isnan(s.cn0_dbhz);
      });
      if (so.sat.system == GnssSystem::kGlonass) {
        auto g = header.glonass_freq_channel.find(so.sat.prn);
        if (g != header.glonass_freq_channel.end()) so.glo_freq_channel = g->second;
      }
    }
    return true;
  }
}

bool RinexObsReader::Next(ObsEpoch* epoch, ReadError* err) {
  if (err) *err = ReadError{};
  if (!impl_->header_read) {
    if (err) {
      err->source = impl_->src.name();
      err->message = "ReadHeader() must succeed before Next()";
    }
    return false;
  }
  try {
    return impl_->ParseEpoch(epoch);
  } catch (const ParseFailure& f) {
    if (err) *err = f.error;
    return false;
  }
}

bool ReadRinexObs(std::istream& in, const std::string& source_name, RinexObsHeader* header,
                  std::vector<ObsEpoch>* epochs, ReadError* err) {
  RinexObsReader r(in, source_name);
  if (!r.ReadHeader(err)) return false;
  if (header) *header = r.header();
  epochs->clear();
  ObsEpoch e;
  ReadError local;
  while (r.Next(&e, &local)) epochs->push_back(std::move(e));
  if (!local.message.empty()) {
    if (err) *err = local;
    return false;
  }
  return true;
}

}  // namespace skygvins::gnss
