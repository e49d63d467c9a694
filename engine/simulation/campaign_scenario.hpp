/**
 * @file campaign_scenario.hpp
 * @brief A simulated survey campaign: several flights of one survey over one
 *        gravity field (issue 14, item 4). The survey is an ordinary scenario
 *        (scenario.hpp) shared by every flight: airport, aircraft, pattern,
 *        gravity field, IMU, GNSS. Each flight adds only what differs
 *        between flights: its day, the part of the pattern it flies (lines,
 *        tie lines), its seed (sensor noise, GNSS, turbulence and its turn-on
 *        biases) and its sensor temperature profile (the ambient of its
 *        day). So the field, the lines and the instrument cannot differ
 *        between flights: what the crossovers see is what the flights did.
 *
 * Expanded, flight i is an ordinary Scenario (flight_scenario()): what
 * `strapgrav simulate-campaign` writes as DIR/FLIGHT/scenario.json, and what
 * `strapgrav simulate --scenario DIR/FLIGHT/scenario.json` flies again bit
 * for bit. `strapgrav simulate-campaign --example` prints a complete
 * commented campaign (campaign_scenario_example_text()); every key and its
 * unit is documented there.
 */
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/sensors/temperature_profile.hpp"
#include "engine/sensors/turn_on_bias.hpp"
#include "engine/simulation/scenario.hpp"

namespace strapgrav {

/// One flight of the campaign: what differs from the survey.
struct CampaignFlight {
  std::string name;             ///< directory name of the flight (unique; letters, digits, '-', '_', '.')
  int day = 0;                  ///< days after the survey's start_gps_s
  double start_offset_s = 0.0;  ///< start within its day, s after the survey's start time of day
  unsigned seed = 1;            ///< the flight's master seed (noise, GNSS, turbulence, turn-on biases)
  bool fly_lines = true;        ///< fly lines first_line … last_line
  int first_line = 1;           ///< first line flown
  int last_line = 0;            ///< last line flown (0 = the pattern's last)
  bool fly_ties = false;        ///< fly the pattern's tie lines after the lines
  TemperatureProfileSpec temperature;  ///< sensor temperature (the survey's, with this flight's keys over it)
};

/// A complete campaign.
struct CampaignScenario {
  std::string name = "campaign";    ///< free text
  Scenario survey;                  ///< shared by every flight (pattern subset, seed and temperature: per flight)
  TurnOnBiasSpread turn_on;         ///< scatter of the IMU's turn-on biases between flights
  std::vector<CampaignFlight> flights;  ///< in the order given (at least one)
};

/// Parses a campaign (strict); InputError names the field ("campaign.flights[2].day").
[[nodiscard]] CampaignScenario campaign_scenario_from_json(const nlohmann::json& j);

/// Reads a campaign file (comments allowed); errors name the file.
[[nodiscard]] CampaignScenario read_campaign_scenario_file(const std::string& path);

/// The complete campaign as JSON (round-trips through campaign_scenario_from_json).
[[nodiscard]] nlohmann::json to_json(const CampaignScenario& c);

/**
 * @brief Flight `index` as an ordinary scenario: the survey with the
 *        flight's name, start time, pattern subset, seed, temperature and
 *        turn-on biases (drawn from its seed). It is the fixed point of the
 *        scenario's JSON (parsing to_json() of it gives it again), so that
 *        its scenario.json reproduces it exactly.
 * @throws std::out_of_range for an index beyond the flights
 */
[[nodiscard]] Scenario flight_scenario(const CampaignScenario& c, std::size_t index);

/// A complete, commented example campaign (JSON with // comments).
[[nodiscard]] const std::string& campaign_scenario_example_text();

}  // namespace strapgrav
