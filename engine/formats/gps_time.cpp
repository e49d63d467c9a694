// GPS time from calendar dates and GPS weeks (see gps_time.hpp).
#include "engine/formats/gps_time.hpp"

#include <cmath>
#include <string>

#include "engine/core/error.hpp"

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

CivilDate civil_from_days(long z) {
  z += 719468;
  const long era = (z >= 0 ? z : z - 146096) / 146097;
  const auto doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  const unsigned d = doy - (153 * mp + 2) / 5 + 1;
  const unsigned m = mp < 10 ? mp + 3 : mp - 9;
  return {static_cast<long>(yoe) + era * 400 + (m <= 2 ? 1 : 0), m, d};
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

UtcDate gps_to_utc_date(double gps_s) {
  if (!std::isfinite(gps_s) || gps_s < 0.0)
    throw InputError("GPS time " + std::to_string(gps_s) + " s: not a time after 1980-01-06");
  const double utc_s = gps_s - gps_minus_utc_s(gps_s);
  const long days = static_cast<long>(std::floor(utc_s / 86400.0)) + kGpsEpochDays;
  const CivilDate c = civil_from_days(days);
  UtcDate d;
  d.year = static_cast<int>(c.year);
  d.month = static_cast<int>(c.month);
  d.day = static_cast<int>(c.day);
  d.day_of_year = static_cast<int>(days - days_from_civil(c.year, 1, 1)) + 1;
  return d;
}

}  // namespace strapgrav
