#include "estimator/gnss/rinex_writer.h"

#include <cmath>
#include <cstdio>
#include <string_view>

namespace skygvins::gnss {
namespace {

// A header line: content padded/cut to 60 columns, then the label.
void HeaderLine(std::ostream& out, std::string_view content, std::string_view label) {
  std::string s(content.substr(0, 60));
  s.resize(60, ' ');
  out << s << label << '\n';
}

std::string Fmt(const char* fmt, auto... args) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), fmt, args...);
  return buf;
}

// D19.12 as E (RTKLIB and our reader accept both); tiny values written as 0 to keep 2-digit exponents.
std::string Num19(double v) {
  if (!std::isfinite(v) || std::abs(v) < 1e-99) v = 0.0;
  return Fmt("%19.12E", v);
}

}  // namespace

std::map<char, std::vector<std::string>> ObsTypesFromEpochs(const std::vector<ObsEpoch>& epochs) {
  std::map<char, std::vector<std::string>> codes;
  for (const ObsEpoch& e : epochs)
    for (const SatObs& s : e.sats) {
      auto& v = codes[SystemLetter(s.sat.system)];
      for (const SignalObs& g : s.signals) {
        const std::string c = g.Code();
        bool seen = false;
        for (size_t i = 0; i < v.size(); i += 4) seen = seen || v[i].substr(1) == c;
        if (!seen)
          for (char k : {'C', 'L', 'D', 'S'}) v.push_back(std::string(1, k) + c);
      }
    }
  return codes;
}

void WriteRinexObsHeader(std::ostream& out, const RinexObsHeader& h) {
  char sys = 'M';
  if (h.obs_types.size() == 1) sys = h.obs_types.begin()->first;
  HeaderLine(out, Fmt("%9.2f%11s%-20s%c%-19s", 3.04, "", "OBSERVATION DATA", sys, ""), "RINEX VERSION / TYPE");
  HeaderLine(out, Fmt("%-20s%-20s%-20s", "skygvins", "", ""), "PGM / RUN BY / DATE");
  HeaderLine(out, h.marker_name.empty() ? "UNKNOWN" : h.marker_name, "MARKER NAME");
  HeaderLine(out, "NON_GEODETIC", "MARKER TYPE");
  HeaderLine(out, "", "OBSERVER / AGENCY");
  HeaderLine(out, Fmt("%-20s%-20.20s%-20s", "", h.receiver_type.c_str(), ""), "REC # / TYPE / VERS");
  HeaderLine(out, Fmt("%-20s%-20.20s", "", h.antenna_type.c_str()), "ANT # / TYPE");
  HeaderLine(out, Fmt("%14.4f%14.4f%14.4f", h.approx_p_ecef.x(), h.approx_p_ecef.y(), h.approx_p_ecef.z()),
             "APPROX POSITION XYZ");
  HeaderLine(out, Fmt("%14.4f%14.4f%14.4f", h.antenna_delta_hen.x(), h.antenna_delta_hen.y(), h.antenna_delta_hen.z()),
             "ANTENNA: DELTA H/E/N");
  for (const auto& [s, types] : h.obs_types) {
    std::string line = Fmt("%c  %3d", s, static_cast<int>(types.size()));
    for (size_t i = 0; i < types.size(); ++i) {
      if (i > 0 && i % 13 == 0) {
        HeaderLine(out, line, "SYS / # / OBS TYPES");
        line = "      ";
      }
      line += " " + types[i].substr(0, 3);
    }
    HeaderLine(out, line, "SYS / # / OBS TYPES");
  }
  HeaderLine(out, "DBHZ", "SIGNAL STRENGTH UNIT");
  if (h.interval_s > 0) HeaderLine(out, Fmt("%10.3f", h.interval_s), "INTERVAL");
  const Calendar c = h.first_obs.ToCalendar(TimeSystem::kGpst);
  HeaderLine(out, Fmt("%6d%6d%6d%6d%6d%13.7f     %-3s", c.year, c.month, c.day, c.hour, c.minute, c.second, "GPS"),
             "TIME OF FIRST OBS");
  if (!h.glonass_freq_channel.empty()) {
    std::string line = Fmt("%3d ", static_cast<int>(h.glonass_freq_channel.size()));
    int n = 0;
    for (const auto& [prn, k] : h.glonass_freq_channel) {
      if (n > 0 && n % 8 == 0) {
        HeaderLine(out, line, "GLONASS SLOT / FRQ #");
        line = "    ";
      }
      line += Fmt("R%02d %2d ", prn, k);
      ++n;
    }
    HeaderLine(out, line, "GLONASS SLOT / FRQ #");
  }
  if (h.obs_types.count('R')) HeaderLine(out, " C1C    0.000 C1P    0.000 C2C    0.000 C2P    0.000", "GLONASS COD/PHS/BIS");
  HeaderLine(out, "", "END OF HEADER");
}

void WriteRinexObsEpoch(std::ostream& out, const RinexObsHeader& h, const ObsEpoch& e) {
  const Calendar c = e.time.ToCalendar(TimeSystem::kGpst);
  std::vector<const SatObs*> sats;
  for (const SatObs& s : e.sats)
    if (h.obs_types.count(SystemLetter(s.sat.system))) sats.push_back(&s);
  std::string line = Fmt("> %4d %02d %02d %02d %02d%11.7f  %d%3d", c.year, c.month, c.day, c.hour, c.minute, c.second,
                         e.flag == 1 ? 1 : 0, static_cast<int>(sats.size()));
  if (e.rcv_clock_offset_s != 0.0) line += Fmt("      %15.12f", e.rcv_clock_offset_s);
  out << line << '\n';
  for (const SatObs* s : sats) {
    const auto& types = h.obs_types.at(SystemLetter(s->sat.system));
    std::string l = s->sat.ToString();
    size_t last_nonblank = l.size();
    for (const std::string& t : types) {
      double v = kNaN;
      uint8_t lli = 0;
      if (t.size() == 3) {
        const SignalObs* g = s->Find(t[1], t[2]);
        if (g) {
          if (t[0] == 'C') v = g->pseudorange_m;
          if (t[0] == 'L') { v = g->carrier_cycles; lli = g->lli; }
          if (t[0] == 'D') v = g->doppler_hz;
          if (t[0] == 'S') v = g->cn0_dbhz;
        }
      }
      if (std::isfinite(v) && std::abs(v) < 1e10) {
        l += Fmt("%14.3f", v);
        l += (lli > 0 && lli <= 9) ? static_cast<char>('0' + lli) : ' ';
        l += ' ';
        last_nonblank = l.size() - (lli > 0 ? 1 : 2);
      } else {
        l += std::string(16, ' ');
      }
    }
    l.resize(last_nonblank);
    out << l << '\n';
  }
}

void WriteRinexNavHeader(std::ostream& out, const EphemerisStore& store, const RinexNavWriteOptions& opt) {
  HeaderLine(out, Fmt("%9.2f%11s%-20s%-20s", 3.04, "", "N: GNSS NAV DATA", "M: MIXED"), "RINEX VERSION / TYPE");
  HeaderLine(out, Fmt("%-20.20s%-20s%-20s", opt.program.c_str(), "", ""), "PGM / RUN BY / DATE");
  auto iono = [&](const char* tag, const std::array<double, 4>& v) {
    HeaderLine(out, Fmt("%-4s %12.4E%12.4E%12.4E%12.4E", tag, v[0], v[1], v[2], v[3]), "IONOSPHERIC CORR");
  };
  if (store.iono_gps.valid) {
    iono("GPSA", store.iono_gps.alpha);
    iono("GPSB", store.iono_gps.beta);
  }
  if (store.iono_beidou.valid) {
    iono("BDSA", store.iono_beidou.alpha);
    iono("BDSB", store.iono_beidou.beta);
  }
  if (store.leap_seconds >= 0) HeaderLine(out, Fmt("%6d", store.leap_seconds), "LEAP SECONDS");
  HeaderLine(out, "", "END OF HEADER");
}

void WriteRinexNavRecord(std::ostream& out, const KeplerEphemeris& k) {
  TimeSystem ts = TimeSystem::kGpst;
  if (k.sat.system == GnssSystem::kBeidou) ts = TimeSystem::kBdt;
  if (k.sat.system == GnssSystem::kGalileo) ts = TimeSystem::kGst;
  const Calendar c = k.toc.ToCalendar(ts);
  // Week written as in RINEX 3: GPS week for G and E (Galileo aligned to GPS), BDT week for C.
  const int week = k.sat.system == GnssSystem::kBeidou ? k.toe.ToWeekTow(TimeSystem::kBdt).week
                                                       : k.toe.ToWeekTow(TimeSystem::kGpst).week;
  const double toe_sow = k.toe.ToWeekTow(ts).tow_s;
  std::string s = Fmt("%s %04d %02d %02d %02d %02d %02d", k.sat.ToString().c_str(), c.year, c.month, c.day, c.hour,
                      c.minute, static_cast<int>(std::lround(c.second)));
  s += Num19(k.af0) + Num19(k.af1) + Num19(k.af2) + "\n";
  auto orbit = [&](double a, double b, double c2, double d) {
    s += "    " + Num19(a) + Num19(b) + Num19(c2) + Num19(d) + "\n";
  };
  const bool gal = k.sat.system == GnssSystem::kGalileo, bds = k.sat.system == GnssSystem::kBeidou;
  orbit(k.iode, k.crs, k.delta_n, k.m0);
  orbit(k.cuc, k.e, k.cus, k.sqrt_a);
  orbit(toe_sow, k.cic, k.omega0, k.cis);
  orbit(k.i0, k.crc, k.omega, k.omega_dot);
  orbit(k.idot, gal ? k.data_source : (bds ? 0.0 : k.codes_on_l2), week, 0.0);
  orbit(k.sv_accuracy_m, k.health, k.tgd[0], (gal || bds) ? k.tgd[1] : k.iodc);
  s += "    " + Num19(k.transmission_sow) + Num19(bds ? k.iodc : (gal ? 0.0 : k.fit_interval_h)) + "\n";
  out << s;
}

void WriteRinexNavRecord(std::ostream& out, const GlonassEphemeris& g) {
  const Calendar c = g.toe.ToCalendar(TimeSystem::kUtc);
  std::string s = Fmt("%s %04d %02d %02d %02d %02d %02d", g.sat.ToString().c_str(), c.year, c.month, c.day, c.hour,
                      c.minute, static_cast<int>(std::lround(c.second)));
  s += Num19(-g.tau_n) + Num19(g.gamma_n) + Num19(g.frame_time_sow) + "\n";
  for (int i = 0; i < 3; ++i) {
    const double last = i == 0 ? g.health : (i == 1 ? g.freq_channel : g.age_days);
    s += "    " + Num19(g.p_pz90[i] / 1e3) + Num19(g.v_pz90[i] / 1e3) + Num19(g.a_pz90[i] / 1e3) + Num19(last) + "\n";
  }
  out << s;
}

void WriteRinexNav(std::ostream& out, const EphemerisStore& store, const RinexNavWriteOptions& opt) {
  WriteRinexNavHeader(out, store, opt);
  for (const KeplerEphemeris& k : store.AllKepler()) {
    const GnssSystem s = k.sat.system;
    if ((s == GnssSystem::kGps && opt.write_gps) || (s == GnssSystem::kGalileo && opt.write_galileo) ||
        (s == GnssSystem::kBeidou && opt.write_beidou))
      WriteRinexNavRecord(out, k);
  }
  if (opt.write_glonass)
    for (const GlonassEphemeris& g : store.AllGlonass()) WriteRinexNavRecord(out, g);
}

}  // namespace skygvins::gnss
