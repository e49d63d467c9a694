/**
 * @file calibration_lut.hpp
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
 * (2)–(3) Samples and their errors. Every hold of the pose log (poses.csv)
 * is averaged over its window minus a guard (engine/static_detection.hpp:
 * whole blocks, the whole hold); the true specific force of a hold with
 * attitude C_b^n (roll, pitch, yaw from the table angles) is
 * f = C_n^b·g·(ξ, η, −1)ᵀ/√(1 + ξ² + η²), which needs the deflection
 * (ξ, η) (1″ ≈ 4.8 µg on the horizontal sensors). It is estimated by least
 * squares from the horizontal ("level") poses — upright at the table azimuth
 * and turned by 180°, and upside down about either table axis — with, per
 * temperature and repetition, a bias b and an up/down term c (the
 * cross-coupling of the vertical reading) on each horizontal sensor:
 *
 *   f̄_{p,h} = b_h + c_h·σ_p + [C_n^b,p · g(ξ, η, −1)ᵀ/n]_h,   h ∈ {x, y},
 *
 * σ_p = +1 upright, −1 upside down (c only where both occur); turning by
 * 180° flips the deflection terms and not the biases, which separates them.
 * The true rate is C_n^b·ω_ie^n. Error = measured − true, per triad.
 *
 * (4) Regridding and smoothing. The grid spans the samples (or given
 * ranges) with the given steps (shrunk so that nodes fall on both ends).
 * Regrid: at each node a local-linear kernel regression of the samples
 * (Gaussian kernel of bandwidth h_k = regrid_bandwidth × max(sample
 * spacing, step) per axis, truncated at 4 h, a tiny ridge on the gradient)
 * — exact for linear variations, at the edges too, and close to
 * interpolation between the temperature layers. Nodes with no sample within
 * the kernel are "uncovered" and take the value of the nearest covered
 * node. Smooth: a separable Gaussian low-pass of σ_k (axis units; 0 = none),
 * along each axis a Gaussian-weighted local-linear fit at every node: in
 * the interior exactly the Gaussian convolution, and at the edges free of
 * the bias a truncated, renormalised kernel gives to trends, so that linear
 * (multilinear) variations pass unchanged up to the boundary (Fan & Gijbels,
 * "Local Polynomial Modelling and Its Applications", 1996, ch. 3).
 *
 * (5) Correction anywhere: multilinear interpolation of the error e at
 * (T, R, P, S); Δv −= e·Δt (Δθ likewise with the gyro table). Outside the
 * grid every coordinate is clamped to the edge (the edge value is used, no
 * extrapolation) and the sample is flagged (CorrectionFlag bits, see
 * calibration_bsc.hpp); a missing temperature uses the middle of the range and
 * is flagged.
 */
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/calibration/calibration_bsc.hpp"
#include "engine/core/units.hpp"
#include "engine/formats/json_reader.hpp"
#include "engine/calibration/pose_log.hpp"
#include "engine/calibration/static_detection.hpp"

namespace strapgrav {

/// The sample spaces of METHODS.md.
enum class SampleSpace { T, TS, TRP, TPS, TRS };

/// "T", "TS", "TRP", "TPS", "TRS".
[[nodiscard]] std::string to_string(SampleSpace s);
/// Parses a sample-space name. @throws InputError
[[nodiscard]] SampleSpace sample_space_from_string(const std::string& s);
/// The axis letters of a space, e.g. "TRP".
[[nodiscard]] std::string sample_space_axes(SampleSpace s, bool with_reading);

/// One regular axis: nodes min + i·step, i = 0 … count − 1.
struct GridAxis {
  char name = 'T';    ///< 'T' (°C), 'R', 'P' (rad inside the code, deg in JSON), 'S' (m/s²)
  double min = 0.0;   ///< first node
  double step = 1.0;  ///< node spacing (> 0)
  int count = 1;      ///< nodes (≥ 1)
  /// Last node.
  [[nodiscard]] double max() const { return min + step * (count - 1); }
};

/**
 * @brief A regular grid of 1–3 dimensions with `components` values per node
 *        (node index i0 + n0·(i1 + n1·i2), components innermost).
 */
class RegularGrid {
 public:
  RegularGrid() = default;
  /// @throws InputError for 0 or > 3 axes, a count < 1 or a step ≤ 0
  RegularGrid(std::vector<GridAxis> axes, int components);

  /// The axes.
  [[nodiscard]] const std::vector<GridAxis>& axes() const { return axes_; }
  /// Values per node.
  [[nodiscard]] int components() const { return comps_; }
  /// Number of nodes.
  [[nodiscard]] std::size_t nodes() const { return nodes_; }
  /// Linear node index of per-axis indices.
  [[nodiscard]] std::size_t node_index(const std::array<int, 3>& idx) const;
  /// Per-axis indices of a node.
  [[nodiscard]] std::array<int, 3> node_indices(std::size_t node) const;
  /// Coordinate of a node along axis k.
  [[nodiscard]] double coordinate(std::size_t node, int k) const;

  /**
   * @brief Multilinear interpolation at x (one coordinate per axis); each
   *        coordinate outside its axis is clamped to the edge.
   * @param out receives `components` values
   * @return bit k set when coordinate k was clamped; bit 7 when a corner
   *         node used is not covered (filled)
   */
  unsigned interpolate(const double* x, double* out) const;

  /// Node values (nodes × components).
  std::vector<double> values;
  /// Per node: 1 when samples were within the regrid kernel, 0 when filled.
  std::vector<std::uint8_t> covered;

 private:
  /// interpolate() for 3 axes and 3 components (the TRP table), unrolled.
  unsigned interpolate3(const double* x, double* out) const;

  std::vector<GridAxis> axes_;
  int comps_ = 1;
  std::size_t nodes_ = 0;
  std::array<std::size_t, 3> stride_{};
};

/// One hold of the pose log with its measured average.
struct PoseAverage {
  LabHold hold;       ///< the pose log row (times, attitude, set, temperature group)
  StaticAverage avg;  ///< the measured average over the hold window
};

/**
 * @brief Averages every hold of the pose log (except "settle") over
 *        [t_start + guard, t_end − guard] from a finished detector.
 * @throws InputError when a hold has no data (the IMU file does not cover it)
 */
[[nodiscard]] std::vector<PoseAverage> average_holds(const StaticIntervalDetector& det,
                                                     const std::vector<LabHold>& holds, double guard_s);

/// Result of the deflection adjustment.
struct DeflectionEstimate {
  bool estimated = false;      ///< false: assumed zero
  double xi_rad = 0.0;         ///< ξ, north–south component
  double eta_rad = 0.0;        ///< η, east–west component
  double sigma_xi_rad = kNaN;  ///< 1-σ
  double sigma_eta_rad = kNaN; ///< 1-σ
  int level_poses = 0;         ///< horizontal poses used
  int groups = 0;              ///< temperature/repetition groups (bias sets)
  double rms_residual_mps2 = kNaN;  ///< RMS residual of the adjustment
};

/**
 * @brief Estimates (ξ, η) from the "level" poses (see the file comment).
 * @throws InputError when the poses do not separate the deflection from the biases
 */
[[nodiscard]] DeflectionEstimate estimate_deflection(const std::vector<PoseAverage>& poses, double gravity_mps2);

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
  LutAxisOptions t{2.0, kNaN, kNaN, 0.0};                       ///< temperature, °C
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

  /**
   * @brief The accelerometer error e (measured − true) at (T, R, P) for the
   *        reading f (used by S spaces), m/s².
   * @return clamping flags (CorrectionFlag bits, calibration_bsc.hpp)
   */
  unsigned accel_error(double temp_c, double roll_rad, double pitch_rad, const Eigen::Vector3d& f_mps2,
                       Eigen::Vector3d& e_mps2) const;
  /// The gyro error at (T, R, P), rad/s (zero without a gyro table); flags as accel_error().
  unsigned gyro_error(double temp_c, double roll_rad, double pitch_rad, Eigen::Vector3d& e_radps) const;
  /// Corrects one sample in place (Δv −= e·Δt, Δθ likewise); returns the flags.
  unsigned correct(ImuSample& s, double roll_rad, double pitch_rad, double dt_s) const;
};

/**
 * @brief Builds the table from the averaged holds (see the file comment).
 * @throws InputError naming what is missing (no samples, no gravity, no
 *         level poses for the deflection, no latitude for the gyro table)
 */
[[nodiscard]] LookupTable build_lut(const std::vector<PoseAverage>& poses, const LutOptions& o);

/// The table as a document payload (see calibration.hpp).
[[nodiscard]] nlohmann::json to_json(const LookupTable& t);
/// Reads what to_json(LookupTable) writes (strict). @throws InputError
[[nodiscard]] LookupTable lookup_table_from_json(JsonObject& o);

}  // namespace strapgrav
