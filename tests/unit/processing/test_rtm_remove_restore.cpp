// The RTM reduction is an exact remove–restore (rtm_reduction.hpp): a short
// survey over rough synthetic terrain processed with the reduction gives the
// product of the same flight (same IMU and GNSS noise) flown over the field
// without the terrain, processed without it. What the reduction changes
// against the plain processing over the terrain (a near-constant horizontal
// shift on a short flight, +7.6/−2.6 mGal N/E here) is the terrain's own
// leakage into the filter's horizontal split, which the reduction removes; it
// is within the product's horizontal σ.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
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

/// A short survey: 2 lines of 20 km at 4 km over 30 peaks.
Scenario short_terrain_survey(bool terrain) {
  Scenario s = test::terrain_survey(2, 20.0, 30);
  s.gravity.terrain.enabled = terrain;
  s.imu_rate_hz = 100;
  return s;
}

/// One processed flight and its accuracy against its own truth.
struct ProcessedFlight {
  ProcessResult result;
  ProductAccuracy accuracy;
};

/// Simulates s and processes it, with the reduction from dem_path when given.
ProcessedFlight simulate_and_process(const Scenario& s, const std::string& dem_path) {
  const Simulation sim(s);
  const SimulatedRecordings rec = simulate_to_memory(sim);
  ProcessingConfig cfg = processing_config_from_json(processing_config_for(sim));
  if (!dem_path.empty()) test::reduce_by_terrain(cfg, s.gravity.terrain, dem_path);
  ProcessedFlight r;
  r.result = process_flight(test::flight_data(rec, s), cfg);
  r.accuracy = evaluate_product(r.result.products.rows, rec.truth, cfg.filter_length_s, r.result.statics);
  return r;
}

}  // namespace

TEST(RtmRemoveRestore, ReducedProductIsTheProductWithoutTheTerrain) {
  const Scenario rough = short_terrain_survey(true);
  const SyntheticTerrainSpec& t = rough.gravity.terrain;
  const std::string dem = (fs::temp_directory_path() / ("strapgrav-rtm-rr-" + std::to_string(::getpid()) + ".asc")).string();
  write_esri_ascii_grid(synthetic_terrain_dem(t, rough.gravity.origin_lat_deg, rough.gravity.origin_lon_deg,
                                              rough.gravity.extent_km),
                        dem);
  const ProcessedFlight reduced = simulate_and_process(rough, dem);
  fs::remove(dem);
  const ProcessedFlight smooth = simulate_and_process(short_terrain_survey(false), "");

  // Row by row on the lines: the restored product minus the terrain's own
  // RTM effect (gravity.csv − rtm.csv) against the product without terrain;
  // not equal to the mGal, as rtm.csv is the effect at the row and the
  // product its low-passed value (the down effect changes by ~40 mGal along
  // the lines: 2.1 mGal at most here).
  const auto& a = reduced.result.products.rows;
  const auto& b = smooth.result.products.rows;
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(reduced.result.rtm_mgal.size(), a.size());
  Eigen::Vector3d max_diff_mgal = Eigen::Vector3d::Zero();
  std::size_t on_lines = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_NEAR(a[i].time_s, b[i].time_s, 1e-6);
    if (a[i].line.empty()) continue;
    ++on_lines;
    const Eigen::Vector3d reduced_mgal = a[i].dg_mgal - reduced.result.rtm_mgal[i];
    max_diff_mgal = max_diff_mgal.cwiseMax((reduced_mgal - b[i].dg_mgal).cwiseAbs());
  }
  const Eigen::Vector3d d_mean = reduced.accuracy.mean_error_mgal - smooth.accuracy.mean_error_mgal;
  const Eigen::Vector3d d_rms = reduced.accuracy.rms_error_mgal - smooth.accuracy.rms_error_mgal;
  std::printf("error mean N/E/D with the reduction %.2f %.2f %.2f, without terrain %.2f %.2f %.2f mGal; "
              "max row difference of the reduced products %.2f %.2f %.2f mGal; σ RMS %.2f %.2f %.2f mGal\n",
              reduced.accuracy.mean_error_mgal.x(), reduced.accuracy.mean_error_mgal.y(),
              reduced.accuracy.mean_error_mgal.z(), smooth.accuracy.mean_error_mgal.x(),
              smooth.accuracy.mean_error_mgal.y(), smooth.accuracy.mean_error_mgal.z(), max_diff_mgal.x(),
              max_diff_mgal.y(), max_diff_mgal.z(), reduced.accuracy.rms_sigma_mgal.x(),
              reduced.accuracy.rms_sigma_mgal.y(), reduced.accuracy.rms_sigma_mgal.z());
  ASSERT_GT(on_lines, 100u);
  for (int k = 0; k < 3; ++k) {
    // The errors against each flight's own truth agree (0.09/0.06/0.00 mGal
    // in the mean as measured); with the park reference left unreduced the
    // means differ by −7.6/−3.6 mGal N/E, without the restore by 44 mGal down.
    EXPECT_LT(std::abs(d_mean[k]), 0.3) << "component " << k;
    EXPECT_LT(std::abs(d_rms[k]), 0.3) << "component " << k;
    EXPECT_LT(max_diff_mgal[k], 3.0) << "component " << k;
  }
}
