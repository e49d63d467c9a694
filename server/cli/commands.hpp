/**
 * @file commands.hpp
 * @brief Registry of the strapgrav subcommands. Each subcommand lives in its
 *        own cmd_*.cpp and adds itself through an add_* function.
 */
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <vector>

namespace strapgrav::cli {

/// What a subcommand runs after parsing; returns the exit code.
using Runner = std::function<int()>;

/// A registered subcommand.
struct Command {
  CLI::App* app;  ///< the CLI11 subcommand
  Runner run;     ///< its action
};

/// The registry the add_* functions append to.
using Registry = std::vector<Command>;

/// Registers every subcommand on `app`.
void register_commands(CLI::App& app);

/// Runs the subcommand that was parsed.
int run_selected(CLI::App& app);

/**
 * @brief Accepts an option's former name (from before every flag carried its
 *        unit, e.g. `--lat` for `--lat-deg`), bound to the same value and
 *        hidden from --help, so that scripts written for it keep working.
 * @return the option, for `expected(n)` and checks
 */
template <class T>
CLI::Option* add_former_name(CLI::App* c, const std::string& former, T& value) {
  return c->add_option(former, value, "former name")->group("");
}

/// `serve`, `worker`, `token create` (server/cli/cmd_serve.cpp, cmd_worker.cpp, cmd_token.cpp).
void add_serve(CLI::App& app, Registry& reg);
void add_worker(CLI::App& app, Registry& reg);
void add_token(CLI::App& app, Registry& reg);

void add_simulate(CLI::App& app, Registry& reg);
/// `simulate-campaign` (server/cli/cmd_simulate_campaign.cpp): several flights of one survey.
void add_simulate_campaign(CLI::App& app, Registry& reg);
void add_navcheck(CLI::App& app, Registry& reg);
/// `simulate-lab`, `calibrate`, `correct` (server/cli/cmd_simulate_lab.cpp, cmd_calibrate.cpp, cmd_correct.cpp).
void add_simulate_lab(CLI::App& app, Registry& reg);
void add_calibrate(CLI::App& app, Registry& reg);
void add_correct(CLI::App& app, Registry& reg);
/// `observability` (server/cli/cmd_observability.cpp).
void add_observability(CLI::App& app, Registry& reg);
/// `study bias-changes` (server/cli/cmd_study.cpp).
void add_study(CLI::App& app, Registry& reg);
void add_process(CLI::App& app, Registry& reg);
void add_evaluate(CLI::App& app, Registry& reg);
void add_demo(CLI::App& app, Registry& reg);
/// `campaign` (server/cli/cmd_campaign.cpp): the campaign closure table.
void add_campaign(CLI::App& app, Registry& reg);
/// `crossovers` (server/cli/cmd_crossovers.cpp): crossovers and adjustment of a campaign.
void add_crossovers(CLI::App& app, Registry& reg);
/// `convert` (server/cli/cmd_convert.cpp): IMU files between csv, sgb and imr.
void add_convert(CLI::App& app, Registry& reg);
/// `export` (server/cli/cmd_export.cpp): a product as csv, Geosoft XYZ or GeoJSON.
void add_export(CLI::App& app, Registry& reg);
/// `rtm` (server/cli/cmd_rtm.cpp): the RTM effect of a DEM at points.
void add_rtm(CLI::App& app, Registry& reg);


}  // namespace strapgrav::cli
