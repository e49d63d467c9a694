/**
 * @file thermal_fit.hpp
 * @brief The thermal calibration fits (METHODS.md, "Thermal calibration"):
 *        BSC or BSSC at each oven temperature and each repetition, the
 *        parameters fitted as polynomials of the sensor temperature with
 *        repeatability statistics; and the simple 1-D approach, the Z
 *        accelerometer bias as a function of temperature. The result:
 *        engine/calibration/calibration_thermal.hpp.
 *
 * Parametric thermal model. The static intervals
 * (engine/calibration/static_detection.hpp) whose sensor temperature varies by at most max_interval_span_c are
 * grouped by temperature (sorted mean temperatures; a gap larger than
 * temperature_tolerance_c starts a new group); inside a group, in time
 * order, holds longer than max_duration_factor × the group's median (the
 * settling holds at the home pose) are set aside, and a new repetition
 * starts where a pose recurs. Each repetition with
 * enough distinct poses is adjusted by fit_bsc() (calibration_bsc.hpp),
 * giving p_j(T_r) per parameter j. Each parameter is then fitted by least
 * squares with a polynomial of degree d ≤ (number of temperatures − 1):
 *
 *   p_j(T) = Σ_{k=0..d} c_jk·(T − T_ref)^k,   T_ref = mid-range,
 *
 * unweighted (the scatter among repetitions, not the formal σ of one fit,
 * is what the polynomial must follow), coefficient covariance
 * s²·(VᵀV)⁻¹ from the residual variance s² (V the Vandermonde matrix), or
 * propagated from the fits' σ when there is no redundancy. Repeatability:
 * per temperature the mean and sample σ of each parameter over the
 * repetitions, and the σ pooled over all temperatures.
 *
 * 1-D approach. For every static chunk (e.g. 60 s of any hold, including
 * the long settling holds while the temperature changes) with the Z axis
 * within zbias_max_tilt_deg of down, the Z error is
 *
 *   e_z = f̄_z + √(g² − f̄_x² − f̄_y²)
 *
 * (measured minus true; the tilt is taken from the horizontal readings:
 * their biases of ~20 µg change the root by < 1e-9 g), fitted with a
 * polynomial in T of
 * degree zbias_degree. It corrects f_z −= e_z(T) whatever the attitude,
 * which is exact only for level flight (the simple approach).
 */
#pragma once

#include <vector>

#include "engine/calibration/calibration_bsc.hpp"
#include "engine/calibration/calibration_thermal.hpp"
#include "engine/calibration/static_detection.hpp"

namespace strapgrav {

/// Options of the thermal calibration.
struct ThermalOptions {
  BscOptions bsc;                      ///< per-temperature BSC/BSSC (asymmetric: BSSC)
  int degree = 2;                      ///< polynomial degree in temperature (reduced to #temperatures − 1)
  double temperature_tolerance_c = 1.5;///< gap between sorted temperatures that separates two groups
  double max_interval_span_c = 0.2;    ///< intervals whose sensor temperature spans more are skipped
  double max_duration_factor = 3.0;    ///< intervals longer than this × the group's median are skipped (settling holds)
  int zbias_degree = 3;                ///< degree of the 1-D Z-bias polynomial
  double zbias_max_tilt_deg = 5.0;     ///< Z axis within this of down for the 1-D approach
};

/**
 * @brief BSC/BSSC at each temperature and repetition, then polynomials.
 * @throws InputError when no temperature gives a fit, or naming what is missing
 */
[[nodiscard]] ThermalCalibration fit_thermal_bsc(const std::vector<StaticAverage>& intervals,
                                                 const ThermalOptions& o);

/**
 * @brief The 1-D approach from static chunks (StaticIntervalDetector::intervals(60)).
 * @throws InputError without Z-down chunks or with too few temperatures for the degree
 */
[[nodiscard]] ThermalCalibration fit_thermal_zbias(const std::vector<StaticAverage>& chunks,
                                                   const ThermalOptions& o);

}  // namespace strapgrav
