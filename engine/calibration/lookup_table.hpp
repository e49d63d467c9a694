/**
 * @file lookup_table.hpp
 * @brief Sample-based calibration (METHODS.md, "Thermal calibration", steps
 *        1–5): a look-up table of the error of each sensor triad over a
 *        sample space, built from lab measurements (measured − true), with
 *        the deflection of the vertical estimated from extra horizontal
 *        poses; regridded, Gaussian-smoothed and interpolated multilinearly.
 *
 * (1) Sample spaces (T temperature, S the sensor's own reading, R roll,
 * P pitch): T, TS, TRP, TPS, TRS. Without S the table holds the 3-D error
 * vector of the accelerometer triad at each node (one grid, 3 components);
 * with S each accelerometer has its own grid whose S axis is its own
 * reading (m/s²). The gyro table (optional) uses the same space without S
 * (a static lab cannot sample gyro readings beyond the earth rate).
 *
 * (2)–(3) The samples: engine/calibration/pose_average.hpp, the deflection
 * of the vertical they need: engine/calibration/deflection_estimate.hpp.
 * (4) Building the table: engine/calibration/lut_build.hpp. The document
 * payload: engine/calibration/lut_document.hpp.
 *
 * (5) Correction anywhere: multilinear interpolation of the error e at
 * (T, R, P, S); Δv −= e·Δt (Δθ likewise with the gyro table). Outside the
 * grid every coordinate is clamped to the edge (the edge value is used, no
 * extrapolation) and the sample is flagged (CorrectionFlag bits, see
 * correction_flags.hpp); a missing temperature uses the middle of the range and
 * is flagged.
 */
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "engine/calibration/deflection_estimate.hpp"
#include "engine/calibration/lut_grid.hpp"
#include "engine/core/types.hpp"
#include "engine/core/units.hpp"

namespace strapgrav {

/// Grid step, optional range and smoothing of one sample-space axis.
struct LutAxisOptions {
  double step = 1.0;            ///< requested node spacing (axis units, rad for R/P)
  double min = kNaN;            ///< range start (NaN: from the samples)
  double max = kNaN;            ///< range end (NaN: from the samples)
  double smooth_sigma = 0.0;    ///< Gaussian σ of the smoothing (0 = none)
};

/// Options of build_lut().
struct LutOptions {
  SampleSpace space = SampleSpace::TRP;  ///< sample space
  /// Temperature, °C: 2 °C nodes, smoothed by a local-quadratic fit of
  /// σ 6 °C (lut_build.hpp). Why smooth: a lab session steps through its
  /// set points over days, and the in-run bias wander between them lands in
  /// the table as wiggles along T (METHODS.md's 64-h session: set points
  /// 3.8 °C and about 4.3 h apart, the navigation-grade wander τ_c 8 h:
  /// ±1 µg). σ 6 °C spans about three set points either side; the
  /// local-quadratic fit passes quadratics and a cubic's slope
  /// (tests/unit/calibration/test_calibration_lut.cpp).
  LutAxisOptions t{2.0, kNaN, kNaN, 6.0};
  LutAxisOptions r{5.0 * M_PI / 180.0, kNaN, kNaN, 5.0 * M_PI / 180.0};   ///< roll, rad
  LutAxisOptions p{6.0 * M_PI / 180.0, kNaN, kNaN, 3.0 * M_PI / 180.0};   ///< pitch, rad
  LutAxisOptions s{0.05 * kG0_mps2, kNaN, kNaN, 0.05 * kG0_mps2};        ///< sensor reading, m/s²
  bool gyro = false;               ///< also build the gyro table
  bool estimate_deflection = true; ///< false: assume ξ = η = 0
  double gravity_mps2 = kNaN;      ///< local scalar gravity (required)
  double latitude_rad = kNaN;      ///< site latitude (required for the gyro table)
  double guard_s = 1.0;            ///< dropped at both ends of each hold, s
  double regrid_bandwidth = 0.35;  ///< regrid kernel h / max(sample spacing, step)
};

/**
 * @brief Where and when the lab session measured the table's temperature
 *        dependence, and how the table's value at each temperature node is
 *        made of those measurements: one layer per oven set point (the holds
 *        of one `temp_index`). A lab session steps through its set points
 *        over days, so the in-run bias wander of the hours between them is
 *        in the table as a function of temperature; with the layers' times
 *        the processing states it (thermal_calibration_variance.hpp).
 *
 * `level_z_weights(n, j)` is ∂(level z value at node n)/∂(value of layer
 * j): the table is linear in the sample errors (regrid, fill and smoothing
 * are), so the weights are the table built from layer j's indicator,
 * evaluated level (R = P = 0, S = −g); each row sums to 1.
 */
struct LutThermalLayers {
  std::vector<double> temp_c;            ///< mean sensor temperature of each layer's holds, °C
  std::vector<double> time_s;            ///< mean time of its holds (the lab's clock), s
  std::vector<double> white_sigma_mps2;  ///< σ of its level z value from the holds' scatter (fit RMS / √holds near level)
  std::vector<double> node_temp_c;       ///< the z table's temperature nodes, °C
  Eigen::MatrixXd level_z_weights;       ///< nodes × layers (see above)

  /// True when the table carries no layers (a document from before, or no temperature axis).
  [[nodiscard]] bool empty() const { return temp_c.empty() || node_temp_c.empty(); }
  /// The weights of the layers in the level z value at temp_c (linear between nodes, clamped to the range).
  [[nodiscard]] Eigen::VectorXd weights_at(double at_c) const;
};

/**
 * @brief The sample-based calibration: error tables of the accelerometers
 *        (and optionally the gyros) over a sample space.
 */
class LookupTable {
 public:
  SampleSpace space = SampleSpace::TRP;  ///< sample space
  std::vector<RegularGrid> accel;  ///< 1 grid × 3 components (no S) or 3 grids × 1 (S spaces), m/s²
  std::vector<RegularGrid> gyro;   ///< empty, or 1 grid × 3 components (space without S), rad/s
  DeflectionEstimate deflection;   ///< the deflection used for the true specific force
  LutOptions options;              ///< options it was built with
  int samples = 0;                 ///< holds used
  Eigen::Vector3d fit_rms_mps2 = Eigen::Vector3d::Constant(kNaN);  ///< RMS of table − sample error, accel
  double temp_min_c = kNaN;        ///< temperature axis range: first node
  double temp_max_c = kNaN;        ///< temperature axis range: last node
  LutThermalLayers layers;         ///< the lab's temperature layers (empty when unknown)

  /**
   * @brief The accelerometer error e (measured − true) at (T, R, P) for the
   *        reading f (used by S spaces), m/s².
   * @return clamping flags (CorrectionFlag bits, correction_flags.hpp)
   */
  unsigned accel_error(double temp_c, double roll_rad, double pitch_rad, const Eigen::Vector3d& f_mps2,
                       Eigen::Vector3d& e_mps2) const;
  /// The gyro error at (T, R, P), rad/s (zero without a gyro table); flags as accel_error().
  unsigned gyro_error(double temp_c, double roll_rad, double pitch_rad, Eigen::Vector3d& e_radps) const;
  /// Corrects one sample in place (Δv −= e·Δt, Δθ likewise); returns the flags.
  unsigned correct(ImuSample& s, double roll_rad, double pitch_rad, double dt_s) const;
};

}  // namespace strapgrav
