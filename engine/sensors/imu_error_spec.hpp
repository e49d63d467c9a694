/**
 * @file imu_error_spec.hpp
 * @brief The error specification of a strapdown IMU for the flight and lab
 *        simulators (biases, noise, scale factors, misalignment, thermal
 *        terms, quantization, time tag), its JSON form and the reference
 *        sensor profiles. engine/sensors/imu_error_generator.hpp states the
 *        measurement model and turns a spec into measured samples.
 *
 * Reference profiles (imu_profile()):
 *
 * | | navigation-grade | tactical-grade |
 * |---|---|---|
 * | class | RLG + quartz servo accelerometers: iMAR iNAT-RQH, Honeywell HG9900 | FOG/MEMS tactical: Honeywell HG1700, KVH 1750, iMAR iIMU-FSAS class |
 * | accel white noise (VRW) | 4 µg/√Hz | 55 µg/√Hz |
 * | accel bias instability B | 1 µg (τ_c 8 h; METHODS Chile closures, see navigation_grade()) | 50 µg (τ_c 300 s) |
 * | accel turn-on bias | (15, −10, 20) µg | (800, −600, 1000) µg |
 * | accel scale factor | (40, −30, 50) ppm | (300, −250, 350) ppm |
 * | accel asymmetry | (5, −5, 8) ppm | (50, −40, 60) ppm |
 * | accel misalignment | 5…10″ | 60…120″ |
 * | accel bias vs T | x 0.4, y −0.3, z 1.5 µg/°C + 0.02 µg/°C² (ref 20 °C) | x 8, y −6, z 10 µg/°C |
 * | gyro white noise (ARW) | 0.002 °/√h | 0.125 °/√h |
 * | gyro bias instability B | 0.003 °/h (τ_c 7200 s) | 1 °/h (τ_c 1800 s) |
 * | gyro turn-on bias | (0.002, −0.003, 0.002) °/h | (1, −0.8, 1.2) °/h |
 * | gyro scale factor | (5, −4, 6) ppm | (150, −120, 100) ppm |
 * | gyro misalignment | 3…5″ | 60…100″ |
 *
 * Sources: Honeywell HG9900 data sheet (gyro bias stability 0.003 °/h,
 * ARW 0.002 °/√h, accel bias 25 µg) and the iNAT-RQH class of METHODS.md;
 * Honeywell HG1700-AG58 and KVH 1750 data sheets (1 °/h, 0.125 °/√h,
 * 50 µg, ~55 µg/√Hz). The nav-grade thermal sensitivity of the Z
 * accelerometer (1.5 µg/°C ≈ 1.5 mGal/°C) reproduces the size of the
 * uncorrected Chile-2013 closures of METHODS.md (≈ 20 mGal over ≈ 14 °C of
 * in-flight temperature change). The thermal bias model is the total
 * level-flight effect; the profiles carry no scale-vs-temperature term.
 * Correlation times τ_c put the maximum of the Gauss–Markov Allan curve
 * (0.664·B at τ ≈ 1.9·τ_c) where the white noise has fallen below the
 * floor, as on the sensors' measured curves: for the RLG (ARW 0.002 °/√h →
 * 0.12/√τ °/h) that is hours, hence τ_c = 2 h. The quartz accelerometers'
 * in-run wander at constant temperature is slow (hours: after thermal
 * calibration the Chile flights drift 0.3 mGal/h RMS, METHODS.md), hence
 * τ_c = 8 h; a 600 s τ_c would make 2–3 µg changes within a survey line,
 * which no filter can tell from gravity and which the published 1 mGal
 * results rule out.
 * Quantization is zero in the profiles (set quantization_mps/_rad to add it).
 * Turn-on biases, scale factors and misalignments are fixed representative
 * residuals after factory calibration (not random), so that a profile
 * names one concrete instrument.
 *
 * Unit conversions use standard gravity g0 = 9.80665 m/s² (kG0_mps2).
 * "µg/√Hz" is the white-noise coefficient N of IEEE Std 952 (the Allan
 * deviation of the rate at τ = 1 s), 1 µg/√Hz = g0·1e-6 m/s/√s.
 */
#pragma once

#include <Eigen/Core>
#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/formats/json_reader.hpp"
#include "engine/core/units.hpp"

namespace strapgrav {

/// Maximum of the Allan deviation of a first-order Gauss–Markov process,
/// in units of its standard deviation σ: max_x √f(x) with
/// f(x) = (2x − 3 + 4e^{−x} − e^{−2x})/x², x = τ/τ_c
/// (IEEE Std 952-1997, Table C.2, exponentially correlated noise with
/// stationary variance σ² = q_c²τ_c/2).
inline constexpr double kGaussMarkovPeakAdevPerSigma = 0.6173642831444414;
/// Averaging time of that maximum, in units of the correlation time τ_c.
inline constexpr double kGaussMarkovPeakTauPerCorrTime = 1.8926178312483861;
/**
 * @brief The chosen mapping B → σ_GM: σ_GM = 1.0760·B.
 *
 * A data sheet's bias instability B is defined through the flicker floor of
 * the Allan deviation, ADEV_min = 0.664·B (IEEE Std 952). A single
 * Gauss–Markov process has no flat floor but a maximum of
 * 0.6174·σ_GM at τ = 1.893·τ_c, which is where its curve is flat; matching
 * that maximum to 0.664·B gives σ_GM = (0.664/0.6174)·B. The simulated ADEV
 * curve therefore reaches 0.664·B at τ ≈ 1.9·τ_c (plus the white and
 * random-walk terms, in quadrature).
 */
inline constexpr double kGaussMarkovSigmaPerBiasInstability =
    0.66428247026796 / kGaussMarkovPeakAdevPerSigma;

/**
 * @brief A quantity (bias or scale error) as a function of sensor temperature.
 *
 * Polynomial form (default): value(T) = Σ_k coeffs[k]·(T − ref_c)^(k+1),
 * i.e. coeffs[0] is the linear coefficient (unit/°C), coeffs[1] the
 * quadratic one (unit/°C²), …; there is no constant term (value(ref_c) = 0),
 * the constant belongs to the bias or scale factor itself.
 *
 * Table form (when table_c is not empty, it replaces the polynomial):
 * value(T) interpolated linearly between (table_c[i], table_value[i]),
 * table_c strictly increasing, held at the end values outside the table.
 * Unit: that of the quantity (m/s² or rad/s for biases, ppm for scale).
 */
struct TemperaturePoly {
  double ref_c = 20.0;               ///< reference temperature of the polynomial, °C
  std::vector<double> coeffs;        ///< coeffs[k] multiplies (T − ref_c)^(k+1)
  std::vector<double> table_c;       ///< table temperatures, °C, strictly increasing
  std::vector<double> table_value;   ///< table values at table_c

  /// Value at temperature temp_c (0 when empty).
  [[nodiscard]] double value(double temp_c) const;
  /// True when neither polynomial coefficients nor a table are set.
  [[nodiscard]] bool empty() const { return coeffs.empty() && table_c.empty(); }
};

/**
 * @brief Errors of one sensor triad (accelerometers or gyros), SI units:
 *        m/s² (accel) or rad/s (gyro) for rates, m/s or rad for increments.
 */
struct TriadErrorSpec {
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();              ///< turn-on bias b₀
  Eigen::Vector3d bias_instability = Eigen::Vector3d::Zero();  ///< data-sheet B (ADEV floor 0.664·B)
  double bias_corr_time_s = 600.0;  ///< τ_c of the Gauss–Markov realisation of B, s
  Eigen::Vector3d random_walk = Eigen::Vector3d::Zero();  ///< rate random walk K, unit/s/√s
  Eigen::Vector3d white_noise = Eigen::Vector3d::Zero();  ///< N: VRW (m/s/√s) or ARW (rad/√s)
  Eigen::Vector3d scale_ppm = Eigen::Vector3d::Zero();    ///< scale factor error s, ppm
  Eigen::Vector3d scale_negative_ppm = Eigen::Vector3d::Zero();  ///< extra scale s⁻ of negative readings, ppm
  Eigen::Matrix3d misalignment_rad = Eigen::Matrix3d::Zero();  ///< cross-coupling M (diagonal ignored), rad
  std::array<TemperaturePoly, 3> bias_vs_temp;       ///< thermal bias b_T per axis (rate units)
  std::array<TemperaturePoly, 3> scale_vs_temp_ppm;  ///< thermal scale error s_T per axis, ppm
  double quantization = 0.0;  ///< LSB of the output increment (m/s or rad); 0 = none
};

/// Complete IMU error specification.
struct ImuErrorSpec {
  std::string profile = "navigation-grade";  ///< name of the base profile (one of
                                             ///< imu_profile_names(), for to_json() to round-trip)
  TriadErrorSpec accel;                      ///< accelerometer errors
  TriadErrorSpec gyro;                       ///< gyro errors
  double time_offset_s = 0.0;  ///< output time tag minus true time (time-stamping error), s
  bool ideal = false;          ///< true: no errors at all (output = truth)
};

/// Names accepted by imu_profile().
[[nodiscard]] const std::vector<std::string>& imu_profile_names();

/**
 * @brief A reference profile: "navigation-grade", "tactical-grade" or
 *        "ideal" (all zero, ideal = true). Values in the file comment.
 * @throws InputError for an unknown name
 */
[[nodiscard]] ImuErrorSpec imu_profile(const std::string& name);

/**
 * @brief Reads an IMU error spec (strict; calls o.finish()).
 *
 * The base profile is taken first, then every key present overrides it.
 * Vectors are [x, y, z] (body FRD) or one number for all three axes.
 * ```
 * {"profile": "navigation-grade",    // navigation-grade | tactical-grade | ideal
 *  "ideal": false,                   // true: error-free output
 *  "time_offset_s": 0.0,             // time tag error, s (output − truth)
 *  "accel": {
 *    "bias_ug": [x,y,z],                  // turn-on bias, µg
 *    "bias_instability_ug": [..],         // data-sheet bias instability B, µg
 *    "bias_corr_time_s": 600,             // Gauss–Markov correlation time of B, s (> 0)
 *    "vrw_ug_per_rthz": [..],             // white noise (VRW), µg/√Hz
 *    "random_walk_ug_per_rts": [..],      // rate random walk, µg/√s
 *    "scale_ppm": [..],                   // scale factor error, ppm
 *    "scale_negative_ppm": [..],          // extra scale of negative readings, ppm
 *    "misalignment_arcsec": [xy,xz,yx,yz,zx,zy]   // or a 3x3 array (diagonal ignored), arcsec
 *    "bias_vs_temp": {"z": {"ref_c": 20, "coeffs_ug": [1.5, 0.02]}},  // µg/°C, µg/°C², …
 *                    // or per axis {"table_c": [..], "table_ug": [..]}; replaces the
 *                    // profile's thermal model entirely (axes not named: none)
 *    "scale_vs_temp_ppm": {"x": {"ref_c": 20, "coeffs_ppm": [..]}},   // ppm/°C, …
 *                    // or {"table_c": [..], "table_ppm": [..]}
 *    "quantization_mps": 0                // LSB of dv, m/s (0 = none)
 *  },
 *  "gyro": {
 *    "bias_deg_per_h": [..], "bias_instability_deg_per_h": [..],
 *    "bias_corr_time_s": 7200,
 *    "arw_deg_per_rth": [..],             // angle random walk, °/√h
 *    "random_walk_deg_per_h_per_rth": [..],   // rate random walk, °/h/√h
 *    "scale_ppm": [..], "scale_negative_ppm": [..], "misalignment_arcsec": [..],
 *    "bias_vs_temp": {"x": {"ref_c": 20, "coeffs_deg_per_h": [..]}},  // or table_c/table_deg_per_h
 *    "scale_vs_temp_ppm": {..},
 *    "quantization_rad": 0                // LSB of dθ, rad
 *  }}
 * ```
 * @throws InputError naming the field path
 */
[[nodiscard]] ImuErrorSpec imu_error_spec_from_json(JsonObject& o);

/// The spec in the keys of imu_error_spec_from_json (complete; round-trips).
[[nodiscard]] nlohmann::json to_json(const ImuErrorSpec& s);

/// Checks the consistency of a triad spec (non-negative noise densities and
/// bias instability, τ_c > 0 where B > 0, quantization ≥ 0, temperature
/// tables of equal lengths and strictly increasing). `name` prefixes the
/// message (e.g. "imu.accel"). @throws InputError
void check_triad_error_spec(const TriadErrorSpec& t, const std::string& name);

}  // namespace strapgrav
