#pragma once
// GNSS time systems. One instant type, GnssTime, stored as integer nanoseconds of GPS time
// (GPST) since the GPS epoch 1980-01-06 00:00:00. Every other system is a view of it:
//   GST  (Galileo) = GPST (same seconds); GST week = GPST week - 1024 (epoch 1999-08-22).
//   BDT  (BeiDou)  = GPST - 14 s;         BDT week 0 starts at GPST week 1356 + 14 s (2006-01-01).
//   UTC            = GPST - leap seconds (table below, valid through at least 2026: 18 s since 2017).
//   GLONASS        = UTC(SU) + 3 h.
// Sources: IS-GPS-200 (GPS epoch), Galileo OS SIS ICD 5.1.2, BDS-SIS-ICD-B1I 3.0 §5.2,
// GLONASS ICD 5.1 §3.3.3, IERS Bulletin C (leap seconds).
//
// Sensor time (skygvins::TimeNs) for GNSS-derived streams is GnssTime::gpst_ns(): GPST ns since 1980-01-06.
#include <compare>
#include <cstdint>
#include <string>

#include "estimator/common/time.h"

namespace skygvins::gnss {

enum class TimeSystem : uint8_t { kGpst, kGst, kBdt, kGlonass, kUtc };

struct WeekTow {
  int week = 0;        // in the requested system's own numbering (no 1024 roll-over)
  double tow_s = 0.0;  // seconds of week, [0, 604800)
};

struct Calendar {
  int year = 1980, month = 1, day = 6, hour = 0, minute = 0;
  double second = 0.0;
};

inline constexpr int64_t kSecondsPerWeek = 604800;
inline constexpr int kGstWeekOffset = 1024;   // GST week 0 = GPST week 1024
inline constexpr int kBdtWeekOffset = 1356;   // BDT week 0 = GPST week 1356
inline constexpr int kBdtMinusGpstS = -14;    // BDT = GPST - 14 s

class GnssTime {
 public:
  constexpr GnssTime() = default;
  static constexpr GnssTime FromGpstNs(int64_t ns) { GnssTime t; t.ns_ = ns; return t; }
  // Week/seconds-of-week in `sys` (for kUtc/kGlonass "week" counts from 1980-01-06 in that scale).
  static GnssTime FromWeekTow(TimeSystem sys, int week, double tow_s);
  // Civil date and time read in `sys` (e.g. a RINEX epoch tagged GLO or UTC).
  static GnssTime FromCalendar(TimeSystem sys, const Calendar& c);

  constexpr int64_t gpst_ns() const { return ns_; }
  constexpr TimeNs ToTimeNs() const { return ns_; }
  WeekTow ToWeekTow(TimeSystem sys = TimeSystem::kGpst) const;
  Calendar ToCalendar(TimeSystem sys = TimeSystem::kGpst) const;
  // "2020-06-25 00:00:30.0000000 GPST"
  std::string ToString(TimeSystem sys = TimeSystem::kGpst) const;

  // Seconds since the GPS epoch as double (sub-microsecond precision is kept by the integer form).
  double GpstSeconds() const { return static_cast<double>(ns_) * 1e-9; }

  GnssTime operator+(double dt_s) const { return FromGpstNs(ns_ + SecToNs(dt_s)); }
  GnssTime operator-(double dt_s) const { return FromGpstNs(ns_ - SecToNs(dt_s)); }
  // Difference in seconds (exact to 1 ns).
  double operator-(const GnssTime& o) const { return static_cast<double>(ns_ - o.ns_) / 1e9; }
  friend constexpr auto operator<=>(const GnssTime&, const GnssTime&) = default;

 private:
  int64_t ns_ = 0;
};

// GPST - UTC in whole seconds at the GPST instant t (0 before 1981-07-01).
int LeapSecondsAtGpst(const GnssTime& t);
// GPST - UTC for an instant given as a UTC count of seconds since 1980-01-06 00:00 UTC.
int LeapSecondsAtUtc(int64_t utc_seconds_since_gps_epoch);

// Offset (s) added to GPST to get `sys` time: GST 0, BDT -14, UTC -leap, GLONASS -leap + 10800.
double SystemMinusGpstSeconds(TimeSystem sys, const GnssTime& t);

// Days since 1970-01-01 of a civil date (proleptic Gregorian); exposed for tests and readers.
int64_t DaysFromCivil(int y, int m, int d);

// Adjusts a week/tow pair so that tow is within +-302400 s of a reference tow (week roll-over).
GnssTime NearestWeekTow(TimeSystem sys, double tow_s, const GnssTime& reference);

}  // namespace skygvins::gnss
