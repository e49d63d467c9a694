// Sensor temperature profile (see temperature_profile.hpp).
#include "engine/sensors/temperature_profile.hpp"

#include <algorithm>
#include <cmath>

namespace strapgrav {

namespace {

/// Seconds per hour.
constexpr double kSecondsPerHour = 3600.0;

/// The cabin table C(t): linear between its points, held outside them.
double cabin_offset_c(const TemperatureProfileSpec& s, double t_rel_s) {
  const std::vector<double>& t = s.cabin_t_s;
  if (t.empty()) return 0.0;
  if (t_rel_s <= t.front()) return s.cabin_c.front();
  if (t_rel_s >= t.back()) return s.cabin_c.back();
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), t_rel_s) - t.begin());
  const double u = (t_rel_s - t[i - 1]) / (t[i] - t[i - 1]);
  return s.cabin_c[i - 1] + u * (s.cabin_c[i] - s.cabin_c[i - 1]);
}

}  // namespace

double sensor_temperature_c(const TemperatureProfileSpec& s, double t_rel_s) {
  double temp = s.ambient_c;
  if (t_rel_s > s.power_on_s)
    temp += (s.operating_c - s.ambient_c) * -std::expm1(-(t_rel_s - s.power_on_s) / s.warmup_tau_s);
  if (s.drift_c_per_h != 0.0 && t_rel_s > s.drift_start_s) {
    const double span_s = std::min(t_rel_s, s.drift_end_s) - s.drift_start_s;
    if (span_s > 0.0) temp += s.drift_c_per_h * span_s / kSecondsPerHour;
  }
  return temp + cabin_offset_c(s, t_rel_s);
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
  if (o.has("cabin_t_s")) s.cabin_t_s = o.number_list("cabin_t_s", 1);
  if (o.has("cabin_c")) s.cabin_c = o.number_list("cabin_c", 1);
  if (s.cabin_t_s.size() != s.cabin_c.size())
    o.fail(s.cabin_t_s.empty() ? "cabin_c" : "cabin_t_s", "cabin_t_s and cabin_c need the same number of values");
  for (std::size_t i = 1; i < s.cabin_t_s.size(); ++i)
    if (!(s.cabin_t_s[i] > s.cabin_t_s[i - 1])) o.fail("cabin_t_s", "times must increase strictly");
  for (double c : s.cabin_c)
    if (std::abs(c) > 100.0) o.fail("cabin_c", "changes must be within -100 ... 100 °C");
  o.finish();
  return s;
}

nlohmann::json to_json(const TemperatureProfileSpec& s) {
  nlohmann::json j = {{"ambient_c", s.ambient_c},         {"operating_c", s.operating_c},
                      {"warmup_tau_s", s.warmup_tau_s},   {"power_on_s", s.power_on_s},
                      {"drift_c_per_h", s.drift_c_per_h}, {"drift_start_s", s.drift_start_s}};
  if (std::isfinite(s.drift_end_s)) j["drift_end_s"] = s.drift_end_s;
  if (!s.cabin_t_s.empty()) {
    j["cabin_t_s"] = s.cabin_t_s;
    j["cabin_c"] = s.cabin_c;
  }
  return j;
}

}  // namespace strapgrav
