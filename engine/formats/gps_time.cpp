// GPS time from calendar dates and GPS weeks (see gps_time.hpp).
#include "engine/formats/gps_time.hpp"

namespace strapgrav {

namespace {

/// Days from 1970-01-01 to the GPS epoch 1980-01-06.
constexpr long kGpsEpochDays = 3657;

/// The leap-second steps: (year, month) of the first day with GPS − UTC = n.
struct LeapStep {
  long year;
  unsigned month;
  double gps_minus_utc_s;
};
constexpr LeapStep kLeapSteps[] = {{1981, 7, 1},  {1982, 7, 2},  {1983, 7, 3},  {1985, 7, 4},  {1988, 1, 5},
                                   {1990, 1, 6},  {1991, 1, 7},  {1992, 7, 8},  {1993, 7, 9},  {1994, 7, 10},
                                   {1996, 1, 11}, {1997, 7, 12}, {1999, 1, 13}, {2006, 1, 14}, {2009, 1, 15},
                                   {2012, 7, 16}, {2015, 7, 17}, {2017, 1, 18}};

}  // namespace

long days_from_civil(long y, unsigned m, unsigned d) {
  y -= m <= 2 ? 1 : 0;
  const long era = (y >= 0 ? y : y - 399) / 400;
  const auto yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m > 2 ? m - 3 : m + 9) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<long>(doe) - 719468;
}

double gps_seconds_of_calendar(long year, unsigned month, unsigned day, unsigned hour, unsigned minute,
                               double second) {
  const long days = days_from_civil(year, month, day) - kGpsEpochDays;
  return static_cast<double>(days) * 86400.0 + hour * 3600.0 + minute * 60.0 + second;
}

double gps_seconds_of_week(long week, double seconds_of_week) {
  return static_cast<double>(week) * kGpsWeek_s + seconds_of_week;
}

double gps_minus_utc_s(double gps_s) {
  double n = 0.0;
  for (const LeapStep& s : kLeapSteps)
    // The step applies from 00:00 UTC of its day, i.e. from that GPS time plus the new offset.
    if (gps_s >= gps_seconds_of_calendar(s.year, s.month, 1, 0, 0, 0.0) + s.gps_minus_utc_s) n = s.gps_minus_utc_s;
  return n;
}

}  // namespace strapgrav
