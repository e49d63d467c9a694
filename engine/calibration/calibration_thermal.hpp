/**
 * @file calibration_thermal.hpp
 * @brief The thermal calibration (METHODS.md, "Thermal calibration"): the
 *        BSC/BSSC parameters as smooth (polynomial) functions of the sensor
 *        temperature, with the per-temperature fits and their repeatability
 *        statistics; or the simple 1-D approach, the Z accelerometer bias as
 *        a function of temperature. The fits: engine/calibration/thermal_fit.hpp;
 *        the document payload: engine/calibration/thermal_document.hpp.
 *
 * Outside the calibrated temperature range [temp_min_c, temp_max_c] the
 * models are evaluated at the nearest end (clamped: polynomials must not
 * extrapolate) and the caller is told (the `clamped` flag).
 */
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/calibration/calibration_bsc.hpp"
#include "engine/core/types.hpp"

namespace strapgrav {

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

}  // namespace strapgrav
