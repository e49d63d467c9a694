/**
 * @file edge_pattern.hpp
 * @brief The edges of one block (F or H) of a structure graph: which
 *        coefficients are nonzero at some epoch and which vary in time
 *        (structure_graph.hpp).
 */
#pragma once

#include <cstddef>
#include <vector>

namespace strapgrav::detail {

/// Pattern of one block: nonzero and time-varying flags, row-major.
struct EdgePattern {
  int rows = 0;               ///< rows of the block
  int cols = 0;               ///< columns of the block
  std::vector<char> nonzero;  ///< coefficient (i, j) is nonzero at some epoch
  std::vector<char> varying;  ///< coefficient (i, j) is not the same at every epoch
  /// True when coefficient (i, j) is nonzero at some epoch.
  [[nodiscard]] bool nz(int i, int j) const {
    return nonzero[static_cast<std::size_t>(i * cols + j)] != 0;
  }
  /// True when coefficient (i, j) varies in time.
  [[nodiscard]] bool tv(int i, int j) const {
    return varying[static_cast<std::size_t>(i * cols + j)] != 0;
  }
};

}  // namespace strapgrav::detail
