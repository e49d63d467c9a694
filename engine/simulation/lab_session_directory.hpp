/**
 * @file lab_session_directory.hpp
 * @brief Writes a simulated laboratory session as the files a lab run
 *        leaves: imu.csv (with temp_c), poses.csv (engine/calibration/pose_log.hpp)
 *        and lab.json (the complete scenario and a summary).
 */
#pragma once

#include <functional>
#include <string>

#include "engine/simulation/lab_simulation.hpp"

namespace strapgrav {

/// Writes imu.csv (with temp_c), poses.csv and lab.json into `dir` (created).
void simulate_lab_to_directory(const LabSimulation& sim, const std::string& dir,
                               const std::function<void(double)>& progress = {});

}  // namespace strapgrav
