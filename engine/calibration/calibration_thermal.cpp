// The thermal calibration model: BSC/BSSC parameters and the Z bias as
// polynomials of the sensor temperature (see calibration_thermal.hpp).
#include "engine/calibration/calibration_thermal.hpp"

#include <cmath>

#include "engine/calibration/polynomial_fit.hpp"

namespace strapgrav {

double ThermalCalibration::clamp_temperature(double temp_c, bool* clamped) const {
  double t = temp_c;
  bool c = false;
  if (!std::isfinite(t)) {
    t = ref_c;
    c = true;
  } else if (t < temp_min_c) {
    t = temp_min_c;
    c = true;
  } else if (t > temp_max_c) {
    t = temp_max_c;
    c = true;
  }
  if (clamped != nullptr) *clamped = c;
  return t;
}

AccelBscModel ThermalCalibration::model_at(double temp_c, bool* clamped) const {
  // Per sample in processing: no allocation; parameter order of bsc_parameter_names().
  const double t = clamp_temperature(temp_c, clamped);
  AccelBscModel m;
  Eigen::Vector3d* part[4] = {&m.bias_mps2, &m.scale, &m.nonorth_rad, &m.scale_negative};
  for (std::size_t j = 0; j < coeffs.size() && j < 12; ++j)
    (*part[j / 3])[static_cast<Eigen::Index>(j % 3)] = eval_polynomial(coeffs[j], t, ref_c);
  return m;
}

double ThermalCalibration::zbias_at(double temp_c, bool* clamped) const {
  return eval_polynomial(zbias_coeffs, clamp_temperature(temp_c, clamped), ref_c);
}

}  // namespace strapgrav
