/**
 * @file polynomial_fit.hpp
 * @brief Least-squares polynomials in one variable about a reference value
 *        (the temperature models of the thermal calibration).
 */
#pragma once

#include <vector>

namespace strapgrav {

/**
 * @brief Polynomial least squares y ≈ Σ c_k (x − x_ref)^k with coefficient σ
 *        (from the residual scatter, or from sigma_y when there is no redundancy).
 * @param sigma_y per-point σ (may be empty: no propagation)
 * @return coefficients; σ in `coeff_sigma`; residual RMS in `rms`
 */
[[nodiscard]] std::vector<double> fit_polynomial(const std::vector<double>& x, const std::vector<double>& y,
                                                 const std::vector<double>& sigma_y, double x_ref, int degree,
                                                 std::vector<double>& coeff_sigma, double& rms);

/// Σ c_k (x − x_ref)^k (Horner).
[[nodiscard]] double eval_polynomial(const std::vector<double>& c, double x, double x_ref);

}  // namespace strapgrav
