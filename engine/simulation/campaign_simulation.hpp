/**
 * @file campaign_simulation.hpp
 * @brief A campaign scenario (campaign_scenario.hpp) flown: one Simulation
 *        per flight, their schedule checked (no two flights in the air at
 *        once), and the directory `strapgrav simulate-campaign` writes:
 *        DIR/FLIGHT/{imu.csv, gnss.csv, truth.csv, scenario.json,
 *        config.json} (simulate_to_directory) and DIR/campaign.json.
 *
 * campaign.json is the complete campaign scenario (to_json) with what was
 * flown under "flown" (ignored when the file is read back, so that
 * `simulate-campaign --scenario DIR/campaign.json` flies it again):
 * ```
 * "flown": [{"name", "directory", "day", "date" (UTC, YYYY-MM-DD),
 *            "start_gps_s", "end_gps_s", "duration_h", "seed",
 *            "lines": ["L1", …, "T1", …],
 *            "sensor_temp_c": [min, max] (over the flight),
 *            "accel_bias_ug": [x, y, z], "gyro_bias_deg_per_h": [x, y, z] (its turn-on biases)}…]
 * ```
 */
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/simulation/campaign_scenario.hpp"
#include "engine/simulation/simulator.hpp"

namespace strapgrav {

/**
 * @brief Every flight of a campaign with its path flown (the sensors run
 *        only when written or asked for).
 */
class CampaignSimulation {
 public:
  /**
   * @brief Flies every flight's path. Nothing is written: bad input (a
   *        pattern that cannot be flown, two flights that overlap in time)
   *        is an InputError before any file exists.
   * @throws InputError naming the flight
   */
  explicit CampaignSimulation(CampaignScenario c);

  /// The campaign as given.
  [[nodiscard]] const CampaignScenario& campaign() const { return c_; }
  /// Number of flights.
  [[nodiscard]] std::size_t size() const { return flights_.size(); }
  /// Flight i (the order of the scenario).
  [[nodiscard]] const Simulation& flight(std::size_t i) const { return *flights_.at(i); }
  /// The name (directory) of flight i.
  [[nodiscard]] const std::string& name(std::size_t i) const { return c_.flights.at(i).name; }
  /// IMU samples of all flights (for progress).
  [[nodiscard]] long imu_count() const;

  /// campaign.json: the campaign scenario and "flown".
  [[nodiscard]] nlohmann::json campaign_json() const;

  /**
   * @brief Writes every flight's directory under `dir` (created) and
   *        campaign.json (last, whole or not at all).
   * @param progress fraction of all IMU samples written (may be empty)
   */
  void write(const std::string& dir, const std::function<void(double)>& progress = {}) const;

 private:
  CampaignScenario c_;
  std::vector<std::unique_ptr<Simulation>> flights_;
};

}  // namespace strapgrav
