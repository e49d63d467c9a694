// strapgrav: the single executable. Subcommands are registered in
// server/cli/commands.cpp; this file only dispatches and maps errors to exit codes.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <string>

#include "server/cli/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"strapgrav: strapdown airborne gravimetry processing"};
  app.set_version_flag("--version", std::string("strapgrav ") + STRAPGRAV_VERSION);
  app.require_subcommand(1);
  // Every option shows its default in --help (inherited by the subcommands
  // registered below): the command line speaks one dialect.
  app.option_defaults()->always_capture_default();
  strapgrav::cli::register_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return strapgrav::cli::run_selected(app);
  } catch (const std::exception& e) {
    std::cerr << "strapgrav: " << e.what() << "\n";
    return 1;
  }
}
