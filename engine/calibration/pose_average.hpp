/**
 * @file pose_average.hpp
 * @brief The samples of the look-up-table calibration (METHODS.md, "Thermal
 *        calibration", step 2): every hold of the pose log (poses.csv) averaged
 *        over its window minus a guard (engine/calibration/static_detection.hpp:
 *        whole blocks, the whole hold).
 */
#pragma once

#include <vector>

#include "engine/calibration/pose_log.hpp"
#include "engine/calibration/static_detection.hpp"

namespace strapgrav {

/// One hold of the pose log with its measured average.
struct PoseAverage {
  LabHold hold;       ///< the pose log row (times, attitude, set, temperature group)
  StaticAverage avg;  ///< the measured average over the hold window
};

/**
 * @brief Averages every hold of the pose log (except "settle") over
 *        [t_start + guard, t_end − guard] from a finished detector.
 * @throws InputError when a hold has no data (the IMU file does not cover it)
 */
[[nodiscard]] std::vector<PoseAverage> average_holds(const StaticIntervalDetector& det,
                                                     const std::vector<LabHold>& holds, double guard_s);

}  // namespace strapgrav
