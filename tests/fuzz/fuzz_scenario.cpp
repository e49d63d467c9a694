/**
 * @file fuzz_scenario.cpp
 * @brief libFuzzer target: the simulators' scenarios, `simulate`,
 *        `simulate-campaign` and `simulate-lab` input: flight scenarios
 *        (engine/simulation/scenario.hpp), campaign scenarios
 *        (campaign_scenario.hpp) and lab scenarios (lab_scenario.hpp).
 *
 * The text is read by all three readers (each refuses the others' keys
 * quickly); each accepted document must round-trip (fuzz_documents.hpp),
 * and each flight of an accepted campaign must be a scenario that reads
 * back as itself, as campaign_scenario.hpp promises.
 */
#include <cstddef>
#include <cstdint>

#include "engine/simulation/campaign_scenario.hpp"
#include "engine/simulation/lab_scenario.hpp"
#include "engine/simulation/scenario.hpp"
#include "fuzz_documents.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace strapgrav;
  using namespace strapgrav::fuzz;
  const std::string text = fuzz_bytes(data, size);
  (void)check_document<Scenario>(text, "scenario", [](const nlohmann::json& j) { return scenario_from_json(j); });
  (void)check_document<LabScenario>(text, "lab", [](const nlohmann::json& j) { return lab_scenario_from_json(j); });
  CampaignScenario campaign;
  const bool accepted = check_document<CampaignScenario>(text, "campaign", [&](const nlohmann::json& j) {
    return campaign = campaign_scenario_from_json(j);
  });
  if (!accepted) return 0;
  // Each flight as the scenario.json simulate-campaign writes (a few: each costs a turn-on draw).
  for (std::size_t i = 0; i < campaign.flights.size() && i < 4; ++i) {
    Scenario flight;
    const bool made = fuzz_expect("flight_scenario", [&] { flight = flight_scenario(campaign, i); });
    fuzz_require(made, "flight_scenario of an accepted campaign fails");
    const nlohmann::json written = to_json(flight);
    Scenario again;
    const bool reread = fuzz_expect("scenario", [&] { again = scenario_from_json(parse_json_text(written.dump(), "flight")); });
    fuzz_require(reread, "a campaign flight's scenario.json is refused: " + written.dump());
    fuzz_require(json_near(to_json(again), written), "a campaign flight's scenario.json does not read back as itself");
  }
  return 0;
}
