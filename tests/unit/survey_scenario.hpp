// The simulated survey the processing tests fly, before each changes what it
// is about: `lines` lines of `length_km`, 5 km apart, at 2500 m, starting at
// 50.03°N 10.03°E, over a 120-km gravity field of the seed; 10-min parks and
// a 300-m taxi; turbulence (0.3 m/s² vertical, 1.0° roll, 0.4° pitch RMS);
// the documented navigation-grade profile and the scenario's default sensor
// temperature (the warm-up from 15 °C towards 35 °C). And the short flight
// of the simulation tests (short_flight_scenario).
#pragma once

#include "engine/sensors/imu_error_spec.hpp"
#include "engine/simulation/scenario.hpp"

namespace strapgrav::test {

/// The tests' survey scenario (see the file comment).
inline Scenario survey_scenario(int lines, double length_km, unsigned seed) {
  Scenario s;
  s.seed = seed;
  s.airport.static_pre_s = 600;
  s.airport.static_post_s = 600;
  s.airport.taxi_m = 300;
  s.pattern.lines = lines;
  s.pattern.length_km = length_km;
  s.pattern.spacing_km = 5;
  s.pattern.ties = 0;
  s.pattern.altitude_m = 2500;
  s.pattern.start_lat_deg = 50.03;
  s.pattern.start_lon_deg = 10.03;
  s.gravity.origin_lat_deg = 50.2;
  s.gravity.origin_lon_deg = 10.2;
  s.gravity.extent_km = 120;
  s.gravity.seed = seed;
  s.turbulence.vertical_accel_rms_mps2 = 0.3;
  s.turbulence.roll_rms_deg = 1.0;
  s.turbulence.pitch_rms_deg = 0.4;
  s.imu = imu_profile("navigation-grade");
  return s;
}

/// The simulation tests' short flight, before each adds what it is about
/// (turbulence, terrain) and makes it error-free: `lines` lines of
/// `length_km`, 3 km apart, no ties, at `altitude_m`, starting at
/// 50.02°N 10.02°E, over a gravity field of `extent_km` from 50.05°N
/// 10.05°E; 1-min parks and a 200-m taxi.
inline Scenario short_flight_scenario(int lines, double length_km, double altitude_m, double extent_km) {
  Scenario s;
  s.airport.static_pre_s = 60;
  s.airport.static_post_s = 60;
  s.airport.taxi_m = 200;
  s.pattern.lines = lines;
  s.pattern.length_km = length_km;
  s.pattern.spacing_km = 3;
  s.pattern.start_lat_deg = 50.02;
  s.pattern.start_lon_deg = 10.02;
  s.pattern.ties = 0;
  s.pattern.altitude_m = altitude_m;
  s.gravity.origin_lat_deg = 50.05;
  s.gravity.origin_lon_deg = 10.05;
  s.gravity.extent_km = extent_km;
  return s;
}

}  // namespace strapgrav::test
