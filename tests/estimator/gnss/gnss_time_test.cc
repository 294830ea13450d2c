#include "estimator/gnss/gnss_time.h"

#include <gtest/gtest.h>

namespace skygvins::gnss {
namespace {

TEST(GnssTime, GpsEpochIsWeekZero) {
  const GnssTime t = GnssTime::FromCalendar(TimeSystem::kGpst, {1980, 1, 6, 0, 0, 0.0});
  EXPECT_EQ(t.gpst_ns(), 0);
  const WeekTow wt = t.ToWeekTow();
  EXPECT_EQ(wt.week, 0);
  EXPECT_DOUBLE_EQ(wt.tow_s, 0.0);
}

TEST(GnssTime, CalendarToWeekTowKnownDates) {
  // 2020-06-25 00:00:00 GPST is GPS week 2111, Thursday -> tow 4 * 86400 (ESBC data day).
  const GnssTime t = GnssTime::FromCalendar(TimeSystem::kGpst, {2020, 6, 25, 0, 0, 0.0});
  EXPECT_EQ(t.ToWeekTow().week, 2111);
  EXPECT_DOUBLE_EQ(t.ToWeekTow().tow_s, 345600.0);
  // 2005-04-02 (GEONET data): week 1316, Saturday.
  const GnssTime g = GnssTime::FromCalendar(TimeSystem::kGpst, {2005, 4, 2, 0, 0, 30.005});
  EXPECT_EQ(g.ToWeekTow().week, 1316);
  EXPECT_NEAR(g.ToWeekTow().tow_s, 6 * 86400 + 30.005, 1e-9);
}

TEST(GnssTime, RoundTripsCalendarInEverySystem) {
  for (TimeSystem sys : {TimeSystem::kGpst, TimeSystem::kGst, TimeSystem::kBdt, TimeSystem::kUtc, TimeSystem::kGlonass}) {
    const Calendar c{2024, 2, 29, 23, 59, 59.1234567};
    const Calendar back = GnssTime::FromCalendar(sys, c).ToCalendar(sys);
    EXPECT_EQ(back.year, 2024);
    EXPECT_EQ(back.month, 2);
    EXPECT_EQ(back.day, 29);
    EXPECT_EQ(back.hour, 23);
    EXPECT_EQ(back.minute, 59);
    EXPECT_NEAR(back.second, 59.1234567, 1e-9);
  }
}

TEST(GnssTime, LeapSecondsTable) {
  EXPECT_EQ(LeapSecondsAtGpst(GnssTime::FromCalendar(TimeSystem::kGpst, {1981, 6, 30, 0, 0, 0})), 0);
  EXPECT_EQ(LeapSecondsAtGpst(GnssTime::FromCalendar(TimeSystem::kGpst, {2005, 4, 2, 0, 0, 0})), 13);
  EXPECT_EQ(LeapSecondsAtGpst(GnssTime::FromCalendar(TimeSystem::kGpst, {2016, 12, 31, 23, 59, 59})), 17);
  EXPECT_EQ(LeapSecondsAtGpst(GnssTime::FromCalendar(TimeSystem::kGpst, {2017, 1, 1, 0, 0, 18})), 18);
  EXPECT_EQ(LeapSecondsAtGpst(GnssTime::FromCalendar(TimeSystem::kGpst, {2026, 12, 12, 0, 0, 0})), 18);
}

TEST(GnssTime, UtcAndGlonassOffsets) {
  // 2020-06-25 00:00:00 UTC = 00:00:18 GPST; GLONASS = UTC + 3 h.
  const GnssTime utc = GnssTime::FromCalendar(TimeSystem::kUtc, {2020, 6, 25, 0, 0, 0.0});
  const GnssTime gps = GnssTime::FromCalendar(TimeSystem::kGpst, {2020, 6, 25, 0, 0, 18.0});
  EXPECT_EQ(utc, gps);
  const GnssTime glo = GnssTime::FromCalendar(TimeSystem::kGlonass, {2020, 6, 25, 3, 0, 0.0});
  EXPECT_EQ(glo, gps);
  EXPECT_EQ(gps.ToCalendar(TimeSystem::kGlonass).hour, 3);
}

TEST(GnssTime, BeidouAndGalileoWeeks) {
  // BDT week 0 starts 2006-01-01 00:00:00 UTC = GPST week 1356, tow 14.
  const GnssTime b0 = GnssTime::FromWeekTow(TimeSystem::kBdt, 0, 0.0);
  EXPECT_EQ(b0.ToWeekTow().week, 1356);
  EXPECT_DOUBLE_EQ(b0.ToWeekTow().tow_s, 14.0);
  EXPECT_EQ(b0, GnssTime::FromCalendar(TimeSystem::kUtc, {2006, 1, 1, 0, 0, 0.0}));
  const GnssTime t = GnssTime::FromCalendar(TimeSystem::kGpst, {2020, 6, 25, 0, 0, 0.0});
  EXPECT_EQ(t.ToWeekTow(TimeSystem::kBdt).week, 2111 - 1356);
  EXPECT_DOUBLE_EQ(t.ToWeekTow(TimeSystem::kBdt).tow_s, 345600.0 - 14.0);
  EXPECT_EQ(t.ToWeekTow(TimeSystem::kGst).week, 2111 - 1024);
  EXPECT_DOUBLE_EQ(t.ToWeekTow(TimeSystem::kGst).tow_s, 345600.0);
}

TEST(GnssTime, DifferencesAreExact) {
  const GnssTime a = GnssTime::FromWeekTow(TimeSystem::kGpst, 2111, 604799.5);
  const GnssTime b = a + 1.0;
  EXPECT_DOUBLE_EQ(b - a, 1.0);
  EXPECT_EQ(b.ToWeekTow().week, 2112);
  EXPECT_DOUBLE_EQ(b.ToWeekTow().tow_s, 0.5);
}

TEST(GnssTime, NearestWeekTowHandlesRollover) {
  const GnssTime ref = GnssTime::FromWeekTow(TimeSystem::kGpst, 2111, 604000.0);
  EXPECT_EQ(NearestWeekTow(TimeSystem::kGpst, 100.0, ref).ToWeekTow().week, 2112);
  const GnssTime ref2 = GnssTime::FromWeekTow(TimeSystem::kGpst, 2111, 100.0);
  EXPECT_EQ(NearestWeekTow(TimeSystem::kGpst, 604000.0, ref2).ToWeekTow().week, 2110);
}

}  // namespace
}  // namespace skygvins::gnss
