/**
 * @file error_state_layout.hpp
 * @brief Which error states take part (StateSelection, StateMask) and the
 *        index map between the 24 full states and the active subset, with
 *        the state names (ErrorStateLayout).
 */
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "engine/nav/error_state.hpp"

namespace strapgrav {

struct ErrorModelConfig;

/**
 * @brief Which states take part. δr and δv are always active. A gravity
 *        axis activates its x1 state, plus x2 and x3 under the GM3 process.
 */
struct StateSelection {
  std::array<bool, 3> psi{true, true, true};  ///< ψ N, E, D
  std::array<bool, 3> ba{true, true, true};   ///< b_a x, y, z
  std::array<bool, 3> bg{true, true, true};   ///< b_ω x, y, z
  std::array<bool, 3> dg{true, true, true};   ///< δg N, E, D
};

/// Active-state mask, one flag per full-state index.
using StateMask = std::array<bool, kNumErrorStates>;

/// The active-state mask of a configuration.
[[nodiscard]] StateMask active_mask(const ErrorModelConfig& config);

/**
 * @brief Index map between the 24 full states and the active subset, with
 *        state names ("dr_n", "psi_d", "ba_z", "dg_d", "dg1_n", …).
 */
class ErrorStateLayout {
 public:
  /// Layout of the active states of a configuration.
  explicit ErrorStateLayout(const ErrorModelConfig& config);
  /// Layout of an explicit mask.
  explicit ErrorStateLayout(const StateMask& mask);

  /// Number of active states.
  [[nodiscard]] int size() const { return static_cast<int>(indices_.size()); }
  /// Full indices of the active states, ascending.
  [[nodiscard]] const std::vector<int>& indices() const { return indices_; }
  /// True when full state i is active.
  [[nodiscard]] bool active(int i) const { return mask_.at(static_cast<std::size_t>(i)); }
  /// The mask.
  [[nodiscard]] const StateMask& mask() const { return mask_; }
  /// Rows and columns of the active states of a 24×24 matrix.
  [[nodiscard]] Eigen::MatrixXd select(const ErrorMatrix& m) const;
  /// Columns of the active states of a matrix with 24 columns.
  [[nodiscard]] Eigen::MatrixXd select_columns(const Eigen::MatrixXd& m) const;
  /// Names of the active states, in order.
  [[nodiscard]] std::vector<std::string> names() const;
  /// Name of full state i (0 ≤ i < 24).
  [[nodiscard]] static std::string_view name(int i);

 private:
  StateMask mask_{};
  std::vector<int> indices_;
};

}  // namespace strapgrav
