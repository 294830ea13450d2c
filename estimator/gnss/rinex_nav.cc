#include "estimator/gnss/rinex_nav.h"

#include <cmath>
#include <vector>

#include "estimator/gnss/rinex_util.h"

namespace skygvins::gnss {

using detail::Cols;
using detail::kMaxYear;
using detail::kMinYear;
using detail::IntRequired;
using detail::LineSource;
using detail::Num;
using detail::NumRequired;
using detail::ParseFailure;
using detail::Trim;

namespace {

constexpr const char* kKeplerFields[] = {
    "af0", "af1", "af2", "iode", "crs", "delta_n", "m0", "cuc", "e", "cus", "sqrt_a", "toe", "cic", "omega0", "cis",
    "i0", "crc", "omega", "omega_dot", "idot", "codes_l2/data_sources", "week", "l2p_flag/spare", "sv_accuracy",
    "health", "tgd/bgd_e5a/tgd1", "iodc/bgd_e5b/tgd2", "transmission_time", "fit_interval/aodc", "spare", "spare"};
constexpr const char* kGlonassFields[] = {"-tau_n", "gamma_n", "frame_time", "x", "vx", "ax", "health", "y", "vy",
                                          "ay", "frequency_number", "z", "vz", "az", "age", "status_flags",
                                          "l1l2_delay", "urai", "health_flags"};

struct Record {
  char sys = 'G';
  int prn = 0;
  Calendar toc;
  std::vector<double> d;
  long first_line = 0;
};

class NavParser {
 public:
  NavParser(std::istream& in, const std::string& name, EphemerisStore* store, RinexNavStats* stats)
      : src_(in, name), store_(store), stats_(stats) {}

  void Run() {
    ParseHeader();
    while (ReadRecord()) {
    }
  }

 private:
  void ParseIono(const std::string& line, size_t col0, std::array<double, 4>* out, const char* field) {
    for (int i = 0; i < 4; ++i) (*out)[i] = NumRequired(src_, line, col0 + 12 * i, 12, field);
  }

  void ParseHeader() {
    std::string line;
    bool first = true, end = false;
    bool have_a = false, have_b = false, have_ba = false, have_bb = false;
    while (src_.Get(&line)) {
      const std::string label = Trim(Cols(line, 60, 20));
      if (first) {
        if (label != "RINEX VERSION / TYPE") src_.Fail("RINEX VERSION / TYPE", "first header line must be RINEX VERSION / TYPE");
        version_ = NumRequired(src_, line, 0, 9, "RINEX VERSION / TYPE.version");
        if (version_ < 2.0 || version_ >= 4.0) src_.Fail("RINEX VERSION / TYPE.version", "unsupported version " + Trim(Cols(line, 0, 9)));
        const std::string type(Cols(line, 20, 1));
        if (version_ < 3.0) {
          if (type == "N") v2_sys_ = 'G';
          else if (type == "G") v2_sys_ = 'R';
          else if (type == "H") v2_sys_ = 'S';
          else if (type == "E") v2_sys_ = 'E';
          else src_.Fail("RINEX VERSION / TYPE.type", "not a navigation file (type '" + type + "')");
        } else if (type != "N") {
          src_.Fail("RINEX VERSION / TYPE.type", "not a navigation file (type '" + type + "')");
        }
        first = false;
        continue;
      }
      if (label == "END OF HEADER") {
        end = true;
        break;
      } else if (label == "ION ALPHA") {
        ParseIono(line, 2, &store_->iono_gps.alpha, "ION ALPHA");
        have_a = true;
      } else if (label == "ION BETA") {
        ParseIono(line, 2, &store_->iono_gps.beta, "ION BETA");
        have_b = true;
      } else if (label == "IONOSPHERIC CORR") {
        const std::string kind(Cols(line, 0, 4));
        if (kind == "GPSA") { ParseIono(line, 5, &store_->iono_gps.alpha, "IONOSPHERIC CORR.GPSA"); have_a = true; }
        if (kind == "GPSB") { ParseIono(line, 5, &store_->iono_gps.beta, "IONOSPHERIC CORR.GPSB"); have_b = true; }
        if (kind == "BDSA") { ParseIono(line, 5, &store_->iono_beidou.alpha, "IONOSPHERIC CORR.BDSA"); have_ba = true; }
        if (kind == "BDSB") { ParseIono(line, 5, &store_->iono_beidou.beta, "IONOSPHERIC CORR.BDSB"); have_bb = true; }
      } else if (label == "LEAP SECONDS") {
        store_->leap_seconds = IntRequired(src_, line, 0, 6, "LEAP SECONDS");
      }
    }
    if (first) src_.Fail("RINEX VERSION / TYPE", "empty input: no RINEX header");
    if (!end) src_.Fail("END OF HEADER", "header not terminated (input ends before END OF HEADER)");
    if (have_a && have_b) store_->iono_gps.valid = true;
    if (have_ba && have_bb) store_->iono_beidou.valid = true;
    if (stats_) stats_->version = version_;
  }

  // Expected broadcast-orbit line count (after the first line) and whether more may follow (3.05 GLONASS).
  int OrbitLines(char sys) const {
    switch (sys) {
      case 'R': case 'S': return 3;
      default: return 7;
    }
  }

  bool ReadRecord() {
    std::string line;
    for (;;) {
      if (!src_.Get(&line)) return false;
      if (line.find_first_not_of(' ') != std::string::npos) break;
    }
    Record r;
    r.first_line = src_.line_no();
    const bool v3 = version_ >= 3.0;
    size_t c0 = 0, orbit_col = 3;
    constexpr size_t vstep = 19;
    if (v3) {
      r.sys = line[0];
      if (std::string("GRECJSI").find(r.sys) == std::string::npos)
        src_.Fail("satellite", "unknown system letter '" + std::string(1, r.sys) + "' at a record start");
      r.prn = IntRequired(src_, line, 1, 2, "satellite.prn");
      r.toc.year = IntRequired(src_, line, 4, 4, "toc.year");
      r.toc.month = IntRequired(src_, line, 9, 2, "toc.month");
      r.toc.day = IntRequired(src_, line, 12, 2, "toc.day");
      r.toc.hour = IntRequired(src_, line, 15, 2, "toc.hour");
      r.toc.minute = IntRequired(src_, line, 18, 2, "toc.minute");
      r.toc.second = NumRequired(src_, line, 21, 2, "toc.second");
      c0 = 23;
      orbit_col = 4;
    } else {
      r.sys = v2_sys_;
      r.prn = IntRequired(src_, line, 0, 2, "satellite.prn");
      r.toc.year = IntRequired(src_, line, 3, 2, "toc.year");
      r.toc.year += r.toc.year < 80 ? 2000 : 1900;
      r.toc.month = IntRequired(src_, line, 6, 2, "toc.month");
      r.toc.day = IntRequired(src_, line, 9, 2, "toc.day");
      r.toc.hour = IntRequired(src_, line, 12, 2, "toc.hour");
      r.toc.minute = IntRequired(src_, line, 15, 2, "toc.minute");
      r.toc.second = NumRequired(src_, line, 17, 5, "toc.second");
      c0 = 22;
    }
    if (r.prn < 1) src_.Fail("satellite.prn", "PRN must be positive");
    if (r.toc.year < kMinYear || r.toc.year > kMaxYear) src_.Fail("toc.year", "out of range: " + std::to_string(r.toc.year));
    if (r.toc.month < 1 || r.toc.month > 12 || r.toc.day < 1 || r.toc.day > 31 || r.toc.hour > 23 || r.toc.hour < 0 ||
        r.toc.minute > 59 || r.toc.minute < 0 || r.toc.second < 0 || r.toc.second >= 61)
      src_.Fail("toc", "epoch out of range");
    const bool glo = r.sys == 'R';
    const char* const* names = glo ? kGlonassFields : kKeplerFields;
    const size_t nnames = glo ? std::size(kGlonassFields) : std::size(kKeplerFields);
    auto name_of = [&](size_t i) { return i < nnames ? names[i] : "spare"; };
    for (int i = 0; i < 3; ++i) r.d.push_back(Num(src_, line, c0 + vstep * i, vstep, name_of(r.d.size()), 0.0));
    const int need = OrbitLines(r.sys);
    int got = 0;
    for (;;) {
      if (!src_.Get(&line)) break;
      const bool continuation = !line.empty() && line[0] == ' ';
      if (v3 && got >= need && !continuation) {
        src_.Unget();
        break;
      }
      if (v3 && !continuation) {
        src_.Fail("record", "truncated " + std::string(1, r.sys) + std::to_string(r.prn) + " record: " + std::to_string(got) +
                                " broadcast-orbit lines, " + std::to_string(need) + " expected");
      }
      for (int i = 0; i < 4; ++i) r.d.push_back(Num(src_, line, orbit_col + vstep * i, vstep, name_of(r.d.size()), 0.0));
      ++got;
      if (!v3 && got == need) break;
      if (v3 && got > need + 1) src_.Fail("record", "too many broadcast-orbit lines");
    }
    if (got < need)
      src_.Fail("record", "truncated " + std::string(1, r.sys) + std::to_string(r.prn) + " record (starting line " +
                              std::to_string(r.first_line) + "): " + std::to_string(got) + " broadcast-orbit lines, " +
                              std::to_string(need) + " expected");
    Store(r);
    return true;
  }

  [[noreturn]] void FailAt(const Record& r, const char* field, const std::string& msg) {
    ParseFailure f;
    f.error.source = src_.name();
    f.error.line = r.first_line;
    f.error.field = field;
    f.error.message = std::string(1, r.sys) + (r.prn < 10 ? "0" : "") + std::to_string(r.prn) + ": " + msg;
    throw f;
  }

  // A flag or count broadcast as a float field: must be a finite value an int holds.
  int IntField(const Record& r, double v, const char* field) {
    if (!(std::isfinite(v) && std::abs(v) <= 1.0e9)) FailAt(r, field, "not a valid integer value: " + std::to_string(v));
    return static_cast<int>(v);
  }

  void Store(const Record& r) {
    const std::vector<double>& d = r.d;
    if (r.sys == 'R') {
      GlonassEphemeris g;
      g.sat = SatId{GnssSystem::kGlonass, r.prn};
      g.toe = GnssTime::FromCalendar(TimeSystem::kUtc, r.toc);
      g.tau_n = -d[0];
      g.gamma_n = d[1];
      g.frame_time_sow = d[2];
      g.p_pz90 = Eigen::Vector3d(d[3], d[7], d[11]) * 1e3;
      g.v_pz90 = Eigen::Vector3d(d[4], d[8], d[12]) * 1e3;
      g.a_pz90 = Eigen::Vector3d(d[5], d[9], d[13]) * 1e3;
      g.health = IntField(r, d[6], "health");
      g.freq_channel = IntField(r, std::round(d[10]), "frequency_number");
      g.age_days = IntField(r, d[14], "age");
      const double rn = g.p_pz90.norm();
      if (!(rn > 2.0e7 && rn < 3.0e7)) FailAt(r, "x/y/z", "orbit radius " + std::to_string(rn) + " m out of range");
      if (g.freq_channel < -7 || g.freq_channel > 13) FailAt(r, "frequency_number", "out of range");
      if (std::abs(g.tau_n) > 1.0) FailAt(r, "-tau_n", "clock bias out of range");
      store_->Add(g);
      if (stats_) ++stats_->glonass;
      return;
    }
    if (r.sys == 'S' || r.sys == 'J' || r.sys == 'I' || (r.sys != 'G' && r.sys != 'E' && r.sys != 'C')) {
      if (stats_) ++stats_->ignored;
      return;
    }
    KeplerEphemeris k;
    TimeSystem ts = TimeSystem::kGpst;
    if (r.sys == 'G') k.sat.system = GnssSystem::kGps;
    if (r.sys == 'E') { k.sat.system = GnssSystem::kGalileo; ts = TimeSystem::kGst; }
    if (r.sys == 'C') { k.sat.system = GnssSystem::kBeidou; ts = TimeSystem::kBdt; }
    k.sat.prn = r.prn;
    k.toc = GnssTime::FromCalendar(ts, r.toc);
    k.af0 = d[0]; k.af1 = d[1]; k.af2 = d[2];
    k.iode = d[3]; k.crs = d[4]; k.delta_n = d[5]; k.m0 = d[6];
    k.cuc = d[7]; k.e = d[8]; k.cus = d[9]; k.sqrt_a = d[10];
    k.toe_sow = d[11]; k.cic = d[12]; k.omega0 = d[13]; k.cis = d[14];
    k.i0 = d[15]; k.crc = d[16]; k.omega = d[17]; k.omega_dot = d[18];
    k.idot = d[19];
    k.sv_accuracy_m = d[23];
    k.health = IntField(r, d[24], "health");
    k.tgd[0] = d[25];
    k.transmission_sow = d[27];
    if (r.sys == 'G') {
      k.codes_on_l2 = IntField(r, d[20], "codes_l2/data_sources");
      k.iodc = d[26];
      k.fit_interval_h = d[28];
    } else if (r.sys == 'E') {
      k.data_source = IntField(r, d[20], "codes_l2/data_sources");
      k.tgd[1] = d[26];
      k.iodc = d[3];
    } else {
      k.tgd[1] = d[26];
      k.iodc = d[28];
    }
    if (!(k.sqrt_a > 1000.0 && k.sqrt_a < 10000.0)) FailAt(r, "sqrt_a", "out of range: " + std::to_string(k.sqrt_a));
    if (!(k.e >= 0.0 && k.e < 0.5)) FailAt(r, "e", "eccentricity out of range: " + std::to_string(k.e));
    if (!(k.toe_sow >= 0.0 && k.toe_sow < 604800.0)) FailAt(r, "toe", "seconds of week out of range");
    if (std::abs(k.af0) > 1.0) FailAt(r, "af0", "clock bias out of range");
    k.toe = NearestWeekTow(ts, k.toe_sow, k.toc);
    k.week = k.toe.ToWeekTow(ts).week;
    store_->Add(k);
    if (stats_) {
      if (r.sys == 'G') ++stats_->gps;
      if (r.sys == 'E') ++stats_->galileo;
      if (r.sys == 'C') ++stats_->beidou;
    }
  }

  LineSource src_;
  EphemerisStore* store_;
  RinexNavStats* stats_;
  double version_ = 0.0;
  char v2_sys_ = 'G';
};

}  // namespace

bool ReadRinexNav(std::istream& in, const std::string& source_name, EphemerisStore* store, ReadError* err,
                  RinexNavStats* stats) {
  if (stats) *stats = RinexNavStats{};
  try {
    NavParser p(in, source_name, store, stats);
    p.Run();
    return true;
  } catch (const ParseFailure& f) {
    if (err) *err = f.error;
    return false;
  }
}

}  // namespace skygvins::gnss
