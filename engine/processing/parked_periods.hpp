/**
 * @file parked_periods.hpp
 * @brief The parked periods of a flight, from the GNSS speed: where the
 *        filter takes zero-velocity updates and the pre-flight reference,
 *        where the alignment levels and gyrocompasses, what the product cuts
 *        out and where the errors of closure are measured.
 */
#pragma once

#include <vector>

#include "engine/core/time_interval.hpp"
#include "engine/core/types.hpp"

namespace strapgrav {

/**
 * @brief Detects parked periods from the GNSS speed (below max_speed_mps for
 *        at least min_duration_s).
 */
[[nodiscard]] std::vector<TimeInterval> detect_static_periods(const std::vector<GnssFix>& gnss,
                                                              double max_speed_mps,
                                                              double min_duration_s);

/**
 * @brief The parked periods of a flight: detect_static_periods() on the
 *        track, shortened at both ends by kTrackVelocityHalfSpan_s when a fix
 *        has no velocity of its own (flight_data.hpp).
 * @param gnss  the fixes as recorded
 * @param track the fixes with_track_velocity() (the GNSS velocity, or the
 *              velocity from the positions where the file has none)
 */
[[nodiscard]] std::vector<TimeInterval> find_parked_periods(const std::vector<GnssFix>& gnss,
                                                            const std::vector<GnssFix>& track,
                                                            double max_speed_mps, double min_duration_s);

}  // namespace strapgrav
