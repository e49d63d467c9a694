// `strapgrav simulate`: writes imu.csv gnss.csv truth.csv scenario.json config.json lines_plan.csv.
#include <chrono>
#include <iostream>

#include "engine/simulation/simulator.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/progress_bar.hpp"

namespace strapgrav::cli {

void add_simulate(CLI::App& app, Registry& reg) {
  struct Opts {
    std::string scenario, out;
    bool example = false, ideal = false, quiet = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = app.add_subcommand(
      "simulate",
      "Simulate a survey flight: imu.csv gnss.csv truth.csv scenario.json, config.json (the matching processing "
      "config) and lines_plan.csv (the line plan of the scenario's whole pattern, "
      "name,lat1_deg,lon1_deg,lat2_deg,lon2_deg, named L101... across and T1... along the pattern as automatic "
      "detection names them; process uses it with \"lines\": {\"plan\": \"lines_plan.csv\"} in its config)");
  c->add_option("--scenario", o->scenario, "scenario JSON (see --example)");
  c->add_option("--out", o->out, "output directory");
  c->add_flag("--example", o->example, "print a complete, commented example scenario and exit");
  c->add_flag("--ideal", o->ideal, "error-free IMU and GNSS (validation against the truth)");
  c->add_flag("--quiet", o->quiet, "no progress bar");
  reg.push_back({c, [o]() {
    if (o->example) {
      std::cout << scenario_example_text();
      return 0;
    }
    if (o->scenario.empty()) throw InputError("simulate: --scenario is required (or --example)");
    if (o->out.empty()) throw InputError("simulate: --out is required");
    Scenario s = read_scenario_file(o->scenario);
    if (o->ideal) s = make_ideal(s);
    const auto t0 = std::chrono::steady_clock::now();
    const Simulation sim(s);
    ProgressBar bar("simulate", o->quiet);
    simulate_to_directory(sim, o->out, [&](double f) { bar.update(f); });
    bar.done();
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!o->quiet)
      std::cout << "simulated " << sim.path().duration_s / 3600.0 << " h, " << sim.imu_count()
                << " IMU samples, " << sim.path().lines.size() << " lines in " << el << " s -> "
                << o->out << "\n";
    return 0;
  }});
}

}  // namespace strapgrav::cli
