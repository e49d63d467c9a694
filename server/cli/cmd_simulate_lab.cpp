// `strapgrav simulate-lab`: a laboratory calibration session on a 2-axis
// table in an oven; writes imu.csv (with temp_c), poses.csv and lab.json.
#include <chrono>
#include <iostream>

#include "engine/simulation/lab_scenario.hpp"
#include "engine/simulation/lab_session_directory.hpp"
#include "engine/simulation/lab_simulation.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/progress_bar.hpp"

namespace strapgrav::cli {

void add_simulate_lab(CLI::App& app, Registry& reg) {
  struct Opts {
    std::string scenario, out;
    bool example = false, quiet = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = app.add_subcommand(
      "simulate-lab", "Simulate a lab calibration session (2-axis table, oven): imu.csv poses.csv lab.json");
  c->add_option("--scenario", o->scenario, "lab scenario JSON (see --example)");
  c->add_option("--out", o->out, "output directory");
  c->add_flag("--example", o->example, "print a complete, commented example lab scenario and exit");
  c->add_flag("--quiet", o->quiet, "no progress bar or summary");
  reg.push_back({c, [o]() {
    if (o->example) {
      std::cout << lab_scenario_example_text();
      return 0;
    }
    if (o->scenario.empty()) throw InputError("simulate-lab: --scenario is required (or --example)");
    if (o->out.empty()) throw InputError("simulate-lab: --out is required");
    const LabScenario s = read_lab_scenario_file(o->scenario);
    const auto t0 = std::chrono::steady_clock::now();
    const LabSimulation sim(s);
    ProgressBar bar("simulate-lab", o->quiet);
    simulate_lab_to_directory(sim, o->out, [&](double f) { bar.update(f); });
    bar.done();
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!o->quiet) {
      std::size_t poses = 0;
      for (const LabHold& h : sim.holds()) poses += h.pose.set == "settle" ? 0 : 1;
      std::cout << "simulated " << sim.duration_s() / 3600.0 << " h of lab session at " << s.rate_hz << " Hz ("
                << sim.sample_count() << " samples, " << poses << " pose holds at " << s.oven.temperatures_c.size()
                << " temperatures) in " << el << " s -> " << o->out << "\n";
    }
    return 0;
  }});
}

}  // namespace strapgrav::cli
