#include "estimator/gnss/gnss_time.h"

#include <array>
#include <cmath>
#include <cstdio>

namespace skygvins::gnss {
namespace {

constexpr int64_t kNs = 1'000'000'000;
// Days from 1970-01-01 to the GPS epoch 1980-01-06.
constexpr int64_t kGpsEpochDays = 3657;

struct Leap {
  int y, m, d;  // UTC date from which GPST - UTC = value
  int value;
};
// IERS Bulletin C history, expressed as GPST - UTC (TAI - UTC - 19).
constexpr std::array<Leap, 18> kLeaps{{{1981, 7, 1, 1},  {1982, 7, 1, 2},  {1983, 7, 1, 3},  {1985, 7, 1, 4},
                                       {1988, 1, 1, 5},  {1990, 1, 1, 6},  {1991, 1, 1, 7},  {1992, 7, 1, 8},
                                       {1993, 7, 1, 9},  {1994, 7, 1, 10}, {1996, 1, 1, 11}, {1997, 7, 1, 12},
                                       {1999, 1, 1, 13}, {2006, 1, 1, 14}, {2009, 1, 1, 15}, {2012, 7, 1, 16},
                                       {2015, 7, 1, 17}, {2017, 1, 1, 18}}};

int64_t FloorDiv(int64_t a, int64_t b) { return a / b - ((a % b != 0) && ((a < 0) != (b < 0))); }

}  // namespace

int64_t DaysFromCivil(int y, int m, int d) {
  // H. Hinnant's days_from_civil.
  y -= m <= 2;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const int64_t yoe = y - era * 400;
  const int64_t doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

int LeapSecondsAtUtc(int64_t utc_s) {
  int v = 0;
  for (const Leap& l : kLeaps) {
    const int64_t at = (DaysFromCivil(l.y, l.m, l.d) - kGpsEpochDays) * 86400;
    if (utc_s >= at) v = l.value;
  }
  return v;
}

int LeapSecondsAtGpst(const GnssTime& t) {
  const int64_t gps_s = FloorDiv(t.gpst_ns(), kNs);
  int v = 0;
  for (const Leap& l : kLeaps) {
    const int64_t at_gps = (DaysFromCivil(l.y, l.m, l.d) - kGpsEpochDays) * 86400 + l.value;
    if (gps_s >= at_gps) v = l.value;
  }
  return v;
}

double SystemMinusGpstSeconds(TimeSystem sys, const GnssTime& t) {
  switch (sys) {
    case TimeSystem::kGpst: case TimeSystem::kGst: return 0.0;
    case TimeSystem::kBdt: return kBdtMinusGpstS;
    case TimeSystem::kUtc: return -LeapSecondsAtGpst(t);
    case TimeSystem::kGlonass: return -LeapSecondsAtGpst(t) + 10800.0;
  }
  return 0.0;
}

namespace {
// Converts a count of nanoseconds since 1980-01-06 00:00 read in `sys` into GPST ns.
int64_t SystemNsToGpstNs(TimeSystem sys, int64_t ns) {
  switch (sys) {
    case TimeSystem::kGpst: case TimeSystem::kGst: return ns;
    case TimeSystem::kBdt: return ns - kBdtMinusGpstS * kNs;
    case TimeSystem::kUtc: return ns + LeapSecondsAtUtc(FloorDiv(ns, kNs)) * kNs;
    case TimeSystem::kGlonass: {
      const int64_t utc = ns - 10800 * kNs;
      return utc + LeapSecondsAtUtc(FloorDiv(utc, kNs)) * kNs;
    }
  }
  return ns;
}
int64_t GpstNsToSystemNs(TimeSystem sys, const GnssTime& t) {
  return t.gpst_ns() + static_cast<int64_t>(std::llround(SystemMinusGpstSeconds(sys, t))) * kNs;
}
int WeekOffset(TimeSystem sys) {
  return sys == TimeSystem::kGst ? kGstWeekOffset : sys == TimeSystem::kBdt ? kBdtWeekOffset : 0;
}
}  // namespace

GnssTime GnssTime::FromWeekTow(TimeSystem sys, int week, double tow_s) {
  const int64_t ns = (static_cast<int64_t>(week) + WeekOffset(sys)) * kSecondsPerWeek * kNs + SecToNs(tow_s);
  return FromGpstNs(SystemNsToGpstNs(sys, ns));
}

GnssTime GnssTime::FromCalendar(TimeSystem sys, const Calendar& c) {
  const int64_t days = DaysFromCivil(c.year, c.month, c.day) - kGpsEpochDays;
  const int64_t whole = days * 86400 + c.hour * 3600 + c.minute * 60;
  return FromGpstNs(SystemNsToGpstNs(sys, whole * kNs + SecToNs(c.second)));
}

WeekTow GnssTime::ToWeekTow(TimeSystem sys) const {
  const int64_t ns = GpstNsToSystemNs(sys, *this);
  const int64_t week_ns = kSecondsPerWeek * kNs;
  const int64_t w = FloorDiv(ns, week_ns);
  WeekTow out;
  out.week = static_cast<int>(w) - WeekOffset(sys);
  out.tow_s = static_cast<double>(ns - w * week_ns) * 1e-9;
  return out;
}

Calendar GnssTime::ToCalendar(TimeSystem sys) const {
  const int64_t ns = GpstNsToSystemNs(sys, *this);
  const int64_t s = FloorDiv(ns, kNs);
  const int64_t frac = ns - s * kNs;
  int64_t z = FloorDiv(s, 86400) + kGpsEpochDays + 719468;  // civil_from_days (Hinnant)
  const int64_t sod = s - FloorDiv(s, 86400) * 86400;
  const int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const int64_t doe = z - era * 146097;
  const int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const int64_t mp = (5 * doy + 2) / 153;
  Calendar c;
  c.day = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  c.month = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  c.year = static_cast<int>(yoe + era * 400 + (c.month <= 2));
  c.hour = static_cast<int>(sod / 3600);
  c.minute = static_cast<int>((sod % 3600) / 60);
  c.second = static_cast<double>(sod % 60) + static_cast<double>(frac) * 1e-9;
  return c;
}

std::string GnssTime::ToString(TimeSystem sys) const {
  static constexpr const char* kNames[] = {"GPST", "GST", "BDT", "GLO", "UTC"};
  const Calendar c = ToCalendar(sys);
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%04d-%02d-%02d %02d:%02d:%010.7f %s", c.year, c.month, c.day, c.hour, c.minute,
                c.second, kNames[static_cast<int>(sys)]);
  return buf;
}

GnssTime NearestWeekTow(TimeSystem sys, double tow_s, const GnssTime& reference) {
  const WeekTow ref = reference.ToWeekTow(sys);
  int week = ref.week;
  if (tow_s - ref.tow_s > 302400.0) --week;
  if (tow_s - ref.tow_s < -302400.0) ++week;
  return GnssTime::FromWeekTow(sys, week, tow_s);
}

}  // namespace skygvins::gnss
