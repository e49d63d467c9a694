// What a thermal calibration leaves of the thermal drift (see
// thermal_calibration_variance.hpp).
#include "engine/processing/thermal_calibration_variance.hpp"

#include <algorithm>
#include <cmath>

namespace strapgrav {

namespace {

/// The table form: the contrast a of the layers in δ(t) (Σ a = 0), its
/// variance −Σ a_j a_k γ(|t_j − t_k|) plus the layers' own white noise.
double table_sigma_mps2(const ThermalBiasUncertainty& u, double temp_c, double temp0_c, double temp1_c,
                        double bridge_u) {
  const LutThermalLayers& l = u.table_layers;
  const Eigen::VectorXd a = l.weights_at(temp_c) - (1.0 - bridge_u) * l.weights_at(temp0_c) -
                            bridge_u * l.weights_at(std::isfinite(temp1_c) ? temp1_c : temp0_c);
  double var = 0.0;
  for (Eigen::Index j = 0; j < a.size(); ++j) var += std::pow(a[j] * l.white_sigma_mps2[static_cast<std::size_t>(j)], 2);
  if (u.lab_wander_semivariogram_mps2sq.rows() == a.size())
    var -= a.dot(u.lab_wander_semivariogram_mps2sq * a);
  return std::sqrt(std::max(var, 0.0));
}

}  // namespace

void set_lab_wander(ThermalBiasUncertainty& u, double psd_mps2sq_per_hz, double tau_s) {
  u.lab_wander_psd_mps2sq_per_hz = psd_mps2sq_per_hz;
  u.lab_wander_tau_s = tau_s;
  // Semivariogram of the wander, γ(Δt) = ½·E[(b(t + Δt) − b(t))²]:
  // Gauss–Markov (q_b·τ/2)(1 − e^{−Δt/τ}), a random walk q_b·Δt/2 without τ.
  const std::vector<double>& t = u.table_layers.time_s;
  const auto n = static_cast<Eigen::Index>(t.size());
  u.lab_wander_semivariogram_mps2sq.resize(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index k = 0; k < n; ++k) {
      const double dt_s = std::abs(t[static_cast<std::size_t>(j)] - t[static_cast<std::size_t>(k)]);
      u.lab_wander_semivariogram_mps2sq(j, k) =
          tau_s > 0.0 ? 0.5 * psd_mps2sq_per_hz * tau_s * -std::expm1(-dt_s / tau_s) : 0.5 * psd_mps2sq_per_hz * dt_s;
    }
}

ThermalBiasUncertainty thermal_calibration_uncertainty(const CalibrationDocument& doc) {
  ThermalBiasUncertainty u;
  if (doc.lut) {
    u.table_layers = doc.lut->layers;
    u.temp_min_c = doc.lut->temp_min_c;
    u.temp_max_c = doc.lut->temp_max_c;
    return u;
  }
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
  if (u.is_table()) return table_sigma_mps2(u, temp_c, temp0_c, temp1_c, bridge_u);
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
