// `strapgrav study bias-changes`: the error-propagation study of in-flight
// accelerometer bias changes (engine/bias_change_study.hpp): table, plot and
// JSON of how much of each change the processing puts into the gravity
// product and into the bias estimate.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "engine/analysis/bias_change_study.hpp"
#include "engine/formats/json_reader.hpp"
#include "engine/processing/processing_config.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/progress_bar.hpp"

namespace strapgrav::cli {

namespace {

/// Options of `study bias-changes`.
struct BiasChangeCliOptions {
  std::string scenario, out, config, axis = "z", lines, kinds = "step,ramp";
  double amplitude_mgal = BiasChangeStudyConfig::kDefaultAmplitude_mgal;
  bool quiet = false;
};

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream list(text);
  std::string item;
  while (std::getline(list, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

Eigen::Vector3d parse_axis(const std::string& a) {
  if (a == "x") return Eigen::Vector3d::UnitX();
  if (a == "y") return Eigen::Vector3d::UnitY();
  if (a == "z") return Eigen::Vector3d::UnitZ();
  throw InputError("study bias-changes: --axis '" + a + "': expected x, y or z (body FRD)");
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw InputError(path + ": write failed");
}

int run(const BiasChangeCliOptions& o) {
  BiasChangeStudyConfig cfg;
  cfg.amplitude_mgal = o.amplitude_mgal;
  cfg.axis_b = parse_axis(o.axis);
  cfg.lines = split(o.lines);
  cfg.kinds.clear();
  for (const std::string& k : split(o.kinds)) {
    try {
      cfg.kinds.push_back(parse_bias_change_kind(k));
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("study bias-changes: --kinds: ") + e.what());
    }
  }
  try {
    cfg.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  const Scenario scenario = read_scenario_file(o.scenario);
  ProcessingConfig processing;
  if (!o.config.empty()) processing = read_processing_config(o.config);
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) throw InputError(o.out + ": cannot create directory: " + ec.message());

  ProgressBar bar("study", o.quiet);
  const BiasChangeStudyResult r = run_bias_change_study(
      scenario, cfg, o.config.empty() ? nullptr : &processing, [&](double f) { bar.update(f); });
  bar.done();
  const std::string md = bias_change_markdown(r);
  write_file(o.out + "/bias_changes.json", to_json(r).dump(1) + "\n");
  write_file(o.out + "/bias_changes.md", md);
  write_file(o.out + "/bias_changes.svg", bias_change_svg(r));
  if (!o.quiet)
    std::cout << md << "\nwrote " << o.out << "/{bias_changes.json,bias_changes.md,bias_changes.svg}\n";
  return 0;
}

}  // namespace

void add_study(CLI::App& app, Registry& reg) {
  CLI::App* study = app.add_subcommand("study", "Error-propagation studies on simulated flights");
  study->require_subcommand(1);
  auto o = std::make_shared<BiasChangeCliOptions>();
  CLI::App* c = study->add_subcommand(
      "bias-changes",
      "Inject accelerometer bias steps and ramps on the lines of a simulated flight, process, and "
      "report how much of each ends up in the gravity product and in the bias estimate");
  c->add_option("--scenario", o->scenario, "simulation scenario JSON (strapgrav simulate --example)")
      ->required();
  c->add_option("--out", o->out, "output directory (bias_changes.json, .md, .svg)")->required();
  c->add_option("--config", o->config,
                "processing config JSON (default: the simulation's matching config)");
  c->add_option("--amplitude-mgal", o->amplitude_mgal, "size of the change (step height, ramp end), mGal")
      ->capture_default_str();
  add_former_name(c, "--amplitude", o->amplitude_mgal);
  c->add_option("--axis", o->axis, "accelerometer changed: x, y or z (body FRD)")
      ->capture_default_str();
  c->add_option("--lines", o->lines, "comma-separated line ids (default: every flown line)");
  c->add_option("--kinds", o->kinds, "comma-separated kinds: step, ramp")->capture_default_str();
  c->add_flag("--quiet", o->quiet, "no progress bar and no table on stdout");
  reg.push_back({c, [o]() { return run(*o); }});
}

}  // namespace strapgrav::cli
