// Sensor temperature profile (see temperature_profile.hpp).
#include "engine/sensors/temperature_profile.hpp"

#include <algorithm>
#include <cmath>

namespace strapgrav {

namespace {

/// Seconds per hour.
constexpr double kSecondsPerHour = 3600.0;

}  // namespace

double sensor_temperature_c(const TemperatureProfileSpec& s, double t_rel_s) {
  double temp = s.ambient_c;
  if (t_rel_s > s.power_on_s)
    temp += (s.operating_c - s.ambient_c) * -std::expm1(-(t_rel_s - s.power_on_s) / s.warmup_tau_s);
  if (s.drift_c_per_h != 0.0 && t_rel_s > s.drift_start_s) {
    const double span_s = std::min(t_rel_s, s.drift_end_s) - s.drift_start_s;
    if (span_s > 0.0) temp += s.drift_c_per_h * span_s / kSecondsPerHour;
  }
  return temp;
}

TemperatureProfileSpec temperature_profile_spec_from_json(JsonObject& o) {
  TemperatureProfileSpec s;
  s.ambient_c = o.number_or("ambient_c", s.ambient_c, -80.0, 120.0);
  s.operating_c = o.number_or("operating_c", s.operating_c, -80.0, 120.0);
  s.warmup_tau_s = o.number_or("warmup_tau_s", s.warmup_tau_s, 1.0, 1e7);
  s.power_on_s = o.number_or("power_on_s", s.power_on_s);
  s.drift_c_per_h = o.number_or("drift_c_per_h", s.drift_c_per_h, -50.0, 50.0);
  s.drift_start_s = o.number_or("drift_start_s", s.drift_start_s);
  s.drift_end_s = o.number_or("drift_end_s", s.drift_end_s);
  if (s.drift_end_s < s.drift_start_s) o.fail("drift_end_s", "must be >= drift_start_s");
  o.finish();
  return s;
}

nlohmann::json to_json(const TemperatureProfileSpec& s) {
  nlohmann::json j = {{"ambient_c", s.ambient_c},         {"operating_c", s.operating_c},
                      {"warmup_tau_s", s.warmup_tau_s},   {"power_on_s", s.power_on_s},
                      {"drift_c_per_h", s.drift_c_per_h}, {"drift_start_s", s.drift_start_s}};
  if (std::isfinite(s.drift_end_s)) j["drift_end_s"] = s.drift_end_s;
  return j;
}

}  // namespace strapgrav
