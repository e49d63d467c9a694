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

/// Days from 1970-01-01 to the civil date (proleptic Gregorian; H. Hinnant's days_from_civil).
[[nodiscard]] long days_from_civil(long year, unsigned month, unsigned day);

/// GPS seconds of a calendar date and time given in GPS time.
[[nodiscard]] double gps_seconds_of_calendar(long year, unsigned month, unsigned day, unsigned hour,
                                             unsigned minute, double second);

/// GPS seconds of a GPS week and seconds of week.
[[nodiscard]] double gps_seconds_of_week(long week, double seconds_of_week);

/// GPS − UTC (leap seconds) at GPS seconds `gps_s` (0 before 1981-07-01; IERS Bulletin C up to 2017-01-01, 18 s).
[[nodiscard]] double gps_minus_utc_s(double gps_s);

}  // namespace strapgrav
