/**
 * @file processing_config.hpp
 * @brief The processing configuration of `strapgrav process` (JSON, strict:
 *        unknown keys are errors). DESIGN.md fixes lever_arm_m, imu, filter
 *        and reference; everything else has defaults for a fixed-wing survey
 *        with a navigation-grade IMU and PPK GNSS.
 *
 * | key | unit | default | meaning |
 * |---|---|---|---|
 * | lever_arm_m | m, body FRD | [0,0,0] | IMU reference point → GNSS antenna |
 * | imu.profile | name | navigation-grade | sensor noise profile (engine/sensors/imu_error_spec.hpp) |
 * | imu.vrw_ug_per_rthz | µg/√Hz | profile | accelerometer white noise |
 * | imu.arw_deg_per_rth | °/√h | profile | gyro white noise |
 * | imu.accel_bias_ug | µg | max(30, 3·turn-on bias of the profile); ideal 1 | a-priori 1-σ of the accelerometer biases (random constants; the filter's prior, processing_config.cpp) |
 * | imu.accel_bias_rw_ug_per_rth | µg/√h | profile | accelerometer bias random walk |
 * | imu.gyro_bias_deg_per_h | °/h | max(0.01, 3·turn-on bias of the profile); ideal 1e-4 | a-priori 1-σ of the gyro biases |
 * | imu.gyro_bias_rw_deg_per_h_rth | °/h/√h | profile | gyro bias random walk |
 * | imu.accel_thermal_residual | fraction 0…1 | 1; a thermal or LUT calibration applied by `process --calibration`: 1.74/22.0 | part of the profile's thermal bias drift left in the data; the held vertical σ carries it (held_bias_variance.hpp) |
 * | filter.length_s | s | 120 | product low-pass: period passed at half amplitude |
 * | filter.raw | bool | false | write the unfiltered smoother output instead |
 * | reference[] | {lat_deg, lon_deg, h_m, dg_mgal or g_mgal[, dgn_mgal, dge_mgal]} | [] | parking-position gravity (optional horizontal components from the deflection of the vertical) |
 * | reference_sigma_mgal | mGal | 0.1 | 1-σ of the reference values in the filter |
 * | gravity.sigma_mgal | mGal [N,E,D] | [30,30,30] | a-priori 1-σ of δg (the RMS of a typical field at flight level) |
 * | gravity.correlation_km | km [N,E,D] | [5,5,5] | correlation distance of the 3rd-order GM process |
 * | gravity.near_ground_band_m | m | 1000 | below this height above the parking positions the process is the rougher near-ground one (0: off; error_state_model.hpp GravityProcessModel) |
 * | gravity.near_ground_correlation_km | km | 1 | its correlation distance, along the 3-D path |
 * | gnss.sigma_pos_m | m [N,E,D] | [0.02,0.02,0.04] | used where the file has no σ |
 * | gnss.sigma_vel_mps | m/s [N,E,D] | [0.01,0.01,0.02] | used where the file has no σ |
 * | gnss.use_velocity | bool | true | also update with the GNSS velocity |
 * | gnss.gate_chi2 | χ²(3) | 21.108 | innovation gate (p = 0.9999), applied to every 3-D update |
 * | gnss.time_offset_s | s | 0 | added to every GNSS time on reading: a known IMU/GNSS offset (a GNSS file in UTC where the IMU has GPS time: +18; the refusal message names the value) |
 * | gnss.time_offset_check | bool | true | estimate the IMU/GNSS time offset from the motion and refuse the flight above 0.5 s (time_offset.hpp) |
 * | gnss.columns | {our name: the file's name} | {} | column map of a GNSS CSV export (gnss_columns.hpp): keys are gnss.csv's columns |
 * | gnss.delimiter | "," ";" "\|" "tab" "space" | "," | field separator of the GNSS CSV ("space": runs of blanks) |
 * | covariance_rate_hz | Hz | 10 | covariance propagation rate (mechanization stays at the IMU rate) |
 * | store_interval_s | number | 1 | smoother epoch at least this often, s (and at every measurement epoch); 0 stores every covariance epoch |
 * | static.max_speed_mps | m/s | 0.05 | GNSS speed below which the aircraft is parked |
 * | static.min_duration_s | s | 60 | shortest static period used (ZUPT, closure) |
 * | static.zupt_sigma_mps | m/s | 0.001 | zero-velocity update σ |
 * | lines.min_speed_mps, max_track_rate_deg_s, max_vertical_speed_mps, window_s, min_duration_s, trim_s, max_track_dev_deg | | 30, 0.3, 2, 40, 120, 10, 5 | straight and level legs (line_detection.hpp) |
 * | lines.max_axis_dev_deg | ° | 3 | without a plan: a leg's track from the pattern's main or cross axis (line_classification.hpp) |
 * | lines.max_height_drop_m | m | 300 | without a plan: first/last legs this far below the survey height are departure/approach |
 * | lines.min_length_fraction | 0…1 | 0.3 | without a plan: shortest leg of a direction, fraction of the longest |
 * | lines.max_gap_s | s | 60 | pieces of one line this close in time are one pass |
 * | lines.plan | path | none | the crew's line plan (formats/line_plan.hpp: CSV end points or time windows, GeoJSON), relative to the config file's directory; the line ids are its names (line_plan_matching.hpp) |
 * | lines.plan_max_cross_track_m | m | 200 | with a plan: farthest from the planned line |
 * | lines.plan_max_heading_dev_deg | ° | 10 | with a plan: track from the line's direction (either way) |
 * | lines.plan_min_coverage | 0…1 | 0.25 | with a plan: a pass covers this much of the planned line (or window) |
 * | drift_correction | bool | false | remove the closure drift linearly from the product |
 * | tie_to_reference | bool | true | shift δg_D so the pre-flight static estimate equals its reference |
 * | hold_vertical_bias | bool | true | hold the vertical accelerometer bias at its pre-flight static value in the product (gravity_product.hpp hold_vertical_bias); false keeps the filter's prior-driven split |
 * | output.rate_hz | Hz | 1 | rate of gravity.csv |
 * | output.report_html | bool | false | always write report.html, the quality report (report_html.hpp), as `process --report` does |
 * | rtm.dem | path | — (no reduction) | DEM of the RTM reduction (GeoTIFF or ESRI ASCII grid, geographic; relative to the config file; rtm_reduction.hpp) |
 * | rtm.height_datum | "ellipsoid"/"geoid" | required with rtm.dem | what the DEM's heights are above |
 * | rtm.geoid_undulation_m | m | 0 | with "geoid": the geoid height over the area, added to the DEM's heights |
 * | rtm.fine_arcsec | ″ | 15 | resolution of the residual heights (a finer DEM is block-averaged) |
 * | rtm.reference_arcmin | ′ | 30 | width of the moving-average reference surface |
 * | rtm.density_kg_m3 | kg/m³ | 2670 | topographic density |
 * | rtm.radius_km | km | 100 | integration radius |
 * | rtm.cache | path | — | lattice cache file shared by the flights over one DEM (read if it matches, written back) |
 */
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/core/types.hpp"
#include "engine/formats/gnss_columns.hpp"
#include "engine/nav/sensor_noise.hpp"
#include "engine/processing/line_detection.hpp"
#include "engine/processing/line_plan_matching.hpp"
#include "engine/processing/rtm_reduction.hpp"
#include "engine/processing/reference_gravity.hpp"
#include "engine/calibration/lookup_table.hpp"
#include "engine/sensors/imu_error_spec.hpp"

namespace strapgrav {

/// Sensor noise as the filter models it (SI).
/**
 * @brief What a thermal calibration states it knows of the z
 *        accelerometer's bias as a function of temperature
 *        (thermal_calibration_variance.hpp), in one of two forms:
 *
 * - a fitted polynomial Σ c_k (T − ref_c)^k (thermal BSC, BSSC, 1-D
 *   model): the 1-σ of its coefficients, from the fit's residual scatter
 *   over the lab's temperatures and repetitions (thermal_fit.hpp). The bias
 *   change it leaves between two sensor temperatures is
 *   Σ δc_k ((T − ref_c)^k − (T₀ − ref_c)^k); c₀ cancels.
 * - a look-up table: its temperature layers (lookup_table.hpp,
 *   LutThermalLayers), each measured at its own time of the lab session, so
 *   that the session's in-run wander (the filter's model of the same
 *   sensor: a Gauss–Markov bias of random-walk density q_b and correlation
 *   time τ_c, steady variance q_b·τ_c/2) is in the table as a function of
 *   temperature.
 */
struct ThermalBiasUncertainty {
  double ref_c = kNaN;                   ///< T_ref of the polynomial, °C
  std::vector<double> coeff_sigmas_mps2; ///< σ(c_k), m/s²/°C^k, k = 0 … degree
  double temp_min_c = kNaN;              ///< calibrated range (the model is clamped outside), °C
  double temp_max_c = kNaN;              ///< calibrated range, °C
  LutThermalLayers table_layers;         ///< a table's layers (empty for a polynomial)
  double lab_wander_psd_mps2sq_per_hz = 0.0;  ///< q_b of the lab session's bias wander, (m/s²)²/Hz
  double lab_wander_tau_s = 0.0;              ///< its correlation time τ_c, s (0: a random walk)
  /// γ(|t_j − t_k|) between the table's layers, (m/s²)² (set_lab_wander,
  /// thermal_calibration_variance.hpp): a constant of the table, so made
  /// once, not at every product row.
  Eigen::MatrixXd lab_wander_semivariogram_mps2sq;

  /// True when the table form is used.
  [[nodiscard]] bool is_table() const { return !table_layers.empty(); }
  /// True when no calibration stated it.
  [[nodiscard]] bool empty() const { return coeff_sigmas_mps2.size() < 2 && table_layers.empty(); }
};

struct FilterImuModel {
  std::string profile = "navigation-grade";  ///< the profile the values came from
  double vrw_mps_per_rts = 0.0;              ///< accelerometer white noise, m/s/√s
  double arw_rad_per_rts = 0.0;              ///< gyro white noise, rad/√s
  double accel_bias_sigma_mps2 = 0.0;        ///< a-priori σ of accelerometer biases
  double accel_bias_rw_mps2_per_rts = 0.0;   ///< accelerometer bias random walk
  /// Correlation time of the accelerometer bias instability (the profile's
  /// Gauss–Markov τ_c, whose steady variance is q_b·τ_c/2 with q_b the
  /// random walk above), s; 0: none (a pure random walk). Only the lab
  /// session's wander in a look-up table uses it
  /// (thermal_calibration_variance.hpp): over one flight the random walk
  /// is the model.
  double accel_bias_corr_time_s = 0.0;
  double gyro_bias_sigma_radps = 0.0;        ///< a-priori σ of gyro biases
  double gyro_bias_rw_radps_per_rts = 0.0;   ///< gyro bias random walk
  /// The profile's accelerometer bias vs temperature (x, y, z): what a unit
  /// of the class drifts by, uncalibrated, as its sensor warms (the held
  /// vertical product's σ carries it, held_bias_variance.hpp).
  std::array<TemperaturePoly, 3> accel_bias_vs_temp{};
  /// Fraction of that thermal drift left in the data: 1 uncalibrated,
  /// kThermalCalibrationResidual after a temperature-dependent calibration;
  /// NaN: not configured, resolve_thermal_residual decides (1 until then).
  double accel_thermal_residual = kNaN;
  /// The thermal calibration's own uncertainty of the z bias curve; when
  /// set (resolve_thermal_calibration), the held vertical product's σ
  /// carries it instead of the fraction accel_thermal_residual of the
  /// profile's drift. Not part of the config file: it comes with the
  /// calibration document.
  ThermalBiasUncertainty accel_z_thermal_calibration;
  /// The class figure of the accelerometer triad's non-orthogonality, rad:
  /// with the profile's off-diagonal terms independent of RMS σ_m, the
  /// symmetric parts m_xz + m_zx and m_yz + m_zy have σ √2·σ_m
  /// (navigation-grade 10.0″). What an uncalibrated triad is taken to carry
  /// (cross_coupling_variance.hpp).
  double accel_cross_coupling_class_rad = 0.0;
  /// 1-σ of the z axis's non-orthogonality to x and to y left in the data
  /// (m_xz + m_zx, m_yz + m_zy), rad; NaN: not configured,
  /// resolve_cross_coupling_sigma decides (the class figure until then).
  double accel_cross_coupling_sigma_rad = kNaN;
};

/**
 * @brief What a thermal calibration leaves of the thermal drift, as a
 *        fraction: the reference campaign's closures (METHODS.md, Chile 2013,
 *        Z accelerometer without / with thermal correction) fell from
 *        22.0 to 1.74 mGal RMS.
 */
inline constexpr double kThermalCalibrationResidual = 1.74 / 22.0;

/**
 * @brief Sets an unconfigured imu.accel_thermal_residual from what the run
 *        applies: kThermalCalibrationResidual when a temperature-dependent
 *        calibration (thermal model or look-up table) corrects the samples,
 *        else 1. A configured value is kept.
 */
void resolve_thermal_residual(FilterImuModel& m, bool thermally_calibrated);

/**
 * @brief Takes the thermal calibration's own uncertainty of the z bias
 *        curve (thermal_calibration_uncertainty()) for the held product's σ,
 *        unless imu.accel_thermal_residual is configured (a configured
 *        fraction is kept). Call before resolve_thermal_residual, which then
 *        leaves the fraction unset.
 */
void resolve_thermal_calibration(FilterImuModel& m, const ThermalBiasUncertainty& u);

/// The residual in effect (1 while unresolved).
[[nodiscard]] double thermal_residual(const FilterImuModel& m);

/**
 * @brief Sets an unconfigured imu.accel_cross_coupling_sigma_rad from what
 *        the run applies: the σ a calibration estimated the z axis's
 *        non-orthogonality with (calibrated_sigma_rad: finite when the
 *        calibration estimates it, calibration_cross_coupling_sigma_rad()),
 *        else the class figure. A configured value is kept.
 */
void resolve_cross_coupling_sigma(FilterImuModel& m, double calibrated_sigma_rad);

/// The cross-coupling σ in effect, rad (the class figure while unresolved).
[[nodiscard]] double cross_coupling_sigma_rad(const FilterImuModel& m);

/// Everything `process` is configured by.
struct ProcessingConfig {
  std::vector<double> lever_arm_m{0.0, 0.0, 0.0};  ///< IMU → antenna, body FRD
  FilterImuModel imu;                               ///< sensor noise
  double filter_length_s = 120.0;                   ///< product low-pass length
  bool raw = false;                                 ///< unfiltered product
  std::vector<ReferenceGravity> reference;          ///< parking-position gravity
  double reference_sigma_mgal = 0.1;                ///< σ of the references
  std::vector<double> gravity_sigma_mgal{30.0, 30.0, 30.0};   ///< a-priori σ of δg
  std::vector<double> gravity_correlation_km{5.0, 5.0, 5.0};  ///< GM3 correlation distance
  double gravity_near_ground_band_m = 1000.0;        ///< near-ground process band (0: off)
  double gravity_near_ground_correlation_km = 1.0;  ///< near-ground correlation distance
  std::vector<double> gnss_sigma_pos_m{0.02, 0.02, 0.04};     ///< default position σ
  std::vector<double> gnss_sigma_vel_mps{0.01, 0.01, 0.02};   ///< default velocity σ
  bool use_gnss_velocity = true;                    ///< velocity updates
  double gate_chi2 = 21.108;                        ///< innovation gate, χ² with 3 dof
  double gnss_time_offset_s = 0.0;                  ///< added to the GNSS times on reading, s
  bool gnss_time_offset_check = true;               ///< refuse an estimated IMU/GNSS offset > 0.5 s
  GnssCsvLayout gnss_csv;                           ///< column names and separator of the GNSS CSV
  double covariance_rate_hz = 10.0;                 ///< covariance propagation rate
  double store_interval_s = 1.0;                    ///< smoother storage interval, s (0: every covariance epoch)
  double static_max_speed_mps = 0.05;               ///< parked threshold
  double static_min_duration_s = 60.0;              ///< shortest static period
  double zupt_sigma_mps = 0.001;                    ///< ZUPT σ
  LineDetectionConfig lines;                        ///< line detection and classification
  LinePlanConfig line_plan;                         ///< the crew's line plan (lines.plan*)
  bool drift_correction = false;                    ///< linear drift removal
  bool tie_to_reference = true;                     ///< level tie to the pre-flight reference
  bool hold_vertical_bias = true;                   ///< vertical bias held at its pre-flight value
  double output_rate_hz = 1.0;                      ///< gravity.csv rate
  bool output_report_html = false;                  ///< always write report.html (output.report_html)
  RtmConfig rtm;                                    ///< the RTM reduction (rtm.*; dem empty: none)
};

/**
 * @brief Parses a config (strict); InputError names the field ("config.filter.length_s: …").
 * @param base_dir directory a relative lines.plan is read from (the config
 *        file's); empty: as given (the working directory). The plan is read
 *        here, so that a bad plan stops the run before anything is written.
 */
[[nodiscard]] ProcessingConfig processing_config_from_json(const nlohmann::json& j, const std::string& base_dir = "");

/// Reads a config file (comments allowed); errors name the file; a relative lines.plan is read from its directory.
[[nodiscard]] ProcessingConfig read_processing_config(const std::string& path);

/// The defaults (no config file).
[[nodiscard]] ProcessingConfig default_processing_config();

/// The filter's sensor model of a named IMU profile.
[[nodiscard]] FilterImuModel filter_imu_model(const std::string& profile);

/**
 * @brief The error model's sensor noise of a filter IMU model: white noise,
 *        and the biases as random constants of the a-priori σ plus their
 *        random walk. With filter_imu_model, the one way from a sensor
 *        profile (sensors/imu_error_model.hpp) to a SensorNoise.
 */
[[nodiscard]] SensorNoise filter_sensor_noise(const FilterImuModel& m);

/// The config as JSON (echoed in the report).
[[nodiscard]] nlohmann::json to_json(const ProcessingConfig& c);

}  // namespace strapgrav
