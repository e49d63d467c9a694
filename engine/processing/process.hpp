/**
 * @file process.hpp
 * @brief `strapgrav process`: one flight's IMU and GNSS recordings to the
 *        gravity product, lines and errors of closure.
 *
 * Stages: load and check the files (flight_data.hpp); check that IMU and
 * GNSS agree in time (time_offset.hpp: refused above 0.5 s); correct the IMU with a
 * calibration when given; find the parked periods from the GNSS speed; align
 * on the first static period (levelling and gyrocompassing) or, without one,
 * in motion from the GNSS track; run the closed-loop 24-state EKF with GNSS
 * position/velocity updates and zero-velocity updates on the parked periods
 * (kalman_filter.hpp); RTS-smooth the whole flight; build the products
 * (gravity_product.hpp). The files of a run: process_outputs.hpp.
 */
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/core/time_interval.hpp"
#include "engine/processing/product_warnings.hpp"
#include "engine/processing/flight_data.hpp"
#include "engine/processing/gravity_product.hpp"
#include "engine/estimation/filter_statistics.hpp"
#include "engine/estimation/gravity_filter.hpp"
#include "engine/estimation/measurement.hpp"
#include "engine/processing/processing_config.hpp"
#include "engine/processing/time_offset.hpp"

namespace strapgrav {

/// Optional per-sample IMU correction (a calibration), applied before
/// mechanization; gets the sample and the current roll and pitch (rad).
using ImuCorrection = std::function<void(ImuSample&, double roll_rad, double pitch_rad)>;

/// Progress callback: stage name and fraction of the whole run.
using ProcessProgress = std::function<void(const std::string& stage, double fraction)>;

/// Everything a processing run produced.
struct ProcessResult {
  nlohmann::json rtm;                          ///< the RTM reduction applied (null: none; report.json "rtm")
  std::vector<Eigen::Vector3d> rtm_mgal;      ///< the RTM effect restored at each product row, NED, mGal (rtm.csv; empty: none)
  GravityProducts products;                    ///< gravity.csv, lines.json, closure.json
  std::vector<TimeInterval> statics;          ///< parked periods found
  FilterStatistics statistics;                  ///< filter counters
  std::vector<RejectedMeasurement> rejected;    ///< gated-out measurements
  std::vector<InnovationRecord> innovations;    ///< every GNSS position update (report.html)
  std::string alignment;                        ///< how the initial attitude was found
  bool reference_used = false;                  ///< a reference fixed the pre-flight gravity
  std::vector<SmoothedEpoch> epochs;            ///< the smoothed epochs the products were built from
  double imu_rate_hz = 0;                       ///< nominal IMU rate
  std::size_t imu_samples = 0;                  ///< samples processed
  std::size_t gnss_fixes = 0;                   ///< fixes used
  double start_s = 0, end_s = 0;                ///< processed span, GPS s
  /// The IMU/GNSS time offset estimated on the data as processed (after
  /// time_offset_applied_s); not estimated when the config's
  /// gnss.time_offset_check is off (note says so).
  TimeOffsetEstimate time_offset;
  /// What the product's checks against its own σ found (product_warnings.hpp):
  /// report.json "warnings", closure.json the closure's, stderr of `process`.
  std::vector<ProductWarning> warnings;
  double time_offset_applied_s = 0;             ///< gnss.time_offset_s applied on reading, s
  double time_offset_cost_s = 0;                ///< wall time of the estimate, s
  /// CPU-independent wall time of each stage, s (where the time goes).
  struct StageTimes {
    double alignment_s = 0;  ///< static periods, alignment, filter set-up
    double filter_s = 0;     ///< forward pass: mechanization, covariance, updates
    double smoother_s = 0;   ///< backward pass with the product's σ
    double products_s = 0;   ///< low-pass, lines, closure
  } times;
};

/// Maps the processing config onto the filter's configuration.
[[nodiscard]] GravityFilterConfig gravity_filter_config(const ProcessingConfig& c, double imu_dt_s);

/**
 * @brief Processes one flight.
 * @throws InputError on data the processing cannot use (with context),
 *         and on an absurd product (check_product_bounds)
 */
[[nodiscard]] ProcessResult process_flight(const FlightData& data, const ProcessingConfig& config,
                                           const ImuCorrection& correction = {},
                                           const ProcessProgress& progress = {});

}  // namespace strapgrav
