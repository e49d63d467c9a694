/**
 * @file calibration.hpp
 * @brief The calibration document (versioned JSON) and its application to
 *        IMU samples: one entry point for every method (BSC, BSSC, thermal,
 *        look-up table).
 *
 * Document (format_version 1; unknown keys are errors, a newer version is
 * refused with a message):
 * ```
 * {"format": "strapgrav-calibration", "format_version": 1,
 *  "method": "bsc" | "bssc" | "thermal" | "lut",
 *  "imu_serial": "SIM-0001",
 *  "temperature_range_c": [min, max],     // sensor temperatures covered (null: unknown)
 *  "created_utc": "2024-05-01T12:00:00Z", "software": "strapgrav 0.1.0",
 *  "source": {...},                        // free-form provenance: inputs, intervals, gravity, latitude
 *  "bsc": {...}                            // method bsc/bssc: calibration_bsc.hpp to_json(BscResult)
 *  "thermal": {...}                        // method thermal: thermal_document.hpp (bsc, bssc or zbias model)
 *  "lut": {...}}                           // method lut: lut_document.hpp
 * ```
 * Units in the document: µg, ppm, arcsec, °/h, °C, degrees for roll and
 * pitch; SI everywhere in the code.
 *
 * Application (per sample, in place, before mechanization): the
 * accelerometer model gives the true specific force from the measured one,
 * Δv ← A⁻¹(Δv − b·Δt) (BSC/BSSC, thermal BSC/BSSC at the sample's
 * temperature), Δv_z ← Δv_z − e_z(T)·Δt (thermal zbias), Δv ← Δv − e(T, R,
 * P, S)·Δt (look-up table); Δθ ← Δθ − b_g·Δt where the gyro biases were
 * found observable (or a gyro table was built). The sample interval Δt is a
 * parameter because the biases are rates while the sample holds increments.
 * Outside the calibrated ranges the edge values are used and the returned
 * CorrectionFlag bits say so (correction_flags.hpp).
 */
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "engine/calibration/calibration_bsc.hpp"
#include "engine/calibration/calibration_thermal.hpp"
#include "engine/calibration/correction_flags.hpp"
#include "engine/calibration/lookup_table.hpp"

namespace strapgrav {

/// Value of the "format" key.
inline constexpr const char* kCalibrationFormat = "strapgrav-calibration";
/// The document version this build writes and the newest it reads.
inline constexpr int kCalibrationFormatVersion = 1;

/// Calibration methods.
enum class CalibrationMethod { Bsc, Bssc, Thermal, Lut };

/// "bsc", "bssc", "thermal", "lut".
[[nodiscard]] std::string to_string(CalibrationMethod m);
/// Parses a method name. @throws InputError
[[nodiscard]] CalibrationMethod calibration_method_from_string(const std::string& s);

/// A calibration: what it is, for which IMU, and its parameters.
struct CalibrationDocument {
  CalibrationMethod method = CalibrationMethod::Bsc;  ///< method
  std::string imu_serial;           ///< IMU serial number
  double temp_min_c = kNaN;         ///< lowest sensor temperature covered, °C
  double temp_max_c = kNaN;         ///< highest sensor temperature covered, °C
  std::string created_utc;          ///< creation time, ISO 8601 UTC
  std::string software = "strapgrav";  ///< writer
  nlohmann::json source = nlohmann::json::object();  ///< provenance (free-form)
  std::optional<BscResult> bsc;              ///< method bsc, bssc
  std::optional<ThermalCalibration> thermal; ///< method thermal
  std::optional<LookupTable> lut;            ///< method lut
};

/// The document as JSON. @throws InputError when the method's payload is missing
[[nodiscard]] nlohmann::json to_json(const CalibrationDocument& d);
/// Parses a document (strict, version-checked). @throws InputError naming the field
[[nodiscard]] CalibrationDocument calibration_from_json(const nlohmann::json& j);
/// Reads a calibration file. @throws InputError naming the file and field
[[nodiscard]] CalibrationDocument read_calibration(const std::string& path);
/// Writes a calibration file (pretty-printed, full precision).
void write_calibration(const CalibrationDocument& d, const std::string& path);

/**
 * @brief Corrects one IMU sample in place (Δv, and Δθ where calibrated).
 * @param roll_rad, pitch_rad  attitude of the sample (used by TRP/TPS/TRS tables only)
 * @param dt_s  the sample's interval (> 0)
 * @return CorrectionFlag bits (0: corrected within the calibrated ranges)
 */
unsigned apply(const CalibrationDocument& d, ImuSample& s, double roll_rad, double pitch_rad, double dt_s);

/**
 * @brief Corrects a stream of samples: the interval of each sample from the
 *        previous time stamp, counts of the flagged samples.
 */
class ImuCorrector {
 public:
  /// @param d the calibration (must outlive the corrector); @param first_dt_s interval of the first sample
  ImuCorrector(const CalibrationDocument& d, double first_dt_s);
  /// Corrects the next sample in place; returns its flags.
  /// @throws InputError when the time does not increase
  unsigned correct(ImuSample& s, double roll_rad, double pitch_rad);
  /// Starts a new stream: the next sample gets the first interval again and
  /// the counters restart from zero.
  void restart();
  /// Time stamp of the last sample corrected (NaN before the first), GPS s.
  [[nodiscard]] double last_time_s() const { return last_t_; }
  /// Samples corrected.
  [[nodiscard]] long samples() const { return samples_; }
  /// Samples with the given CorrectionFlag bit set.
  [[nodiscard]] long flagged(CorrectionFlag bit) const;

 private:
  const CalibrationDocument& d_;
  double first_dt_s_;
  double last_t_ = kNaN;
  long samples_ = 0;
  long counts_[5] = {0, 0, 0, 0, 0};
};

/// Which roll and pitch index the attitude axes of a look-up table (TRP,
/// TPS, TRS) when a calibration corrects flight data.
enum class TableAttitude {
  /// The apparent (level) attitude of the sensed specific force, averaged
  /// over the last second, updated every 0.1 s (level_attitude()): the pose whose gravity
  /// reaction points along the sensed specific force, i.e. the table's
  /// error as a function of the specific-force direction in the body. In a
  /// coordinated turn the specific force stays along body z, and so does
  /// the pose looked up.
  SpecificForce,
  /// The navigation roll and pitch handed over by the processing.
  Navigation,
};

/**
 * @brief A calibration packaged as process_flight's per-sample hook
 *        (engine/processing/process.hpp ImuCorrection: sample, roll, pitch).
 *
 * process_flight corrects the samples of the alignment period first and
 * then the whole flight from its first sample; a time stamp that does not
 * increase therefore starts a new stream (ImuCorrector::restart), so that
 * the counters describe the last pass (the whole flight) and the interval
 * of every sample comes from its time stamps (the first: nominal_dt_s).
 */
struct CalibrationHook {
  std::shared_ptr<const CalibrationDocument> doc;   ///< the calibration applied
  std::shared_ptr<ImuCorrector> corrector;          ///< its state and flag counters
  /// The hook: corrects one sample in place at the given roll and pitch (rad).
  std::function<void(ImuSample&, double roll_rad, double pitch_rad)> correct;
};

/**
 * @brief Builds the hook for a calibration.
 * @param nominal_dt_s IMU interval (> 0)
 * @param attitude     roll and pitch of the table look-up (unused by BSC/BSSC/thermal models)
 * @throws InputError
 */
[[nodiscard]] CalibrationHook make_calibration_hook(CalibrationDocument doc, double nominal_dt_s,
                                                    TableAttitude attitude = TableAttitude::SpecificForce);

/// What report.json records of an applied calibration: method (thermal:
/// with its model), IMU serial, temperature range, creation time, samples
/// corrected and the counts of each CorrectionFlag over the flight.
[[nodiscard]] nlohmann::json calibration_summary(const CalibrationHook& h);

/// Roll and pitch of a static (or unaccelerated) body from its specific
/// force f (FRD, at rest f = C_n^b·(0, 0, −g)): roll = atan2(−f_y, −f_z),
/// pitch = atan2(f_x, √(f_y² + f_z²)).
[[nodiscard]] std::array<double, 2> level_attitude(const Eigen::Vector3d& f_mps2);

}  // namespace strapgrav
