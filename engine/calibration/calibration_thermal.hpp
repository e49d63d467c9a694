/**
 * @file calibration_thermal.hpp
 * @brief Thermal calibration (METHODS.md, "Thermal calibration"): BSC or
 *        BSSC at each oven temperature and each repetition, the parameters
 *        as smooth (polynomial) functions of the sensor temperature with
 *        repeatability statistics; and the simple 1-D approach, the Z
 *        accelerometer bias as a function of temperature.
 *
 * Parametric thermal model. The static intervals (engine/static_detection.hpp)
 * whose sensor temperature varies by at most max_interval_span_c are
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
 *
 * Outside the calibrated temperature range [temp_min_c, temp_max_c] the
 * models are evaluated at the nearest end (clamped: polynomials must not
 * extrapolate) and the caller is told (the `clamped` flag).
 */
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/calibration/calibration_bsc.hpp"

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

/// One per-temperature, per-repetition BSC/BSSC fit.
struct ThermalPoint {
  int group = 0;            ///< temperature group index
  int repetition = 0;       ///< repetition within the group
  double temp_c = 0.0;      ///< mean sensor temperature of its intervals
  Eigen::VectorXd parameters;  ///< SI, order of bsc_parameter_names()
  Eigen::VectorXd sigmas;      ///< their 1-σ
  Eigen::Vector3d gyro_bias_radps = Eigen::Vector3d::Zero();   ///< b_g of the fit
  Eigen::Vector3d gyro_sigma_radps = Eigen::Vector3d::Zero();  ///< σ(b_g)
  double rms_residual_mps2 = 0.0;  ///< RMS residual of the fit
  int intervals = 0;        ///< static intervals of the fit
};

/// Repeatability at one temperature.
struct ThermalGroup {
  double temp_c = 0.0;      ///< mean temperature of the group
  int repetitions = 0;      ///< successful fits
  Eigen::VectorXd mean;     ///< mean parameters over the repetitions
  Eigen::VectorXd stddev;   ///< sample σ over the repetitions (NaN for one)
};

/**
 * @brief A thermal calibration: BSC/BSSC parameters as polynomials of the
 *        sensor temperature, or the 1-D Z-bias polynomial.
 */
struct ThermalCalibration {
  std::string model = "bssc";   ///< "bsc", "bssc" or "zbias"
  double ref_c = 20.0;          ///< T_ref of the polynomials, °C
  double temp_min_c = 20.0;     ///< calibrated range: lowest temperature, °C
  double temp_max_c = 20.0;     ///< calibrated range: highest temperature, °C
  double gravity_mps2 = kNaN;   ///< g used
  int degree = 0;               ///< polynomial degree used
  std::vector<std::string> parameter_names;   ///< BSC/BSSC parameters (empty for zbias)
  std::vector<std::vector<double>> coeffs;    ///< per parameter: c_j0 … c_jd, SI per °C^k
  std::vector<std::vector<double>> coeff_sigmas;  ///< their 1-σ
  std::vector<ThermalPoint> points;  ///< the individual fits
  std::vector<ThermalGroup> groups;  ///< per temperature
  Eigen::VectorXd repeatability;     ///< pooled σ over repetitions per parameter (NaN without repetitions)
  Eigen::VectorXd fit_rms;           ///< RMS of the polynomial residuals per parameter
  Eigen::Vector3d gyro_bias_radps = Eigen::Vector3d::Zero();  ///< weighted mean gyro bias of the fits
  Eigen::Vector3d gyro_sigma_radps = Eigen::Vector3d::Constant(kNaN);  ///< its σ
  bool gyro_applied = false;         ///< corrections subtract the gyro bias (fit_thermal_bsc: where some |b_g| > 3σ)
  // 1-D approach
  std::vector<double> zbias_coeffs;       ///< e_z(T) = Σ c_k (T − ref_c)^k, m/s²
  std::vector<double> zbias_coeff_sigmas; ///< their 1-σ
  int zbias_samples = 0;                  ///< chunks used
  double zbias_rms_mps2 = kNaN;           ///< RMS residual of the 1-D fit
  std::vector<std::string> notes;         ///< what was skipped and why

  /// True for the 1-D Z-bias model.
  [[nodiscard]] bool is_zbias() const { return model == "zbias"; }
  /// The BSC/BSSC model at temp_c (clamped to the range; `clamped` set when it was).
  [[nodiscard]] AccelBscModel model_at(double temp_c, bool* clamped = nullptr) const;
  /// The 1-D Z error e_z at temp_c (clamped), m/s².
  [[nodiscard]] double zbias_at(double temp_c, bool* clamped = nullptr) const;
  /// Temperature clamped into the range.
  [[nodiscard]] double clamp_temperature(double temp_c, bool* clamped) const;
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

/// The calibration as a document payload (parameters in document units, see calibration.hpp).
[[nodiscard]] nlohmann::json to_json(const ThermalCalibration& t);
/// Reads what to_json(ThermalCalibration) writes (strict). @throws InputError
[[nodiscard]] ThermalCalibration thermal_calibration_from_json(JsonObject& o);

}  // namespace strapgrav
