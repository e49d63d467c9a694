/**
 * @file units.hpp
 * @brief Named unit conversions (to SI). Code works in SI (m, s, rad, m/s²);
 *        these constants turn the units of files, configs and reports into
 *        SI and back, so no file defines its own `M_PI / 180`.
 */
#pragma once

#include <cmath>

namespace strapgrav {

/// Standard gravity g₀ (CGPM 1901), m/s²: the "g" of µg and of sensor specs.
inline constexpr double kG0_mps2 = 9.80665;
/// One microgravity (µg = 1e-6 g₀), m/s².
inline constexpr double kMicroG_mps2 = kG0_mps2 * 1e-6;
/// One milligal (1 mGal = 1e-5 m/s²), m/s².
inline constexpr double kMgal_mps2 = 1e-5;
/// One degree, rad.
inline constexpr double kDeg_rad = M_PI / 180.0;
/// One arc second, rad.
inline constexpr double kArcsec_rad = M_PI / 180.0 / 3600.0;
/// One degree per hour, rad/s.
inline constexpr double kDegPerHour_radps = M_PI / 180.0 / 3600.0;
/// One degree per root hour (angle random walk), rad/√s.
inline constexpr double kDegPerRootHour_radprts = M_PI / 180.0 / 60.0;
/// One degree per hour per root hour (rate random walk), rad/s/√s.
inline constexpr double kDegPerHourPerRootHour_radpsprts = M_PI / 180.0 / 3600.0 / 60.0;

}  // namespace strapgrav
