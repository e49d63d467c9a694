/**
 * @file gps_time.hpp
 * @brief GPS time from calendar dates and GPS weeks: the time base of every
 *        series (DESIGN.md: GPS seconds, continuous across midnight and week
 *        rollover, counted from the GPS epoch 1980-01-06 00:00:00 UTC).
 */
#pragma once

namespace strapgrav {

/// Seconds in a GPS week.
inline constexpr double kGpsWeek_s = 604800.0;

/// A UTC calendar date.
struct UtcDate {
  int year = 0;         ///< e.g. 2013
  int month = 0;        ///< 1 … 12
  int day = 0;          ///< 1 … 31
  int day_of_year = 0;  ///< 1 … 366
};

/// Days from 1970-01-01 to the civil date (proleptic Gregorian; H. Hinnant,
/// "chrono-Compatible Low-Level Date Algorithms", days_from_civil).
[[nodiscard]] long days_from_civil(long year, unsigned month, unsigned day);

/// The civil date {year, month, day} of days since 1970-01-01 (civil_from_days).
struct CivilDate {
  long year;       ///< year
  unsigned month;  ///< 1 … 12
  unsigned day;    ///< 1 … 31
};
/// @copydoc CivilDate
[[nodiscard]] CivilDate civil_from_days(long days);

/// GPS seconds of a calendar date and time given in GPS time.
[[nodiscard]] double gps_seconds_of_calendar(long year, unsigned month, unsigned day, unsigned hour,
                                             unsigned minute, double second);

/// GPS seconds of a GPS week and seconds of week.
[[nodiscard]] double gps_seconds_of_week(long week, double seconds_of_week);

/// GPS − UTC (leap seconds) at GPS seconds `gps_s` (0 before 1981-07-01; IERS Bulletin C up to 2017-01-01, 18 s).
[[nodiscard]] double gps_minus_utc_s(double gps_s);

/// UTC date of a GPS time (s since 1980-01-06 00:00:00 UTC, continuous).
/// @throws InputError for a non-finite or negative time
[[nodiscard]] UtcDate gps_to_utc_date(double gps_s);

}  // namespace strapgrav
