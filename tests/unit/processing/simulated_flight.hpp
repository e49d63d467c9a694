// A simulated flight as `process` takes it, for the processing tests that
// simulate in memory: the recordings as FlightData, and the RTM reduction
// of a scenario's synthetic terrain as a crew would configure it from the
// terrain's DEM.
#pragma once

#include <string>

#include "engine/processing/process.hpp"
#include "engine/simulation/simulator.hpp"
#include "tests/unit/survey_scenario.hpp"

namespace strapgrav::test {

/// The RTM tests' survey over rough synthetic terrain: survey_scenario's
/// `lines` lines of `length_km` (seed 5) at 4 km, over `peaks` peaks of
/// 2–3 km within 40 km on an 80-km field, at a constant 35 °C.
inline Scenario terrain_survey(int lines, double length_km, int peaks) {
  Scenario s = survey_scenario(lines, length_km, 5);
  s.pattern.altitude_m = 4000;
  s.gravity.extent_km = 80;
  s.gravity.terrain.enabled = true;
  s.gravity.terrain.peaks = peaks;
  s.gravity.terrain.radius_km = 40;
  s.temperature.ambient_c = 35.0;
  s.temperature.operating_c = 35.0;
  return s;
}

/// The recordings of a simulation as process_flight takes them (IMU, GNSS, the rate, a temperature column).
inline FlightData flight_data(const SimulatedRecordings& rec, const Scenario& s) {
  FlightData d;
  d.imu = rec.imu;
  d.gnss = rec.gnss;
  d.imu_dt_s = 1.0 / s.imu_rate_hz;
  d.has_temperature = true;
  return d;
}

/// Configures the RTM reduction from the DEM of the scenario's synthetic
/// terrain `t` (written at dem_path): ellipsoidal heights, the terrain's own
/// radius, reference surface, resolution and density.
inline void reduce_by_terrain(ProcessingConfig& cfg, const SyntheticTerrainSpec& t, const std::string& dem_path) {
  cfg.rtm.dem = dem_path;
  cfg.rtm.height_datum = "ellipsoid";
  cfg.rtm.settings.radius_km = t.radius_km;
  cfg.rtm.settings.reference_arcmin = t.reference_arcmin;
  cfg.rtm.settings.fine_arcsec = t.spacing_arcsec;
  cfg.rtm.settings.density_kg_m3 = t.density_kg_m3;
}

}  // namespace strapgrav::test
