// `strapgrav simulate-campaign`: several flights of one survey over one
// gravity field (engine/simulation/campaign_scenario.hpp), each written as
// `simulate` writes a flight, and campaign.json.
#include <chrono>
#include <iostream>

#include "engine/simulation/campaign_simulation.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/progress_bar.hpp"

namespace strapgrav::cli {

void add_simulate_campaign(CLI::App& app, Registry& reg) {
  struct Opts {
    std::string scenario, out;
    bool example = false, quiet = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = app.add_subcommand(
      "simulate-campaign", "Simulate a campaign of flights over one field: DIR/FLIGHT/{imu,gnss,truth}.csv, campaign.json");
  c->add_option("--scenario", o->scenario, "campaign scenario JSON (see --example)");
  c->add_option("--out", o->out, "output directory (one subdirectory per flight)");
  c->add_flag("--example", o->example, "print a complete, commented example campaign and exit");
  c->add_flag("--quiet", o->quiet, "no progress bar");
  reg.push_back({c, [o]() {
    if (o->example) {
      std::cout << campaign_scenario_example_text();
      return 0;
    }
    if (o->scenario.empty()) throw InputError("simulate-campaign: --scenario is required (or --example)");
    if (o->out.empty()) throw InputError("simulate-campaign: --out is required");
    const auto t0 = std::chrono::steady_clock::now();
    // Every flight is flown (paths, schedule) before anything is written.
    CampaignScenario campaign = read_campaign_scenario_file(o->scenario);
    const CampaignSimulation sim = [&] {
      try {
        return CampaignSimulation(std::move(campaign));
      } catch (const InputError& e) {
        throw InputError(o->scenario + ": " + e.what());  // a flight that cannot be flown, or the schedule
      }
    }();
    ProgressBar bar("simulate-campaign", o->quiet);
    sim.write(o->out, [&](double f) { bar.update(f); });
    bar.done();
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!o->quiet) {
      for (std::size_t i = 0; i < sim.size(); ++i)
        std::cout << sim.name(i) << ": " << sim.flight(i).path().duration_s / 3600.0 << " h, "
                  << sim.flight(i).path().lines.size() << " lines\n";
      std::cout << "simulated " << sim.size() << " flights, " << sim.imu_count() << " IMU samples in " << el
                << " s -> " << o->out << "\n";
    }
    return 0;
  }});
}

}  // namespace strapgrav::cli
