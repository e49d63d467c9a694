/**
 * @file structure_graph.hpp
 * @brief The structure-graph test of observability (METHODS.md, "System
 *        analysis", test 1; Lin 1974 and its dual, Reinschke 1988): which
 *        unobservability the zero pattern of F(t), H(t) alone proves.
 *
 * ## The graph
 * Nodes: the n states x_j and the p observations y_i. Edge x_j → x_i when
 * F_ij(t) ≠ 0 at some epoch (x_j drives ẋ_i), edge x_j → y_i when H_ij(t) ≠ 0.
 * An entry is zero only if it is exactly 0.0 at every epoch, so every edge
 * the model may have is present. An edge is *constant* when its coefficient
 * is bit-identical at all epochs, otherwise *time-varying*.
 *
 * ## Condition 1: a path from each state to an output
 * A set U of states without a path to any observation is unobservable: the
 * span of its unit vectors is F-invariant and in the kernel of H, so it
 * contributes |U| to the rank deficiency.
 *
 * ## Condition 2: no contraction, |T(A)| ≥ |A|
 * For a set A of states, T(A) is the set of targets the members of A drive.
 * If |T(A)| < |A| there is a constant v ≠ 0 supported on A with F(t)v = 0 and
 * H(t)v = 0 at every epoch — an unobservable equilibrium, invisible to the
 * observations — when every coefficient is constant in time (the
 * time-invariant theory). A time-varying coefficient can separate states
 * that share a target (ẏ = x₁ + t·x₂ observes both), so the targets are
 * refined: each equation (state derivative or observation) i is one target
 * node adjacent to all its drivers, and each time-varying edge x_j → i adds a
 * private target node adjacent to x_j alone (the time-varying part of its
 * coefficient). The rows F_i(t), H_i(t) over all epochs lie in the span of
 * these target nodes' patterns, so a contraction in the refined graph still
 * proves a common null vector, for any time variation. Condition 2 is
 * tested among the states that pass condition 1 (and their equations): a
 * maximum bipartite matching of states to targets (augmenting paths), a
 * deficient matching giving the contractions by alternating paths from the
 * unmatched states (König–Hall), split into connected components.
 *
 * ## What it proves
 * deficiency_bound = |U| + (n_R − ν), with n_R the output-connected states
 * and ν the size of their maximum matching, is a lower bound on the exact
 * rank deficiency of the observability matrix (for continuous time and for
 * Φ = I + F·dt alike: an equilibrium of F is a fixed point of Φ). The test
 * proves unobservability when the bound is positive; it proves nothing
 * when it is zero.
 */
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/analysis/detail/edge_pattern.hpp"

namespace strapgrav {

/**
 * @brief A contraction: a set A of states driving fewer targets T(A).
 */
struct Contraction {
  std::vector<std::string> states;   ///< A
  std::vector<std::string> targets;  ///< T(A): equations ("d/dt dv_n"), observations ("pos_n"),
                                     ///< time-varying parts ("d/dt dv_n [ba_x(t)]")
};

/**
 * @brief The outcome of the structure-graph test.
 */
struct StructureGraphResult {
  /// Number of states n.
  int states = 0;
  /// Number of edges (state → state and state → observation).
  int edges = 0;
  /// Number of those with a time-varying coefficient.
  int time_varying_edges = 0;
  /// Condition 1: every state has a path to an observation.
  bool output_connected = true;
  /// States without a path to an observation (condition 1 fails for them).
  std::vector<std::string> unreachable;
  /// Condition 2: no contraction among the output-connected states.
  bool contraction_free = true;
  /// The contractions found (empty when condition 2 holds).
  std::vector<Contraction> contractions;
  /// Size ν of the maximum matching of the output-connected states.
  int matching = 0;
  /// |U| + (n_R − ν): a lower bound on the exact rank deficiency.
  int deficiency_bound = 0;

  /// True when the graph proves unobservability (deficiency_bound > 0).
  [[nodiscard]] bool proves_unobservable() const { return deficiency_bound > 0; }
};

/**
 * @brief The structure graph of a linear time-varying system given by its
 *        matrices at the epochs of a trajectory.
 */
class StructureGraph {
 public:
  /**
   * @param f            F(t_k), each n × n (at least one)
   * @param h            H(t_k), each p × n (at least one)
   * @param state_names  n names
   * @param output_names p names
   * @throws std::invalid_argument on empty sequences or inconsistent sizes
   */
  StructureGraph(const std::vector<Eigen::MatrixXd>& f, const std::vector<Eigen::MatrixXd>& h,
                 std::vector<std::string> state_names, std::vector<std::string> output_names);

  /// Number of states.
  [[nodiscard]] int states() const { return static_cast<int>(state_names_.size()); }
  /// Number of observations.
  [[nodiscard]] int outputs() const { return static_cast<int>(output_names_.size()); }
  /// True when state j drives state i (F_ij ≠ 0 at some epoch).
  [[nodiscard]] bool drives_state(int j, int i) const;
  /// True when state j drives observation i (H_ij ≠ 0 at some epoch).
  [[nodiscard]] bool drives_output(int j, int i) const;
  /// True when the coefficient of state j in equation i varies in time.
  [[nodiscard]] bool state_edge_time_varying(int j, int i) const;
  /// True when the coefficient of state j in observation i varies in time.
  [[nodiscard]] bool output_edge_time_varying(int j, int i) const;

  /// Runs conditions 1 and 2.
  [[nodiscard]] StructureGraphResult test() const;

 private:
  /// Pattern of one block: nonzero and time-varying flags, row-major.
  using Pattern = detail::EdgePattern;
  static Pattern pattern(const std::vector<Eigen::MatrixXd>& m, Eigen::Index rows,
                         Eigen::Index cols);

  std::vector<std::string> state_names_;
  std::vector<std::string> output_names_;
  Pattern f_;
  Pattern h_;
};

}  // namespace strapgrav
