// What a thermal calibration leaves of the thermal drift (see
// thermal_calibration_variance.hpp).
#include "engine/processing/thermal_calibration_variance.hpp"

#include <algorithm>
#include <cmath>

namespace strapgrav {

ThermalBiasUncertainty thermal_calibration_uncertainty(const CalibrationDocument& doc) {
  ThermalBiasUncertainty u;
  if (!doc.thermal) return u;
  const ThermalCalibration& t = *doc.thermal;
  u.ref_c = t.ref_c;
  u.temp_min_c = t.temp_min_c;
  u.temp_max_c = t.temp_max_c;
  if (t.is_zbias()) {
    u.coeff_sigmas_mps2 = t.zbias_coeff_sigmas;
    return u;
  }
  for (std::size_t j = 0; j < t.parameter_names.size() && j < t.coeff_sigmas.size(); ++j)
    if (t.parameter_names[j] == "bias_z") u.coeff_sigmas_mps2 = t.coeff_sigmas[j];
  for (double s : u.coeff_sigmas_mps2)
    if (!std::isfinite(s)) return {};  // no redundancy: no statement
  return u;
}

double thermal_calibration_sigma_mps2(const ThermalBiasUncertainty& u, double temp_c, double temp0_c,
                                      double temp1_c, double bridge_u) {
  if (u.empty() || !std::isfinite(temp_c) || !std::isfinite(temp0_c)) return 0.0;
  auto clamp = [&u](double x) {
    return std::isfinite(u.temp_min_c) && std::isfinite(u.temp_max_c) ? std::clamp(x, u.temp_min_c, u.temp_max_c) : x;
  };
  const double x = clamp(temp_c) - u.ref_c, x0 = clamp(temp0_c) - u.ref_c;
  const double x1 = std::isfinite(temp1_c) ? clamp(temp1_c) - u.ref_c : x0;
  double var = 0.0, p = 1.0, p0 = 1.0, p1 = 1.0;
  for (std::size_t k = 1; k < u.coeff_sigmas_mps2.size(); ++k) {
    p *= x;
    p0 *= x0;
    p1 *= x1;
    const double d = (p - p0) - bridge_u * (p1 - p0);
    var += std::pow(u.coeff_sigmas_mps2[k] * d, 2);
  }
  return std::sqrt(var);
}

}  // namespace strapgrav
