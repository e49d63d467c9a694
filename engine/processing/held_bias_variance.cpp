#include "engine/processing/held_bias_variance.hpp"

#include <algorithm>
#include <cmath>

#include "engine/processing/interval_mean.hpp"
#include "engine/processing/thermal_calibration_variance.hpp"

namespace strapgrav {

namespace {

/// Mean recorded temperature over an interval (NaN: none recorded).
double mean_temperature_c(const std::vector<SmoothedEpoch>& e, const TimeInterval& iv) {
  return interval_mean(e, iv, [&e](std::size_t i) { return e[i].temp_c; });
}

/// Recorded temperature at t, linear between the epochs (NaN: none).
double temperature_at_c(const std::vector<SmoothedEpoch>& e, double t) {
  auto it = std::lower_bound(e.begin(), e.end(), t,
                             [](const SmoothedEpoch& x, double v) { return x.nav.time_s < v; });
  if (it == e.end()) return e.back().temp_c;
  if (it == e.begin()) return it->temp_c;
  const SmoothedEpoch& b = *it;
  const SmoothedEpoch& a = *(it - 1);
  const double u = (t - a.nav.time_s) / (b.nav.time_s - a.nav.time_s);
  return a.temp_c + u * (b.temp_c - a.temp_c);
}

/// The profile's drift beyond the calibrated range at temp_c: the
/// correction is held at the range's end there (calibration_thermal.hpp),
/// so the sensor's drift past it is left whole (0 inside the range).
double beyond_range_mps2(const TemperaturePoly& pz, const ThermalBiasUncertainty& cal, double temp_c) {
  if (pz.empty() || !std::isfinite(temp_c) || !std::isfinite(cal.temp_min_c) || !std::isfinite(cal.temp_max_c))
    return 0.0;
  return pz.value(temp_c) - pz.value(std::clamp(temp_c, cal.temp_min_c, cal.temp_max_c));
}

}  // namespace

std::vector<double> held_bias_sigma_mps2(const std::vector<SmoothedEpoch>& epochs,
                                         const std::vector<double>& times_s,
                                         const std::vector<TimeInterval>& statics, const FilterImuModel& imu,
                                         bool bridge) {
  std::vector<double> out(times_s.size(), 0.0);
  if (epochs.empty()) return out;
  const double qb = imu.accel_bias_rw_mps2_per_rts * imu.accel_bias_rw_mps2_per_rts;
  const double t0 = statics.empty() ? epochs.front().nav.time_s : statics.front().mid_s();
  const double t1 = statics.size() < 2 ? t0 : statics.back().mid_s();
  bridge = bridge && t1 > t0;
  // The z accelerometer's thermal bias at the pre- and post-flight temperatures.
  const TemperaturePoly& pz = imu.accel_bias_vs_temp[2];
  const bool thermal = !pz.empty() && thermal_residual(imu) > 0.0;
  const double temp0_c = statics.empty() ? epochs.front().temp_c : mean_temperature_c(epochs, statics.front());
  const double temp1_c = statics.size() < 2 ? temp0_c : mean_temperature_c(epochs, statics.back());
  const ThermalBiasUncertainty& cal = imu.accel_z_thermal_calibration;
  const double p0 = thermal && cal.empty() && std::isfinite(temp0_c) ? pz.value(temp0_c) : kNaN;
  const double dp1 = std::isfinite(temp1_c) ? pz.value(temp1_c) - p0 : kNaN;
  for (std::size_t o = 0; o < times_s.size(); ++o) {
    const double t = std::clamp(times_s[o], t0, std::max(t0, t1));
    const double var_rw = bridge ? qb * (t - t0) * (t1 - t) / (t1 - t0) : qb * std::max(times_s[o] - t0, 0.0);
    double sd_thermal = 0.0;
    if (std::isfinite(p0)) {
      const double temp_c = temperature_at_c(epochs, times_s[o]);
      double dp = std::isfinite(temp_c) ? pz.value(temp_c) - p0 : 0.0;
      if (times_s[o] < t0) dp = 0.0;
      if (bridge && std::isfinite(dp1)) dp -= dp1 * (t - t0) / (t1 - t0);
      sd_thermal = thermal_residual(imu) * std::abs(dp);
    } else if (!cal.empty() && times_s[o] >= t0) {
      // The calibration's own statement (thermal_calibration_variance.hpp).
      const double u = bridge ? (t - t0) / (t1 - t0) : 0.0;
      const double temp_c = temperature_at_c(epochs, times_s[o]);
      const double fit = thermal_calibration_sigma_mps2(cal, temp_c, temp0_c, temp1_c, u);
      const double out0 = beyond_range_mps2(pz, cal, temp0_c);
      double beyond = beyond_range_mps2(pz, cal, temp_c) - out0;
      if (bridge) beyond -= u * (beyond_range_mps2(pz, cal, temp1_c) - out0);
      sd_thermal = std::hypot(fit, beyond);
    }
    out[o] = std::sqrt(var_rw + sd_thermal * sd_thermal);
  }
  return out;
}

}  // namespace strapgrav
