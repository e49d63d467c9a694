// The structure-graph test (engine/structure_graph.hpp): conditions 1 and 2 on
// small systems whose answer is known, the refinement for time-varying
// coefficients, and agreement with the algebraic test over the whole study
// (33 state sets × S1–S4 × both models) wherever the graph proves
// unobservability.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "engine/analysis/observability.hpp"
#include "engine/analysis/structure_graph.hpp"

using namespace strapgrav;
using Eigen::MatrixXd;

namespace {

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

/// A time-invariant system (the same F and H at two epochs).
StructureGraphResult lti(const MatrixXd& f, const MatrixXd& h, std::vector<std::string> x,
                         std::vector<std::string> y) {
  return StructureGraph({f, f}, {h, h}, std::move(x), std::move(y)).test();
}

}  // namespace

TEST(StructureGraph, ChainIsOutputConnectedAndContractionFree) {
  // ẋ1 = x2, ẋ2 = x3, ẋ3 = 0, y = x1: a triple integrator, observable.
  MatrixXd f = MatrixXd::Zero(3, 3);
  f(0, 1) = 1.0;
  f(1, 2) = 1.0;
  MatrixXd h = MatrixXd::Zero(1, 3);
  h(0, 0) = 1.0;
  const StructureGraphResult r = lti(f, h, {"x1", "x2", "x3"}, {"y"});
  EXPECT_TRUE(r.output_connected);
  EXPECT_TRUE(r.contraction_free);
  EXPECT_EQ(r.matching, 3);
  EXPECT_EQ(r.deficiency_bound, 0);
  EXPECT_FALSE(r.proves_unobservable());
  EXPECT_EQ(r.edges, 3);
  EXPECT_EQ(r.time_varying_edges, 0);
}

TEST(StructureGraph, ConditionOneFindsStatesWithoutPathToAnOutput) {
  // ẋ1 = x2, ẋ3 = x4, y = x1: x3 and x4 never reach y.
  MatrixXd f = MatrixXd::Zero(4, 4);
  f(0, 1) = 1.0;
  f(2, 3) = 1.0;
  MatrixXd h = MatrixXd::Zero(1, 4);
  h(0, 0) = 1.0;
  const StructureGraphResult r = lti(f, h, {"x1", "x2", "x3", "x4"}, {"y"});
  EXPECT_FALSE(r.output_connected);
  EXPECT_EQ(r.unreachable, (std::vector<std::string>{"x3", "x4"}));
  EXPECT_TRUE(r.contraction_free);
  EXPECT_EQ(r.deficiency_bound, 2);
}

TEST(StructureGraph, ConditionTwoFindsAContraction) {
  // ẋ1 = x2 + x3 (two constants with one target), y = x1.
  MatrixXd f = MatrixXd::Zero(3, 3);
  f(0, 1) = 1.0;
  f(0, 2) = -2.0;
  MatrixXd h = MatrixXd::Zero(1, 3);
  h(0, 0) = 1.0;
  const StructureGraphResult r = lti(f, h, {"x1", "x2", "x3"}, {"y"});
  EXPECT_TRUE(r.output_connected);
  EXPECT_FALSE(r.contraction_free);
  EXPECT_EQ(r.deficiency_bound, 1);
  ASSERT_EQ(r.contractions.size(), 1u);
  EXPECT_EQ(r.contractions[0].states, (std::vector<std::string>{"x2", "x3"}));
  EXPECT_EQ(r.contractions[0].targets, (std::vector<std::string>{"d/dt x1"}));
}

TEST(StructureGraph, TimeVaryingCoefficientIsNotAProof) {
  // y = x1 + t·x2 with ẋ = 0 observes both: the union pattern alone would
  // show the contraction {x1, x2} → {y}; the refinement must not.
  const MatrixXd f = MatrixXd::Zero(2, 2);
  std::vector<MatrixXd> fs, hs;
  for (int k = 0; k < 3; ++k) {
    MatrixXd h(1, 2);
    h << 1.0, static_cast<double>(k);
    fs.push_back(f);
    hs.push_back(h);
  }
  const StructureGraph g(fs, hs, {"x1", "x2"}, {"y"});
  EXPECT_TRUE(g.output_edge_time_varying(1, 0));
  EXPECT_FALSE(g.output_edge_time_varying(0, 0));
  const StructureGraphResult r = g.test();
  EXPECT_TRUE(r.contraction_free);
  EXPECT_EQ(r.deficiency_bound, 0);
  EXPECT_EQ(r.time_varying_edges, 1);
}

TEST(StructureGraph, SeparateContractionsAreReportedSeparately) {
  // ẋ1 = a + b, ẋ2 = c + d, y = (x1, x2): two independent contractions.
  MatrixXd f = MatrixXd::Zero(6, 6);
  f(0, 2) = f(0, 3) = 1.0;
  f(1, 4) = f(1, 5) = 1.0;
  MatrixXd h = MatrixXd::Zero(2, 6);
  h(0, 0) = h(1, 1) = 1.0;
  const StructureGraphResult r = lti(f, h, {"x1", "x2", "a", "b", "c", "d"}, {"y1", "y2"});
  EXPECT_EQ(r.deficiency_bound, 2);
  ASSERT_EQ(r.contractions.size(), 2u);
  EXPECT_EQ(r.contractions[0].states, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(r.contractions[1].states, (std::vector<std::string>{"c", "d"}));
}

TEST(StructureGraph, RejectsInconsistentSizes) {
  const MatrixXd f = MatrixXd::Zero(2, 2);
  const MatrixXd h = MatrixXd::Zero(1, 2);
  EXPECT_THROW(StructureGraph({f}, {h}, {"x1"}, {"y"}), std::invalid_argument);
  EXPECT_THROW(StructureGraph({f, MatrixXd::Zero(3, 3)}, {h}, {"x1", "x2"}, {"y"}),
               std::invalid_argument);
  EXPECT_THROW(StructureGraph({}, {h}, {"x1", "x2"}, {"y"}), std::invalid_argument);
}

TEST(StructureGraph, OffendingSetsOfS1Simplified) {
  StateSelection all;  // every ψ, b_a, b_ω, δg axis
  const ObservabilityOptions opt;
  const SystemSequence sys =
      system_sequence(scenario_trajectory(ObservabilityScenario::kS1, ScenarioSetup{}),
                      study_model_config(all, ErrorModelKind::kSimplified), opt);
  const StructureGraphResult r = structure_graph_test(sys);
  // ψ_D drives nothing when f is vertical and Ω_in = 0; b_ω,z drives only ψ_D.
  EXPECT_EQ(r.unreachable, (std::vector<std::string>{"psi_d", "bg_z"}));
  // Constant biases and δg entering the same velocity equation.
  bool found_vertical = false;
  for (const Contraction& c : r.contractions)
    if (c.states == std::vector<std::string>{"ba_z", "dg_d"}) {
      found_vertical = true;
      EXPECT_EQ(c.targets, (std::vector<std::string>{"d/dt dv_d"}));
    }
  EXPECT_TRUE(found_vertical);
  EXPECT_EQ(r.deficiency_bound, 7);
  EXPECT_EQ(analyse_observability(sys, opt).exact_rank_deficiency, 7);
}

TEST(StructureGraph, AgreesWithTheAlgebraicTestOverTheWholeStudy) {
  const StudyTable table = run_observability_study(ScenarioSetup{}, ObservabilityOptions{});
  ASSERT_EQ(table.rows.size(), 33u);
  int proofs = 0;
  int cells = 0;
  for (const StudyRow& row : table.rows)
    for (std::size_t s = 0; s < 4; ++s)
      for (std::size_t m = 0; m < 2; ++m) {
        const StudyCell& c = row.cells[s][m];
        ++cells;
        const std::string where = "psi " + axes_label(row.states.psi, "NED") + " ba " +
                                  axes_label(row.states.ba, "xyz") + " bg " +
                                  axes_label(row.states.bg, "xyz") + " dg " +
                                  axes_label(row.states.dg, "NED") + " " +
                                  std::string(scenario_name(kAllObservabilityScenarios[s])) + " " +
                                  std::string(model_name(kStudyModels[m]));
        if (!c.graph.proves_unobservable()) continue;
        ++proofs;
        // Whatever the graph proves unobservable, the algebraic test finds.
        EXPECT_GT(c.algebraic.exact_rank_deficiency, 0) << where;
        EXPECT_GT(c.algebraic.rank_deficiency, 0) << where;
        EXPECT_GE(c.algebraic.exact_rank_deficiency, c.graph.deficiency_bound) << where;
        // Every state the graph finds without a path to an output is, alone,
        // an unobservable direction.
        for (const std::string& u : c.graph.unreachable)
          EXPECT_TRUE(contains(c.algebraic.exact_unobservable, u)) << where << ": " << u;
      }
  EXPECT_EQ(cells, 264);
  // The graph proves something in most cells of the study (every simplified
  // S1 row with ψ_D, for one).
  EXPECT_GT(proofs, 100);
}
