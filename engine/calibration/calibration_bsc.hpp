/**
 * @file calibration_bsc.hpp
 * @brief Multi-position calibration from scalar gravity: BSC (bias, scale
 *        factor, cross-coupling; 9 accelerometer parameters) and BSSC (BSC
 *        plus a second scale factor for negative readings; 12), after Shin &
 *        El-Sheimy, "A new calibration method for strapdown inertial
 *        navigation systems", Z. Vermessungswesen 127 (2002) 41–50; and the
 *        gyro biases from the earth rate of the same static data.
 *
 * Sensor model (the forward model of ImuErrorSpec, engine/sensors/imu_error_generator.hpp):
 *
 *   y = (I + diag(s) + diag(s⁻ ∘ [x < 0]) + M)·x + b,
 *
 * y the measured and x the true specific force (body), b the bias, s the
 * scale factor errors, s⁻ the extra scale of negative readings (BSSC only)
 * and M the cross-coupling. At rest only ‖x‖ = g is known, and ‖x‖ is
 * invariant to a rotation of the frame, so only 9 of the 12 entries of
 * (b, I + S + M) are observable (LESSONS.md). The frame is fixed by making
 * M LOWER TRIANGULAR:
 *
 *   M = [0 0 0; m_yx 0 0; m_zx m_zy 0]:
 *
 * the calibrated body x axis is the x accelerometer's input axis, the body
 * y axis lies in the plane of the x and y input axes, and m_yx, m_zx, m_zy
 * are the non-orthogonalities (small angles, rad) of the y and z input axes.
 * (An ImuErrorSpec whose misalignment is lower triangular is recovered
 * as is; a general one is recovered as its triangular factor
 * I + S + M = L·R, R a rotation, which a flight's alignment absorbs; to
 * first order m_yx = M_yx + M_xy, m_zx = M_zx + M_xz, m_zy = M_zy + M_yz.)
 *
 * Estimation: Gauss–Newton on the observation equations
 *
 *   r_k(p) = ‖A(p)⁻¹ (ȳ_k − b)‖ − g = 0,   k = 1 … K static intervals,
 *
 * with A = I + S (+ S⁻) + M, the Jacobian in closed form: with
 * x = A⁻¹(ȳ − b) and w = A⁻ᵀ x / ‖x‖, ∂r/∂b = −w, ∂r/∂A_ij = −w_i x_j
 * (from dA⁻¹ = −A⁻¹ dA A⁻¹), weights 1/σ_k² with σ_k the σ of the mean ȳ_k
 * projected on x. Parameter covariance σ̂₀²·(JᵀWJ)⁻¹ with the a-posteriori
 * variance factor σ̂₀² = rᵀWr/(K − u) (Koch, "Parameter Estimation and
 * Hypothesis Testing in Linear Models", 1999, §3.2). Each ȳ_k is the
 * whole-interval average of engine/calibration/static_detection.hpp.
 *
 * Observability: the poses are grouped (directions within
 * pose_separation_deg are one pose); fewer than parameters + 3 distinct
 * poses, a BSSC axis never read negative (or positive), or a rank-deficient
 * normal matrix are refused with an InputError naming what is missing (the
 * 6 faces alone leave the non-orthogonalities undetermined: at a face the
 * cross-coupling enters ‖x‖ only to second order).
 *
 * Gyros: scale and cross-coupling times the earth rate (7.3e-5 rad/s) are
 * below any gyro noise, so only the biases b_g are estimated, by
 * Gauss–Newton on ‖ω̄_k − b_g‖ = Ω_ie and, when the latitude φ is known,
 * u_k·(ω̄_k − b_g) = Ω_ie·sin φ (u_k the up direction from the calibrated
 * accelerometers); "observable" when the estimate exceeds 3σ.
 */
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/formats/json_reader.hpp"
#include "engine/calibration/static_detection.hpp"

namespace strapgrav {

/**
 * @brief The BSC/BSSC accelerometer model (forward: true → measured) and
 *        its inverse (measured → corrected).
 */
struct AccelBscModel {
  Eigen::Vector3d bias_mps2 = Eigen::Vector3d::Zero();       ///< b
  Eigen::Vector3d scale = Eigen::Vector3d::Zero();           ///< s (1 = 1e6 ppm)
  Eigen::Vector3d scale_negative = Eigen::Vector3d::Zero();  ///< s⁻, extra scale of negative readings
  Eigen::Vector3d nonorth_rad = Eigen::Vector3d::Zero();     ///< (m_yx, m_zx, m_zy)

  /// A = I + diag(s + s⁻∘neg) + M for the sign pattern neg (neg_i = 1 if x_i < 0).
  [[nodiscard]] Eigen::Matrix3d matrix(const std::array<bool, 3>& negative) const;
  /// The measured specific force for the true one: A(x)·x + b.
  [[nodiscard]] Eigen::Vector3d measured(const Eigen::Vector3d& x_mps2) const;
  /// The true specific force for the measured one: A_σ⁻¹(y − b) with σ the
  /// signs of y − b (the inverse of measured(); where the signs of y − b
  /// and x differ, |x_i| ≲ |M·x| and the branch changes x by ≤ s⁻·|M·x|).
  [[nodiscard]] Eigen::Vector3d corrected(const Eigen::Vector3d& y_mps2) const;
};

/**
 * @brief Precomputed inverse of an AccelBscModel for fast per-sample
 *        correction of increments: Δv_true = A_σ⁻¹ (Δv − b·Δt), σ the sign
 *        pattern of Δv − b·Δt (8 precomputed matrices).
 */
class AccelBscCorrector {
 public:
  AccelBscCorrector() = default;
  /// Precomputes the inverses.
  explicit AccelBscCorrector(const AccelBscModel& m);
  /// Corrected velocity increment over dt_s.
  [[nodiscard]] Eigen::Vector3d correct_dv(const Eigen::Vector3d& dv_mps, double dt_s) const {
    const Eigen::Vector3d y = dv_mps - bias_ * dt_s;
    const int idx = (y.x() < 0 ? 1 : 0) | (y.y() < 0 ? 2 : 0) | (y.z() < 0 ? 4 : 0);
    return inv_[static_cast<std::size_t>(idx)] * y;
  }

 private:
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
  std::array<Eigen::Matrix3d, 8> inv_{};
};

/// Options of the BSC/BSSC adjustment.
struct BscOptions {
  bool asymmetric = false;          ///< true: BSSC (12 parameters), false: BSC (9)
  double gravity_mps2 = kNaN;       ///< local scalar gravity (required)
  double latitude_rad = kNaN;       ///< site latitude for the gyro vertical constraint (NaN: norm only)
  double pose_separation_deg = 5.0; ///< intervals closer than this are one pose
  int min_distinct_poses = 0;       ///< 0: parameters + 3
  int max_iterations = 50;          ///< Gauss–Newton iterations
  bool estimate_gyro_bias = true;   ///< estimate the gyro biases
};

/// Result of fit_bsc().
struct BscResult {
  bool asymmetric = false;       ///< BSSC
  AccelBscModel accel;           ///< the estimate
  std::vector<std::string> parameter_names;  ///< b_x b_y b_z s_x s_y s_z m_yx m_zx m_zy [s⁻_x s⁻_y s⁻_z]
  Eigen::VectorXd parameters;    ///< in the order of parameter_names, SI (m/s², 1, rad)
  Eigen::MatrixXd covariance;    ///< σ̂₀²·(JᵀWJ)⁻¹, SI
  Eigen::Vector3d gyro_bias_radps = Eigen::Vector3d::Zero();           ///< b_g
  Eigen::Vector3d gyro_bias_sigma_radps = Eigen::Vector3d::Constant(kNaN);  ///< σ(b_g)
  bool gyro_estimated = false;   ///< gyro biases were estimated
  bool gyro_observable = false;  ///< some |b_g,i| > 3σ
  bool gyro_applied = false;     ///< corrections subtract b_g (default: gyro_observable)
  std::vector<double> residuals_mps2;  ///< r_k per interval (‖x̂_k‖ − g)
  std::vector<int> pose_of_interval;   ///< distinct-pose index of each interval
  double sigma0 = kNaN;          ///< √ of the a-posteriori variance factor
  double rms_residual_mps2 = kNaN;  ///< RMS of the residuals
  int iterations = 0;            ///< Gauss–Newton iterations done
  int intervals = 0;             ///< static intervals used
  int distinct_poses = 0;        ///< distinct poses among them
  double gravity_mps2 = kNaN;    ///< g used
  double temp_mean_c = kNaN;     ///< mean sensor temperature of the intervals
  double temp_min_c = kNaN;      ///< minimum sensor temperature
  double temp_max_c = kNaN;      ///< maximum sensor temperature

  /// σ of each parameter (√diag covariance), SI.
  [[nodiscard]] Eigen::VectorXd sigmas() const;
  /// Number of accelerometer parameters (9 or 12).
  [[nodiscard]] int parameter_count() const { return asymmetric ? 12 : 9; }
};

/**
 * @brief BSC (or BSSC) adjustment of the static intervals.
 * @throws InputError when the data do not determine the parameters (too few
 *         distinct poses, an axis never read with both signs for BSSC, a
 *         rank-deficient normal matrix, no convergence, no gravity given)
 */
[[nodiscard]] BscResult fit_bsc(const std::vector<StaticAverage>& intervals, const BscOptions& o);

/// Accelerometer model as parameter vector (order of BscResult::parameter_names).
[[nodiscard]] Eigen::VectorXd bsc_parameter_vector(const AccelBscModel& m, bool asymmetric);
/// Inverse of bsc_parameter_vector().
[[nodiscard]] AccelBscModel bsc_model_from_vector(const Eigen::VectorXd& p);
/// Parameter names (b_x … m_zy [, sn_x sn_y sn_z]).
[[nodiscard]] const std::vector<std::string>& bsc_parameter_names(bool asymmetric);

/// The model in document units (bias_ug, scale_ppm, [scale_negative_ppm], nonorth_arcsec {yx, zx, zy}).
[[nodiscard]] nlohmann::json to_json(const AccelBscModel& m, bool asymmetric);
/// Reads what to_json(AccelBscModel) writes (strict). @throws InputError
[[nodiscard]] AccelBscModel accel_bsc_model_from_json(JsonObject& o, bool asymmetric);

/**
 * @brief The result as a calibration-document payload:
 * ```
 * {"model": "bsc"|"bssc", "gravity_mps2": g,
 *  "accel": {bias_ug, scale_ppm, nonorth_arcsec{yx,zx,zy}[, scale_negative_ppm]},
 *  "accel_sigma": {same keys: 1-σ},
 *  "gyro": {"estimated", "bias_deg_per_h", "sigma_deg_per_h", "observable", "applied"},
 *  "fit": {"intervals", "distinct_poses", "iterations", "sigma0", "rms_residual_ug",
 *          "temp_mean_c", "temp_min_c", "temp_max_c", "residuals_ug": [..], "pose_of_interval": [..]},
 *  "covariance_si": [[..]..]}          // parameters in the order of bsc_parameter_names()
 * ```
 */
[[nodiscard]] nlohmann::json to_json(const BscResult& r);
/// Reads what to_json(BscResult) writes (strict). @throws InputError
[[nodiscard]] BscResult bsc_result_from_json(JsonObject& o);

}  // namespace strapgrav
