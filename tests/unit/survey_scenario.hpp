// The simulated survey the processing tests fly, before each changes what it
// is about: `lines` lines of `length_km`, 5 km apart, at 2500 m, starting at
// 50.03°N 10.03°E, over a 120-km gravity field of the seed; 10-min parks and
// a 300-m taxi; turbulence (0.3 m/s² vertical, 1.0° roll, 0.4° pitch RMS);
// the documented navigation-grade profile and the scenario's default sensor
// temperature (the warm-up from 15 °C towards 35 °C).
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

}  // namespace strapgrav::test
