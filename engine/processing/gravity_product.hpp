/**
 * @file gravity_product.hpp
 * @brief From the smoother's output to the products of DESIGN.md: the
 *        filtered gravity product (gravity.csv), the survey lines
 *        (lines.json) and the errors of closure (closure.json).
 */
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/processing/line_detection.hpp"
#include "engine/estimation/lowpass_variance.hpp"
#include "engine/processing/processing_config.hpp"
#include "engine/core/time_interval.hpp"
#include "engine/core/types.hpp"

namespace strapgrav {

/// One smoothed epoch, as the product is built from it.
struct SmoothedEpoch {
  NavState nav;                                         ///< smoothed navigation state
  Eigen::Vector3d dg_mps2 = Eigen::Vector3d::Zero();     ///< smoothed δg N, E, D
  Eigen::Vector3d sdg_mps2 = Eigen::Vector3d::Zero();    ///< its 1-σ
  Eigen::Vector3d accel_bias_mps2 = Eigen::Vector3d::Zero();  ///< smoothed b_a
  double temp_c = kNaN;                                 ///< sensor temperature (NaN if unknown)
};

/// One row of gravity.csv.
struct ProductRow {
  double time_s;             ///< GPS s
  double lat_deg, lon_deg;   ///< position
  double h_m;                ///< ellipsoidal height
  std::string line;          ///< line id, empty off the lines
  Eigen::Vector3d dg_mgal;   ///< δg N, E, D (filtered unless raw)
  Eigen::Vector3d sdg_mgal;  ///< 1-σ
};

/// Summary of one line (lines.json).
struct LineSummary {
  std::string id;                      ///< "L1", …
  double t_start_s, t_end_s;           ///< GPS s
  double lat0_deg, lon0_deg, lat1_deg, lon1_deg;  ///< start and end
  double heading_deg;                  ///< mean track
  double length_km;                    ///< along-track length
  double mean_h_m;                     ///< mean height
  Eigen::Vector3d mean_mgal, rms_mgal; ///< mean and RMS of the product
  Eigen::Vector3d mean_sigma_mgal;     ///< mean σ
};

/// The static estimate at one parking period.
struct StaticEstimate {
  double t0_s = 0, t1_s = 0;   ///< the period
  double estimate_mgal = 0;    ///< mean smoothed δg_down over the period
  double reference_mgal = 0;   ///< reference δg_down for the position
  double dgd_mgal = 0;         ///< estimate − reference
  double lat_deg = kNaN, lon_deg = kNaN;  ///< mean position over the period
};

/// Errors of closure (closure.json).
struct Closure {
  bool valid = false;          ///< both periods and references available
  StaticEstimate pre, post;    ///< the two parking periods
  double closure_mgal = 0;     ///< post − pre
  double duration_h = 0;       ///< between the mid-times of the two periods
  double drift_mgal_per_h = 0; ///< closure / duration
  /// No reference gravity, but both periods at one parking position (within
  /// 1 km): the closure is the change of the estimate itself (the unknown
  /// reference cancels) and pre/post dgd_mgal stay NaN.
  bool relative = false;
  double sensor_temp_min_c = kNaN, sensor_temp_max_c = kNaN;  ///< over the flight
  std::string note;            ///< why not valid
};

/// The products of one flight.
struct GravityProducts {
  std::vector<ProductRow> rows;       ///< gravity.csv
  std::vector<LineSummary> lines;     ///< lines.json
  Closure closure;                    ///< closure.json
};

/**
 * @brief Detects parked periods from the GNSS speed (below max_speed_mps for
 *        at least min_duration_s).
 */
[[nodiscard]] std::vector<TimeInterval> detect_static_periods(const std::vector<GnssFix>& gnss,
                                                                double max_speed_mps,
                                                                double min_duration_s);

/// The reference that applies to a position: the nearest within 1 km, or
/// nullptr when none does.
[[nodiscard]] const ReferenceGravity* reference_for(const std::vector<ReferenceGravity>& refs,
                                                    double lat_deg, double lon_deg);

/**
 * @brief The smoothed epochs with the vertical accelerometer bias held at
 *        its pre-flight value: δg_D ← δĝ_D − ((C_b^n b̂)_D − b̄₀), b̄₀ the
 *        mean of (C_b^n b̂)_D over the first static period (the first epoch
 *        without one). The sum the measurements determine is unchanged; the
 *        in-flight split between b_z and δg_D, which only the priors make,
 *        is undone (see ProcessingConfig::hold_vertical_bias).
 */
[[nodiscard]] std::vector<SmoothedEpoch> hold_vertical_bias(const std::vector<SmoothedEpoch>& epochs,
                                                            const std::vector<TimeInterval>& statics);

/**
 * @brief Builds the products: low-passes δg (zero-phase Gaussian of the
 *        config's length, static periods cut out) at the output grid (whole
 *        multiples of 1/output.rate_hz), interpolates the positions, detects
 *        the lines, computes the closure at the first and last static
 *        periods, ties the down component to the pre-flight reference
 *        (tie_to_reference) and, if the config asks, removes the closure
 *        drift linearly in time. With hold_vertical_bias the vertical σ
 *        adds the bias change since the pre-flight period under the
 *        filter's random-walk bias model (a Brownian bridge between the two
 *        periods when the drift correction is on).
 * @param epochs  smoothed epochs in time order (any spacing)
 * @param statics parked periods
 * @param lowpassed_sigma σ of the low-passed product from the smoother's
 *        cross-covariances (lowpass_variance.hpp); empty: the conservative
 *        low-pass of σ (full correlation within the kernel)
 */
[[nodiscard]] GravityProducts build_products(const std::vector<SmoothedEpoch>& epochs,
                                             const std::vector<TimeInterval>& statics,
                                             const ProcessingConfig& config,
                                             const std::vector<LowpassSigmaSample>& lowpassed_sigma = {});

/// Writes gravity.csv.
void write_gravity_csv(const std::vector<ProductRow>& rows, const std::string& path);
/// Reads gravity.csv (as written by write_gravity_csv). @throws InputError with file:line
[[nodiscard]] std::vector<ProductRow> read_gravity_csv(const std::string& path);
/// closure.json content.
[[nodiscard]] nlohmann::json to_json(const Closure& c);
/// lines.json content.
[[nodiscard]] nlohmann::json to_json(const std::vector<LineSummary>& lines);

}  // namespace strapgrav
