// The system analysis (issue 4): the whole `strapgrav observability --table`
// study (33 state sets × S1–S4 × both models, algebraic and structure-graph
// tests) must run in under 10 s; and one cell, for scale.
#include <benchmark/benchmark.h>

#include "engine/analysis/observability.hpp"

using namespace strapgrav;

static void BM_ObservabilityTable(benchmark::State& state) {
  const ScenarioSetup setup;
  const ObservabilityOptions options;
  for (auto _ : state) {
    const StudyTable t = run_observability_study(setup, options);
    benchmark::DoNotOptimize(study_markdown(t));
  }
  state.counters["cells"] = 264;
}
BENCHMARK(BM_ObservabilityTable)->Unit(benchmark::kMillisecond)->MinTime(2.0);

static void BM_ObservabilityCellS4Full(benchmark::State& state) {
  const ObservabilityOptions options;
  const std::vector<ScenarioEpoch> trajectory =
      scenario_trajectory(ObservabilityScenario::kS4, ScenarioSetup{});
  const ErrorModelConfig config = study_model_config(StateSelection{}, ErrorModelKind::kFull);
  for (auto _ : state) {
    const SystemSequence sys = system_sequence(trajectory, config, options);
    benchmark::DoNotOptimize(analyse_observability(sys, options));
    benchmark::DoNotOptimize(structure_graph_test(sys));
  }
}
BENCHMARK(BM_ObservabilityCellS4Full)->Unit(benchmark::kMillisecond);
