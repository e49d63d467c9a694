// `strapgrav observability`: rank deficiency and unobservable subspace of the
// filter's error-state model on the system-analysis scenarios S1–S4
// (engine/observability.hpp), or the whole study with --table.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "engine/analysis/observability.hpp"
#include "engine/formats/json_reader.hpp"
#include "server/cli/commands.hpp"

namespace strapgrav::cli {

namespace {

using json = nlohmann::ordered_json;

/// Options of the subcommand.
struct ObservabilityCliOptions {
  std::string psi = "none", ba = "none", bg = "none", dg = "none";
  std::string scenario = "S1";
  std::string model = "full";
  std::string format = "json";
  std::string observe = "pos,vel";
  std::vector<double> lever_arm{0.0, 0.0, 0.0};
  bool table = false;
  double rate_hz = 1.0 / ScenarioSetup::kDefaultInterval_s;
  ScenarioSetup setup{};
  ObservabilityOptions options{};
};

json setup_json(const ScenarioSetup& s) {
  return {{"lat_deg", s.lat_deg},
          {"h_m", s.h_m},
          {"speed_mps", s.speed_mps},
          {"dt_s", s.dt_s},
          {"window_s", s.window_s},
          {"epochs", s.epochs()},
          {"attitude_amplitude_deg", s.attitude_amplitude_deg},
          {"attitude_periods_s",
           {s.attitude_periods_s(0), s.attitude_periods_s(1), s.attitude_periods_s(2)}},
          {"final_force_mps2", s.final_force_mps2}};
}

json scaling_json(const ObservabilityOptions& o) {
  const ObservabilityScaling& s = o.scaling;
  return {{"position_m", s.position_m},           {"velocity_mps", s.velocity_mps},
          {"attitude_rad", s.attitude_rad},       {"accel_bias_mps2", s.accel_bias_mps2},
          {"gyro_bias_radps", s.gyro_bias_radps}, {"gravity_mps2", s.gravity_mps2}};
}

json graph_json(const StructureGraphResult& g) {
  json contractions = json::array();
  for (const Contraction& c : g.contractions)
    contractions.push_back({{"states", c.states}, {"targets", c.targets}});
  return {{"output_connected", g.output_connected},
          {"unreachable", g.unreachable},
          {"contraction_free", g.contraction_free},
          {"contractions", contractions},
          {"matching", g.matching},
          {"deficiency_bound", g.deficiency_bound},
          {"proves_unobservable", g.proves_unobservable()},
          {"edges", g.edges},
          {"time_varying_edges", g.time_varying_edges}};
}

json selection_json(const StateSelection& s) {
  return {{"psi", axes_label(s.psi, "NED", "none")},
          {"ba", axes_label(s.ba, "xyz", "none")},
          {"bg", axes_label(s.bg, "xyz", "none")},
          {"dg", axes_label(s.dg, "NED", "none")}};
}

json result_json(const ObservabilityResult& r) {
  std::vector<double> sv(r.relative_singular_values.data(),
                         r.relative_singular_values.data() + r.relative_singular_values.size());
  return {{"states", r.states},
          {"state_names", r.state_names},
          {"rank", r.rank},
          {"rank_deficiency", r.rank_deficiency},
          {"exact_rank", r.exact_rank},
          {"exact_rank_deficiency", r.exact_rank_deficiency},
          {"unobservable", r.unobservable},
          {"exact_unobservable", r.exact_unobservable},
          {"relative_singular_values", sv},
          {"relative_threshold", r.relative_threshold},
          {"exact_relative_tolerance", r.exact_relative_tolerance}};
}

json table_json(const StudyTable& t) {
  json rows = json::array();
  for (const StudyRow& row : t.rows) {
    json cells = json::object();
    for (std::size_t si = 0; si < 4; ++si) {
      json models = json::object();
      for (std::size_t mi = 0; mi < 2; ++mi) {
        const StudyCell& c = row.cells[si][mi];
        models[std::string(model_name(kStudyModels[mi]))] = {
            {"rank_deficiency", c.algebraic.rank_deficiency},
            {"exact_rank_deficiency", c.algebraic.exact_rank_deficiency},
            {"unobservable", c.algebraic.unobservable},
            {"exact_unobservable", c.algebraic.exact_unobservable},
            {"graph_deficiency_bound", c.graph.deficiency_bound}};
      }
      cells[std::string(scenario_name(kAllObservabilityScenarios[si]))] = models;
    }
    json j = selection_json(row.states);
    j["states"] = row.cells[0][0].algebraic.states;
    j["cells"] = cells;
    rows.push_back(j);
  }
  return {{"setup", setup_json(t.setup)},
          {"scaling", scaling_json(t.options)},
          {"relative_threshold", t.options.relative_threshold},
          {"exact_relative_tolerance", ObservabilityOptions::exact_relative_tolerance()},
          {"cells", "simplified / full"},
          {"rows", rows}};
}

/// Applies --observe and --lever-arm-m to the options.
void apply_observations(ObservabilityCliOptions& o) {
  o.options.observe_position = o.options.observe_velocity = false;
  std::stringstream list(o.observe);
  std::string item;
  while (std::getline(list, item, ',')) {
    if (item == "pos")
      o.options.observe_position = true;
    else if (item == "vel")
      o.options.observe_velocity = true;
    else
      throw InputError("observability: --observe '" + o.observe +
                       "': expected a comma-separated list of pos, vel");
  }
  if (o.lever_arm.size() != 3)
    throw InputError("observability: --lever-arm-m takes three numbers x y z (m, body FRD)");
  o.options.lever_arm_b_m = Eigen::Vector3d(o.lever_arm[0], o.lever_arm[1], o.lever_arm[2]);
  if (!(o.rate_hz > 0.0)) throw InputError("observability: --rate-hz must be > 0");
  o.setup.dt_s = 1.0 / o.rate_hz;
}

int run(ObservabilityCliOptions& o) {
  apply_observations(o);
  o.setup.validate();
  o.options.validate();
  if (o.format != "json" && o.format != "md")
    throw InputError("observability: --format '" + o.format + "': expected json or md");
  if (o.table) {
    const StudyTable t = run_observability_study(o.setup, o.options);
    if (o.format == "md")
      std::cout << study_markdown(t);
    else
      std::cout << table_json(t).dump(1) << "\n";
    return 0;
  }
  if (o.format != "json") throw InputError("observability: --format md needs --table");
  StateSelection sel;
  sel.psi = parse_axes(o.psi, "NED");
  sel.ba = parse_axes(o.ba, "xyz");
  sel.bg = parse_axes(o.bg, "xyz");
  sel.dg = parse_axes(o.dg, "NED");
  const ObservabilityScenario scenario = parse_scenario(o.scenario);
  const ErrorModelKind kind = parse_model(o.model);
  const SystemSequence sys = system_sequence(scenario_trajectory(scenario, o.setup),
                                             study_model_config(sel, kind), o.options);
  const ObservabilityResult r = analyse_observability(sys, o.options);
  json j = {{"scenario", std::string(scenario_name(scenario))},
            {"scenario_description", std::string(scenario_description(scenario))},
            {"model", std::string(model_name(kind))},
            {"active", selection_json(sel)}};
  j.update(result_json(r));
  j["structure_graph"] = graph_json(structure_graph_test(sys));
  j["setup"] = setup_json(o.setup);
  j["scaling"] = scaling_json(o.options);
  std::cout << j.dump(1) << "\n";
  return 0;
}

}  // namespace

void add_observability(CLI::App& app, Registry& reg) {
  auto o = std::make_shared<ObservabilityCliOptions>();
  CLI::App* c = app.add_subcommand(
      "observability",
      "Rank deficiency and unobservable subspace of the filter's error model on the "
      "system-analysis scenarios S1-S4 (JSON), or the whole study with --table");
  c->add_option("--psi", o->psi, "active attitude-error axes: none or a subset of NED")
      ->capture_default_str();
  c->add_option("--ba", o->ba, "active accelerometer-bias axes: none or a subset of xyz")
      ->capture_default_str();
  c->add_option("--bg", o->bg, "active gyro-bias axes: none or a subset of xyz")
      ->capture_default_str();
  c->add_option("--dg", o->dg, "active gravity-disturbance axes: none or a subset of NED")
      ->capture_default_str();
  c->add_option("--scenario", o->scenario, "S1 (level), S2 (attitude changes), S3 (along-track "
                                           "force), S4 (both)")
      ->capture_default_str();
  c->add_option("--model", o->model, "simplified (no Earth/transport rate, no gravity gradient) "
                                     "or full")
      ->capture_default_str();
  c->add_flag("--table", o->table,
              "the whole study: 33 state sets x S1-S4 x both models (JSON, or --format md)");
  c->add_option("--format", o->format, "output of --table: json or md")->capture_default_str();
  c->add_option("--window-s", o->setup.window_s, "window length, s")->capture_default_str();
  add_former_name(c, "--window", o->setup.window_s);
  c->add_option("--rate-hz", o->rate_hz, "epoch rate of F re-evaluation and observations, Hz")
      ->capture_default_str();
  add_former_name(c, "--rate", o->rate_hz);
  c->add_option("--lat-deg", o->setup.lat_deg, "start latitude, degrees")->capture_default_str();
  add_former_name(c, "--lat", o->setup.lat_deg);
  c->add_option("--height-m", o->setup.h_m, "height, m")->capture_default_str();
  add_former_name(c, "--height", o->setup.h_m);
  c->add_option("--speed-mps", o->setup.speed_mps, "initial northward speed, m/s")
      ->capture_default_str();
  add_former_name(c, "--speed", o->setup.speed_mps);
  c->add_option("--attitude-amplitude-deg", o->setup.attitude_amplitude_deg,
                "roll/pitch/heading amplitude of S2/S4, degrees")
      ->capture_default_str();
  add_former_name(c, "--attitude-amplitude", o->setup.attitude_amplitude_deg);
  c->add_option("--final-force-mps2", o->setup.final_force_mps2,
                "along-track specific force at the end of the window (S3/S4), m/s^2")
      ->capture_default_str();
  add_former_name(c, "--final-force", o->setup.final_force_mps2);
  c->add_option("--threshold", o->options.relative_threshold,
                "practical rank: singular values counted above this fraction of the largest")
      ->capture_default_str();
  c->add_option("--sigma-pos-m", o->options.scaling.position_m, "scaling sigma of dr, m")
      ->capture_default_str();
  add_former_name(c, "--sigma-pos", o->options.scaling.position_m);
  c->add_option("--sigma-vel-mps", o->options.scaling.velocity_mps, "scaling sigma of dv, m/s")
      ->capture_default_str();
  add_former_name(c, "--sigma-vel", o->options.scaling.velocity_mps);
  c->add_option("--sigma-att-rad", o->options.scaling.attitude_rad, "scaling sigma of psi, rad")
      ->capture_default_str();
  add_former_name(c, "--sigma-att", o->options.scaling.attitude_rad);
  c->add_option("--sigma-ba-mps2", o->options.scaling.accel_bias_mps2,
                "scaling sigma of the accelerometer bias, m/s^2")
      ->capture_default_str();
  add_former_name(c, "--sigma-ba", o->options.scaling.accel_bias_mps2);
  c->add_option("--sigma-bg-radps", o->options.scaling.gyro_bias_radps,
                "scaling sigma of the gyro bias, rad/s")
      ->capture_default_str();
  add_former_name(c, "--sigma-bg", o->options.scaling.gyro_bias_radps);
  c->add_option("--sigma-dg-mps2", o->options.scaling.gravity_mps2,
                "scaling sigma of the gravity disturbance, m/s^2")
      ->capture_default_str();
  add_former_name(c, "--sigma-dg", o->options.scaling.gravity_mps2);
  c->add_option("--observe", o->observe, "observations every epoch: pos, vel or pos,vel")
      ->capture_default_str();
  c->add_option("--lever-arm-m", o->lever_arm, "IMU -> antenna lever arm x y z, m, body FRD")
      ->expected(3);
  add_former_name(c, "--lever-arm", o->lever_arm)->expected(3);
  reg.push_back({c, [o]() { return run(*o); }});
}

}  // namespace strapgrav::cli
