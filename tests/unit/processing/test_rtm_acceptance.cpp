// Issue 17 acceptance: a simulated survey at 4 km over a synthetic rough
// terrain (peaks of 2–3 km) processed with and without the RTM reduction
// from the terrain's DEM: the product's error against the truth is smaller
// with it; over flat terrain the reduction changes the product by < 0.05
// mGal. Long (CTest label "long"): three flights are simulated and processed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "engine/analysis/product_evaluation.hpp"
#include "engine/formats/dem_file.hpp"
#include "engine/processing/process.hpp"
#include "engine/simulation/simulator.hpp"
#include "tests/unit/processing/simulated_flight.hpp"
#include "tests/unit/survey_scenario.hpp"

using namespace strapgrav;

namespace {

namespace fs = std::filesystem;

/// Three lines of 40 km over `peaks` peaks (0: flat).
Scenario terrain_survey(int peaks) { return test::terrain_survey(3, 40.0, peaks); }

struct Pair {
  ProductAccuracy without, with;
  double max_change_dgd_mgal = 0.0;
  nlohmann::json report;
};

/// Simulates the survey, writes its terrain's DEM, processes without and with the reduction.
Pair run_pair(const Scenario& s, const std::string& dem_path) {
  const Simulation sim(s);
  const SimulatedRecordings rec = simulate_to_memory(sim);
  const SyntheticTerrainSpec& t = s.gravity.terrain;
  write_esri_ascii_grid(synthetic_terrain_dem(t, s.gravity.origin_lat_deg, s.gravity.origin_lon_deg, s.gravity.extent_km),
                        dem_path);
  const FlightData d = test::flight_data(rec, s);
  ProcessingConfig cfg = processing_config_from_json(processing_config_for(sim));
  const ProcessResult plain = process_flight(d, cfg);
  test::reduce_by_terrain(cfg, t, dem_path);
  const ProcessResult reduced = process_flight(d, cfg);
  Pair p;
  p.without = evaluate_product(plain.products.rows, rec.truth, cfg.filter_length_s, plain.statics);
  p.with = evaluate_product(reduced.products.rows, rec.truth, cfg.filter_length_s, reduced.statics);
  EXPECT_EQ(plain.products.rows.size(), reduced.products.rows.size());
  for (std::size_t i = 0; i < std::min(plain.products.rows.size(), reduced.products.rows.size()); ++i)
    p.max_change_dgd_mgal = std::max(p.max_change_dgd_mgal, std::abs(plain.products.rows[i].dg_mgal.z() - reduced.products.rows[i].dg_mgal.z()));
  p.report = reduced.rtm;
  EXPECT_TRUE(plain.rtm_mgal.empty());
  EXPECT_EQ(reduced.rtm_mgal.size(), reduced.products.rows.size());  // rtm.csv: one row per product row
  return p;
}

}  // namespace

TEST(RtmAcceptance, RoughTerrainReductionLowersTheError) {
  const std::string dem = (fs::temp_directory_path() / ("strapgrav-rtm-acc-" + std::to_string(::getpid()) + ".asc")).string();
  const Pair p = run_pair(terrain_survey(80), dem);
  fs::remove(dem);
  std::printf("rough terrain, error RMS N/E/D without RTM %.3f %.3f %.3f mGal, with %.3f %.3f %.3f mGal "
              "(signal RMS %.1f mGal); max product change %.2f mGal\n",
              p.without.rms_error_mgal.x(), p.without.rms_error_mgal.y(), p.without.rms_error_mgal.z(),
              p.with.rms_error_mgal.x(), p.with.rms_error_mgal.y(), p.with.rms_error_mgal.z(), p.with.rms_truth_mgal.z(),
              p.max_change_dgd_mgal);
  ASSERT_GT(p.with.samples, 500u);
  EXPECT_EQ(p.report.value("applied", false), true);
  EXPECT_LT(p.with.rms_error_mgal.z(), p.without.rms_error_mgal.z());
}

TEST(RtmAcceptance, FlatTerrainLeavesTheProduct) {
  const std::string dem = (fs::temp_directory_path() / ("strapgrav-rtm-flat-" + std::to_string(::getpid()) + ".asc")).string();
  const Pair p = run_pair(terrain_survey(0), dem);
  fs::remove(dem);
  std::printf("flat terrain: max change of dgd by the reduction %.4f mGal\n", p.max_change_dgd_mgal);
  EXPECT_LT(p.max_change_dgd_mgal, 0.05);
}
