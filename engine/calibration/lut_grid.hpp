/**
 * @file lut_grid.hpp
 * @brief The sample spaces of the look-up-table calibration and the regular
 *        grid its tables live on, with multilinear interpolation clamped to
 *        the edges (the method: engine/calibration/lookup_table.hpp).
 */
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace strapgrav {

/// The sample spaces of METHODS.md.
enum class SampleSpace { T, TS, TRP, TPS, TRS };

/// "T", "TS", "TRP", "TPS", "TRS".
[[nodiscard]] std::string to_string(SampleSpace s);
/// Parses a sample-space name. @throws InputError
[[nodiscard]] SampleSpace sample_space_from_string(const std::string& s);
/// The axis letters of a space, e.g. "TRP".
[[nodiscard]] std::string sample_space_axes(SampleSpace s, bool with_reading);

/// RegularGrid::interpolate() bit of an uncovered (filled) corner node.
inline constexpr unsigned kGridUncoveredBit = 1u << 7;
/// Tolerance of axis ranges: a coordinate within this many steps outside an
/// axis is not flagged as clamped; a sample range narrower than this
/// (relative) gives a single node.
inline constexpr double kGridRangeTolerance = 1e-9;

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

}  // namespace strapgrav
