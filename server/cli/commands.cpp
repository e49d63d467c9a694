#include "server/cli/commands.hpp"

namespace strapgrav::cli {

namespace {
Registry& registry() {
  static Registry r;
  return r;
}
}  // namespace

void register_commands(CLI::App& app) {
  Registry& reg = registry();
  // Subcommands register here, one line each.
  add_serve(app, reg);
  add_worker(app, reg);
  add_token(app, reg);
  add_simulate(app, reg);
  add_simulate_campaign(app, reg);
  add_navcheck(app, reg);
  add_simulate_lab(app, reg);
  add_calibrate(app, reg);
  add_correct(app, reg);
  add_observability(app, reg);
  add_study(app, reg);
  add_process(app, reg);
  add_evaluate(app, reg);
  add_demo(app, reg);
  add_campaign(app, reg);
  add_crossovers(app, reg);
  add_convert(app, reg);
  add_export(app, reg);
  add_rtm(app, reg);
}

int run_selected(CLI::App& /*app*/) {
  for (const Command& c : registry())
    if (c.app->parsed()) return c.run();
  return 2;
}

}  // namespace strapgrav::cli
