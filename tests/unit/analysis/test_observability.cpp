// Algebraic observability of the filter's error model (engine/observability.hpp):
// METHODS.md's table of rank deficiencies reproduced exactly, the scenarios as
// specified, the unobservable bases really unobservable, parsing, and the CLI.
#include <gtest/gtest.h>

#include "tests/unit/cli_runner.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/earth/earth.hpp"
#include "engine/analysis/observability.hpp"

using namespace strapgrav;

namespace {

constexpr std::array<bool, 3> kNone{false, false, false};
constexpr std::array<bool, 3> kAll{true, true, true};

/// The study with the default set-up, computed once for the whole file.
const StudyTable& default_study() {
  static const StudyTable table = run_observability_study(ScenarioSetup{}, ObservabilityOptions{});
  return table;
}

const StudyRow& find_row(const StateSelection& s) {
  for (const StudyRow& r : default_study().rows)
    if (r.states.psi == s.psi && r.states.ba == s.ba && r.states.bg == s.bg && r.states.dg == s.dg)
      return r;
  throw std::runtime_error("row not in the study");
}

StateSelection selection(std::array<bool, 3> psi, std::array<bool, 3> ba, std::array<bool, 3> bg,
                         std::array<bool, 3> dg) {
  StateSelection s;
  s.psi = psi;
  s.ba = ba;
  s.bg = bg;
  s.dg = dg;
  return s;
}

/// One row of METHODS.md's table: cells simplified / full for S1..S4.
struct ExpectedRow {
  StateSelection states;
  std::array<std::array<int, 2>, 4> deficiency;
};

ObservabilityResult analyse(ObservabilityScenario sc, const StateSelection& sel, ErrorModelKind kind,
                            SystemSequence* sys_out = nullptr) {
  const ObservabilityOptions opt;
  SystemSequence sys =
      system_sequence(scenario_trajectory(sc, ScenarioSetup{}), study_model_config(sel, kind), opt);
  ObservabilityResult r = analyse_observability(sys, opt);
  if (sys_out) *sys_out = std::move(sys);
  return r;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

using strapgrav::test::run_cli;

}  // namespace

TEST(ObservabilityTable, ReproducesMethodsRowsExactly) {
  const std::array<bool, 3> ne{true, true, false};
  const std::array<bool, 3> xy{true, true, false};
  const std::vector<ExpectedRow> expected = {
      {selection(ne, kNone, kNone, kNone), {{{0, 0}, {0, 0}, {0, 0}, {0, 0}}}},
      {selection(kAll, kNone, kNone, kNone), {{{1, 0}, {1, 0}, {0, 0}, {0, 0}}}},
      {selection(kAll, xy, kNone, kNone), {{{3, 1}, {1, 0}, {1, 0}, {0, 0}}}},
      {selection(kAll, kAll, kAll, kAll), {{{7, 7}, {3, 2}, {5, 5}, {1, 1}}}},
  };
  for (const ExpectedRow& e : expected) {
    const StudyRow& row = find_row(e.states);
    for (std::size_t s = 0; s < 4; ++s)
      for (std::size_t m = 0; m < 2; ++m)
        EXPECT_EQ(row.cells[s][m].algebraic.rank_deficiency, e.deficiency[s][m])
            << "psi " << axes_label(e.states.psi, "NED") << " ba " << axes_label(e.states.ba, "xyz")
            << " bg " << axes_label(e.states.bg, "xyz") << " dg " << axes_label(e.states.dg, "NED")
            << " " << scenario_name(kAllObservabilityScenarios[s]) << " "
            << model_name(kStudyModels[m]);
  }
}

TEST(ObservabilityTable, HasTheStudyRowsInOrder) {
  const std::vector<StateSelection> rows = study_selections();
  ASSERT_EQ(rows.size(), 33u);
  EXPECT_EQ(axes_label(rows[0].psi, "NED"), "NE");
  EXPECT_EQ(axes_label(rows[0].ba, "xyz"), "-");
  EXPECT_EQ(axes_label(rows[1].psi, "NED"), "NED");
  EXPECT_EQ(axes_label(rows[32].ba, "xyz"), "xyz");
  EXPECT_EQ(axes_label(rows[32].bg, "xyz"), "xyz");
  EXPECT_EQ(axes_label(rows[32].dg, "NED"), "NED");
  EXPECT_EQ(default_study().rows.size(), 33u);
  const std::string md = study_markdown(default_study());
  EXPECT_NE(md.find("| NED | xyz | xyz | NED | 18 | 7 / 7 | 3 / 2 | 5 / 5 | 1 / 1 |"),
            std::string::npos)
      << md;
}

TEST(ObservabilityTable, ExactNeverExceedsPracticalAndIsBoundedByStates) {
  for (const StudyRow& row : default_study().rows)
    for (const auto& scenario : row.cells)
      for (const StudyCell& c : scenario) {
        const ObservabilityResult& r = c.algebraic;
        EXPECT_LE(r.exact_rank_deficiency, r.rank_deficiency);
        EXPECT_GE(r.exact_rank_deficiency, 0);
        EXPECT_EQ(r.rank + r.rank_deficiency, r.states);
        EXPECT_EQ(static_cast<int>(r.unobservable.size()), r.rank_deficiency);
        EXPECT_EQ(static_cast<int>(r.exact_unobservable.size()), r.exact_rank_deficiency);
      }
}

TEST(ObservabilityTable, FullModelGyroRowsOnlyPracticallyUnobservable) {
  // METHODS.md: modes that only second-order Earth-rate effects reveal count
  // as unobservable in the practical rank; the exact rank sees them.
  const StudyRow& all = find_row(selection(kAll, kAll, kAll, kAll));
  const ObservabilityResult& s1_full = all.cells[0][1].algebraic;
  EXPECT_EQ(s1_full.rank_deficiency, 7);
  EXPECT_LT(s1_full.exact_rank_deficiency, s1_full.rank_deficiency);
  // What stays exactly unobservable in S1: a constant bias is a constant δg.
  EXPECT_EQ(s1_full.exact_unobservable,
            (std::vector<std::string>{"ba_x + dg_n", "ba_y + dg_e", "ba_z + dg_d"}));
  // The simplified model has no Earth rate: practical and exact agree.
  const ObservabilityResult& s1_simple = all.cells[0][0].algebraic;
  EXPECT_EQ(s1_simple.exact_rank_deficiency, s1_simple.rank_deficiency);
}

TEST(Observability, ReadableBasisOfS1Simplified) {
  const ObservabilityResult r =
      analyse(ObservabilityScenario::kS1, selection(kAll, kAll, kAll, kAll), ErrorModelKind::kSimplified);
  ASSERT_EQ(r.rank_deficiency, 7);
  // δv̇ = −[f×]ψ − C b_a + δg, ψ̇ = −C b_ω with f = (0, 0, −g), C = I.
  EXPECT_TRUE(contains(r.unobservable, "psi_d"));
  EXPECT_TRUE(contains(r.unobservable, "bg_z"));
  EXPECT_TRUE(contains(r.unobservable, "ba_z + dg_d"));
  EXPECT_TRUE(contains(r.unobservable, "ba_x + dg_n"));
  EXPECT_TRUE(contains(r.unobservable, "ba_y + dg_e"));
  const double g = earth::normal_gravity_ned(50.0 * M_PI / 180.0, 3000.0).z();
  char buf[64];
  // δv̇_N = −g ψ_E + δg_N, δv̇_E = g ψ_N + δg_E.
  std::snprintf(buf, sizeof buf, "psi_e + %.4g dg_n", g);
  EXPECT_TRUE(contains(r.unobservable, buf)) << buf;
  std::snprintf(buf, sizeof buf, "psi_n - %.4g dg_e", g);
  EXPECT_TRUE(contains(r.unobservable, buf)) << buf;
}

TEST(Observability, BasisVectorsAreInTheKernel) {
  for (ObservabilityScenario sc : kAllObservabilityScenarios)
    for (ErrorModelKind kind : kStudyModels) {
      SystemSequence sys;
      const ObservabilityResult r = analyse(sc, selection(kAll, kAll, kAll, kAll), kind, &sys);
      const ErrorVector sigma_all = ObservabilityOptions{}.scaling.sigma();
      Eigen::VectorXd sigma(r.states);
      for (int j = 0; j < r.states; ++j)
        sigma(j) = sigma_all(sys.layout.indices()[static_cast<std::size_t>(j)]);
      const Eigen::MatrixXd xi = observability_matrix(sys) * sigma.asDiagonal();
      const double norm = xi.norm();
      ASSERT_EQ(r.exact_unobservable_basis.cols(), r.exact_rank_deficiency);
      for (Eigen::Index k = 0; k < r.exact_unobservable_basis.cols(); ++k) {
        const Eigen::VectorXd z = sigma.cwiseInverse().asDiagonal() * r.exact_unobservable_basis.col(k);
        EXPECT_LT((xi * z).norm() / (norm * z.norm()), 1e-14) << scenario_name(sc) << " " << k;
      }
      for (Eigen::Index k = 0; k < r.unobservable_basis.cols(); ++k) {
        const Eigen::VectorXd z = sigma.cwiseInverse().asDiagonal() * r.unobservable_basis.col(k);
        EXPECT_LT((xi * z).norm() / (norm * z.norm()), 10.0 * r.relative_threshold)
            << scenario_name(sc) << " " << k;
      }
    }
}

TEST(Observability, ThresholdAndScalingAreOptions) {
  // A looser threshold can only raise the practical deficiency.
  ObservabilityOptions loose;
  loose.relative_threshold = 1e-4;
  const SystemSequence sys =
      system_sequence(scenario_trajectory(ObservabilityScenario::kS2, ScenarioSetup{}),
                      study_model_config(selection(kAll, kAll, kAll, kAll), ErrorModelKind::kFull),
                      loose);
  const ObservabilityResult r = analyse_observability(sys, loose);
  EXPECT_GT(r.rank_deficiency, 2);
  EXPECT_EQ(r.exact_rank_deficiency, analyse(ObservabilityScenario::kS2, selection(kAll, kAll, kAll, kAll),
                                             ErrorModelKind::kFull)
                                         .exact_rank_deficiency);
  ObservabilityOptions bad;
  bad.scaling.gyro_bias_radps = 0.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = ObservabilityOptions{};
  bad.relative_threshold = 1.5;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = ObservabilityOptions{};
  bad.observe_position = bad.observe_velocity = false;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(Observability, SystemSequenceUsesTheFilterModel) {
  const std::vector<ScenarioEpoch> traj = scenario_trajectory(ObservabilityScenario::kS4, ScenarioSetup{});
  const ErrorModelConfig cfg = study_model_config(selection(kAll, kAll, kAll, kAll), ErrorModelKind::kFull);
  const SystemSequence sys = system_sequence(traj, cfg, ObservabilityOptions{});
  ASSERT_EQ(sys.f.size(), traj.size());
  ASSERT_EQ(sys.phi.size(), traj.size() - 1);
  EXPECT_EQ(sys.layout.size(), 18);
  EXPECT_EQ(cfg.gravity.kind, GravityProcessKind::kRandomConstant);
  const std::size_t k = 57;
  const ErrorMatrix f = system_matrix(scenario_linearization_point(traj[k]), cfg);
  EXPECT_EQ((sys.f[k] - sys.layout.select(f)).norm(), 0.0);
  EXPECT_EQ((sys.phi[k] - sys.layout.select(transition_first_order(f, 1.0))).norm(), 0.0);
  EXPECT_EQ(sys.h[k].rows(), 6);
  EXPECT_EQ(sys.output_names.front(), "pos_n");
  EXPECT_EQ(sys.output_names.back(), "vel_d");
  // ψ → δv block is −[f^n×] with the scenario's exact force.
  const int psi_e = 7;  // active index of psi_e (δr, δv, ψ_N, ψ_E, …)
  EXPECT_DOUBLE_EQ(sys.f[k](5, psi_e), -traj[k].f_ned_mps2.x());
}

TEST(ObservabilityScenarios, MatchTheStudySetUp) {
  const ScenarioSetup su;
  EXPECT_EQ(su.epochs(), 201);
  const double lat0 = 50.0 * M_PI / 180.0;
  const double g = earth::normal_gravity_ned(lat0, 3000.0).z();
  for (ObservabilityScenario sc : kAllObservabilityScenarios) {
    const std::vector<ScenarioEpoch> t = scenario_trajectory(sc, su);
    ASSERT_EQ(t.size(), 201u);
    EXPECT_DOUBLE_EQ(t.front().nav.time_s, 0.0);
    EXPECT_DOUBLE_EQ(t.back().nav.time_s, 200.0);
    EXPECT_DOUBLE_EQ(t.front().nav.lat_rad, lat0);
    EXPECT_DOUBLE_EQ(t.front().nav.vel_ned_mps.x(), 100.0);
    const bool attitude = sc == ObservabilityScenario::kS2 || sc == ObservabilityScenario::kS4;
    const bool force = sc == ObservabilityScenario::kS3 || sc == ObservabilityScenario::kS4;
    double max_angle = 0.0;
    for (const ScenarioEpoch& e : t) {
      EXPECT_EQ(e.f_ned_mps2.y(), 0.0);
      EXPECT_EQ(e.f_ned_mps2.z(), -g);
      EXPECT_LT(e.f_ned_mps2.z(), -9.7);  // the specific force points up
      EXPECT_DOUBLE_EQ(e.f_ned_mps2.x(), force ? 0.5 * e.nav.time_s / 200.0 : 0.0);
      EXPECT_EQ(e.nav.h_m, 3000.0);
      EXPECT_EQ(e.nav.vel_ned_mps.y(), 0.0);
      EXPECT_NEAR((e.nav.q_nb * e.f_b_mps2 - e.f_ned_mps2).norm(), 0.0, 1e-12);
      const Eigen::Vector3d euler = earth::quaternion_to_euler(e.nav.q_nb);
      max_angle = std::max(max_angle, euler.cwiseAbs().maxCoeff());
      if (!attitude) {
        EXPECT_EQ(e.nav.q_nb.coeffs(), Eigen::Quaterniond::Identity().coeffs());
      }
    }
    if (attitude) {
      EXPECT_NEAR(max_angle, 10.0 * M_PI / 180.0, 1e-3);
    }
    // 20 km north in S1/S2, more when accelerating.
    EXPECT_GT(t.back().nav.lat_rad, lat0 + 0.17 * M_PI / 180.0);
    if (force) {
      EXPECT_NEAR(t.back().nav.vel_ned_mps.x(), 150.0, 1e-9);
    }
  }
  const Eigen::Vector3d p = ScenarioSetup::default_attitude_periods();
  EXPECT_GE(p.minCoeff(), 60.0);
  EXPECT_LE(p.maxCoeff(), 150.0);
}

TEST(ObservabilityScenarios, BodyRateMatchesTheAttitudeHistory) {
  // ω_ib^b against the finite-difference rotation of the quaternions.
  ScenarioSetup su;
  su.dt_s = 0.01;
  su.window_s = 2.0;
  const std::vector<ScenarioEpoch> t = scenario_trajectory(ObservabilityScenario::kS2, su);
  for (std::size_t k = 1; k + 1 < t.size(); k += 50) {
    const Eigen::Quaterniond dq = t[k - 1].nav.q_nb.conjugate() * t[k + 1].nav.q_nb;
    const Eigen::Vector3d w_nb = earth::quaternion_to_rotation_vector(dq) / (2.0 * su.dt_s);
    const Eigen::Vector3d w_in = earth::earth_rate_ned(t[k].nav.lat_rad) +
                                 earth::transport_rate_ned(t[k].nav.lat_rad, t[k].nav.h_m,
                                                           t[k].nav.vel_ned_mps);
    const Eigen::Vector3d expected = w_nb + t[k].nav.q_nb.conjugate() * w_in;
    EXPECT_NEAR((t[k].omega_ib_b_radps - expected).norm(), 0.0, 1e-6) << k;
  }
}

TEST(ObservabilityScenarios, ParsingAndValidation) {
  EXPECT_EQ(parse_scenario("s3"), ObservabilityScenario::kS3);
  EXPECT_THROW((void)parse_scenario("S5"), std::invalid_argument);
  ScenarioSetup su;
  su.dt_s = 0.0;
  EXPECT_THROW(su.validate(), std::invalid_argument);
  su = ScenarioSetup{};
  su.window_s = 0.5;
  EXPECT_THROW(su.validate(), std::invalid_argument);
}

TEST(ObservabilityParsing, Axes) {
  EXPECT_EQ(parse_axes("NED", "NED"), kAll);
  EXPECT_EQ(parse_axes("none", "NED"), kNone);
  EXPECT_EQ(parse_axes("yx", "xyz"), (std::array<bool, 3>{true, true, false}));
  EXPECT_EQ(parse_axes("d", "NED"), (std::array<bool, 3>{false, false, true}));
  EXPECT_THROW((void)parse_axes("xx", "xyz"), std::invalid_argument);
  EXPECT_THROW((void)parse_axes("NEW", "NED"), std::invalid_argument);
  EXPECT_THROW((void)parse_axes("", "NED"), std::invalid_argument);
  EXPECT_EQ(axes_label({true, false, true}, "NED"), "ND");
  EXPECT_EQ(parse_model("Full"), ErrorModelKind::kFull);
  EXPECT_THROW((void)parse_model("exact"), std::invalid_argument);
}

TEST(ObservabilityCli, SingleCellJson) {
  int status = 0;
  const std::string out = run_cli(
      "observability --psi NED --ba xy --scenario S1 --model simplified", &status);
  ASSERT_EQ(status, 0) << out;
  const nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_EQ(j.at("rank_deficiency").get<int>(), 3);
  EXPECT_EQ(j.at("exact_rank_deficiency").get<int>(), 3);
  EXPECT_EQ(j.at("states").get<int>(), 11);
  EXPECT_EQ(j.at("unobservable").size(), 3u);
  EXPECT_TRUE(j.at("structure_graph").at("proves_unobservable").get<bool>());

  const nlohmann::json d = nlohmann::json::parse(run_cli("observability", &status));
  EXPECT_EQ(status, 0);
  EXPECT_EQ(d.at("states").get<int>(), 6);
  EXPECT_EQ(d.at("rank_deficiency").get<int>(), 0);
}

TEST(ObservabilityCli, RejectsBadInput) {
  int status = 0;
  const std::string out = run_cli("observability --ba xw", &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("xw"), std::string::npos) << out;
  (void)run_cli("observability --scenario S9", &status);
  EXPECT_NE(status, 0);
  (void)run_cli("observability --threshold 0", &status);
  EXPECT_NE(status, 0);
}

TEST(ObservabilityCli, TableJsonAndMarkdown) {
  int status = 0;
  const nlohmann::json t = nlohmann::json::parse(run_cli("observability --table", &status));
  ASSERT_EQ(status, 0);
  ASSERT_EQ(t.at("rows").size(), 33u);
  const nlohmann::json& last = t.at("rows").back();
  EXPECT_EQ(last.at("cells").at("S2").at("full").at("rank_deficiency").get<int>(), 2);
  EXPECT_EQ(last.at("cells").at("S1").at("simplified").at("rank_deficiency").get<int>(), 7);
  const std::string md = run_cli("observability --table --format md", &status);
  ASSERT_EQ(status, 0);
  EXPECT_NE(md.find("| NED | xy | - | - | 11 | 3 / 1 | 1 / 0 | 1 / 0 | 0 / 0 |"), std::string::npos)
      << md;
}
