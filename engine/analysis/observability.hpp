/**
 * @file observability.hpp
 * @brief Algebraic observability of the gravimetry filter's error-state model
 *        along a trajectory (METHODS.md, "System analysis"), and the whole
 *        study of rank deficiencies over state sets, scenarios and models.
 *
 * ## The system
 * The F(t) and H(t) are those of the filter: system_matrix(),
 * observation_position() and observation_velocity() of
 * engine/error_state_model.hpp, re-evaluated at every epoch of the
 * trajectory (scenario_linearization_point()). In the study the biases and
 * δg are random constants (GravityProcessKind::kRandomConstant, bias
 * correlation times ∞: no Gauss–Markov dynamics, see study_model_config()).
 * Only the active states take part (ErrorStateLayout); δr and δv always.
 *
 * ## The observability matrix
 * With Φ_k = I + F(t_k)·(t_{k+1} − t_k) (transition_first_order()) and the
 * position and velocity observations H_k stacked at every epoch,
 * ```
 * Ξ = [H_0; H_1 Φ_0; H_2 Φ_1 Φ_0; …; H_{K−1} Φ_{K−2} ⋯ Φ_0]      (p·K × n)
 * ```
 * the rank deficiency is r = n − rank(Ξ).
 *
 * ## Scaling and tolerances
 * The states are scaled by their a-priori σ (ObservabilityScaling: 1 m,
 * 1 m/s, 1 mrad, 10⁻³ m/s², 10⁻⁷ rad/s, 10⁻⁴ m/s²): Ξ_s = Ξ·diag(σ), whose
 * columns are then the observation responses to one-σ errors. Rows are not
 * scaled (m and m/s). From the singular values s₁ ≥ … ≥ s_n of Ξ_s:
 * - the *practical* rank counts s_i > τ·s₁ with τ = 2.5·10⁻⁷
 *   (ObservabilityOptions::relative_threshold; METHODS.md's set-up): modes
 *   that only second-order Earth-rate effects reveal within the window
 *   count as unobservable;
 * - the *exact* rank counts s_i > τ₀·s₁ with τ₀ = 100·ε, ε the machine
 *   epsilon of `long double` (1.08·10⁻¹⁹ on x86-64, so τ₀ ≈ 1.1·10⁻¹⁷).
 *   Ξ is formed and decomposed in `long double` for this: over the 264
 *   study cells the largest singular value of an unobservable direction is
 *   1.4·10⁻²⁰·s₁ (round-off) and the smallest of an observable one
 *   1.9·10⁻¹⁴·s₁ (e.g. in S1 under the full model the tilt modes that only
 *   the 0.18° latitude change over the window reveals), three orders of
 *   magnitude either side of τ₀. The practical threshold has the margins
 *   1.4·10⁻⁷ (largest discarded) and 9.4·10⁻⁷ (smallest kept).
 *
 * ## Readable basis of the unobservable subspace
 * The right singular vectors of the discarded singular values span the
 * unobservable subspace in scaled coordinates. It is brought to reduced row
 * echelon form (pivots chosen in state order; a state is a pivot only if its
 * entry reaches 10⁻² of the largest remaining one, partial pivoting), each
 * vector is converted to physical units (x = diag(σ)·z) and normalised to
 * a unit coefficient on its pivot, and printed as a combination of state
 * names, pivot first, leaving out the terms whose scaled coefficient is
 * below 10⁻³ of the vector's largest: "ba_z + dg_d" is the direction
 * δb_a,z = δg_D (1 m/s² each, in body z and down), which δv̇_D = −δb_a,z + δg_D
 * cannot see; "psi_e + 9.801 dg_n" couples 1 rad of ψ_E with 9.801 m/s² of
 * δg_N (level, δv̇_N = −g ψ_E + δg_N). Exactly unobservable directions come out as
 * such short combinations; practically unobservable ones (weakly observed
 * through Earth rate) are genuine mixtures and read as such.
 */
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "engine/nav/error_model_config.hpp"
#include "engine/nav/error_state.hpp"
#include "engine/nav/error_state_layout.hpp"
#include "engine/analysis/observability_scenarios.hpp"
#include "engine/analysis/structure_graph.hpp"

namespace strapgrav {

/**
 * @brief A-priori 1-σ of the state groups, the column scaling of Ξ.
 */
struct ObservabilityScaling {
  static constexpr double kDefaultPosition_m = 1.0;         ///< δr default σ, m
  static constexpr double kDefaultVelocity_mps = 1.0;       ///< δv default σ, m/s
  static constexpr double kDefaultAttitude_rad = 1e-3;      ///< ψ default σ, rad
  static constexpr double kDefaultAccelBias_mps2 = 1e-3;    ///< b_a default σ, m/s²
  static constexpr double kDefaultGyroBias_radps = 1e-7;    ///< b_ω default σ, rad/s
  static constexpr double kDefaultGravity_mps2 = 1e-4;      ///< δg default σ, m/s²

  double position_m = kDefaultPosition_m;           ///< σ of δr, m
  double velocity_mps = kDefaultVelocity_mps;       ///< σ of δv, m/s
  double attitude_rad = kDefaultAttitude_rad;       ///< σ of ψ, rad
  double accel_bias_mps2 = kDefaultAccelBias_mps2;  ///< σ of b_a, m/s²
  double gyro_bias_radps = kDefaultGyroBias_radps;  ///< σ of b_ω, rad/s
  /// σ of δg (and of the GM3 derivative states when active), m/s².
  double gravity_mps2 = kDefaultGravity_mps2;

  /// σ of each of the 24 error states.
  [[nodiscard]] ErrorVector sigma() const;
  /// Throws std::invalid_argument unless every σ is finite and > 0.
  void validate() const;
};

/**
 * @brief How the observability matrix is built and its rank counted.
 */
struct ObservabilityOptions {
  /// METHODS.md's practical threshold: s_i counted above 2.5e-7·s₁.
  static constexpr double kDefaultRelativeThreshold = 2.5e-7;
  /// The exact tolerance in units of the machine epsilon of long double.
  static constexpr double kExactToleranceEpsilons = 100.0;

  /// State scaling (a-priori σ).
  ObservabilityScaling scaling{};
  /// Practical threshold τ relative to the largest singular value.
  double relative_threshold = kDefaultRelativeThreshold;
  /// Lever arm IMU → GNSS antenna, body FRD, m (zero in the study).
  Eigen::Vector3d lever_arm_b_m = Eigen::Vector3d::Zero();
  /// Observe the antenna position at every epoch.
  bool observe_position = true;
  /// Observe the antenna velocity at every epoch.
  bool observe_velocity = true;

  /// Exact tolerance τ₀ = 100·ε(long double) relative to s₁.
  [[nodiscard]] static double exact_relative_tolerance();
  /// Throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/**
 * @brief The error model of the study: kind and active states as given,
 *        biases and δg random constants (no Gauss–Markov dynamics, τ = ∞).
 */
[[nodiscard]] ErrorModelConfig study_model_config(const StateSelection& states,
                                                  ErrorModelKind kind);

/**
 * @brief The linear time-varying system of the active states along a
 *        trajectory: F_k, Φ_k and H_k of the filter's error model.
 */
struct SystemSequence {
  /// The active states.
  ErrorStateLayout layout{StateMask{}};
  /// Epoch times, s.
  std::vector<double> time_s;
  /// Continuous system matrices F(t_k) of the active states (n × n).
  std::vector<Eigen::MatrixXd> f;
  /// Transitions Φ_k = I + F(t_k)(t_{k+1} − t_k), one fewer than epochs (n × n).
  std::vector<Eigen::MatrixXd> phi;
  /// Observation matrices H_k of the active states (p × n).
  std::vector<Eigen::MatrixXd> h;
  /// Names of the observation rows ("pos_n", …, "vel_d").
  std::vector<std::string> output_names;
};

/**
 * @brief Builds F_k, Φ_k and H_k along a trajectory with the filter's model.
 * @throws std::invalid_argument on an empty trajectory, non-increasing
 *         times, no observation, or an invalid configuration
 */
[[nodiscard]] SystemSequence system_sequence(const std::vector<ScenarioEpoch>& trajectory,
                                             const ErrorModelConfig& config,
                                             const ObservabilityOptions& options);

/// Observability matrix Ξ of a system sequence (unscaled, physical units).
[[nodiscard]] Eigen::MatrixXd observability_matrix(const SystemSequence& system);

/// The structure-graph test (engine/structure_graph.hpp) of a system sequence.
[[nodiscard]] StructureGraphResult structure_graph_test(const SystemSequence& system);

/**
 * @brief The outcome of the algebraic observability test.
 */
struct ObservabilityResult {
  /// Names of the active states, in order.
  std::vector<std::string> state_names;
  /// Number of active states n.
  int states = 0;
  /// Practical rank (s_i > τ·s₁).
  int rank = 0;
  /// Practical rank deficiency n − rank.
  int rank_deficiency = 0;
  /// Exact rank (s_i > τ₀·s₁).
  int exact_rank = 0;
  /// Exact rank deficiency n − exact_rank.
  int exact_rank_deficiency = 0;
  /// Singular values of the scaled Ξ relative to the largest, descending.
  Eigen::VectorXd relative_singular_values;
  /// Practical threshold τ used.
  double relative_threshold = 0.0;
  /// Exact tolerance τ₀ used.
  double exact_relative_tolerance = 0.0;
  /// Readable basis of the practically unobservable subspace.
  std::vector<std::string> unobservable;
  /// Readable basis of the exactly unobservable subspace.
  std::vector<std::string> exact_unobservable;
  /// The practical basis in physical units, n × rank_deficiency (pivot coefficient 1).
  Eigen::MatrixXd unobservable_basis;
  /// The exact basis in physical units, n × exact_rank_deficiency.
  Eigen::MatrixXd exact_unobservable_basis;
};

/**
 * @brief Rank, deficiencies and unobservable subspaces of a system sequence
 *        (scaling and tolerances: see the file comment).
 */
[[nodiscard]] ObservabilityResult analyse_observability(const SystemSequence& system,
                                                        const ObservabilityOptions& options);

/**
 * @brief Readable form of a subspace given by columns in *physical* units:
 *        reduced row echelon form in the scaled coordinates z = x/σ, pivot
 *        coefficient 1, terms below 1e-3 of the largest (scaled) not printed.
 * @param basis  n × r matrix whose columns span the subspace (physical units)
 * @param sigma  the n scaling σ
 * @param names  the n state names
 * @param echelon if not null, receives the normalised basis (physical units)
 */
[[nodiscard]] std::vector<std::string> describe_subspace(const Eigen::MatrixXd& basis,
                                                         const Eigen::VectorXd& sigma,
                                                         const std::vector<std::string>& names,
                                                         Eigen::MatrixXd* echelon = nullptr);

/**
 * @brief Parses a set of axes: "none" or a subset of the letters of `axes`
 *        ("NED" or "xyz"), case-insensitive, each letter at most once.
 * @throws std::invalid_argument naming the text and the accepted letters
 */
[[nodiscard]] std::array<bool, 3> parse_axes(std::string_view text, std::string_view axes);

/// The label of a set of axes ("NED", "xy", …), `none` if empty.
[[nodiscard]] std::string axes_label(const std::array<bool, 3>& active, std::string_view axes,
                                     std::string_view none = "-");

/// Both models, in the order of the study's cells (simplified / full).
inline constexpr ErrorModelKind kStudyModels[] = {ErrorModelKind::kSimplified,
                                                  ErrorModelKind::kFull};

/// "simplified" or "full".
[[nodiscard]] std::string_view model_name(ErrorModelKind kind);

/// Parses "simplified" or "full"; throws std::invalid_argument otherwise.
[[nodiscard]] ErrorModelKind parse_model(std::string_view text);

/**
 * @brief The 33 state sets of the study: ψ N/E alone, then ψ NED with every
 *        b_a ∈ {none, xy, z, xyz} × b_ω ∈ {none, xyz} × δg ∈ {none, NE, D, NED}
 *        (b_a outermost, δg innermost).
 */
[[nodiscard]] std::vector<StateSelection> study_selections();

/// One cell of the study: one state set, scenario and model.
struct StudyCell {
  ObservabilityResult algebraic;  ///< the algebraic test
  StructureGraphResult graph;     ///< the structure-graph test
};

/// One row of the study: a state set, cells [scenario][model].
struct StudyRow {
  StateSelection states{};                              ///< the active states
  std::array<std::array<StudyCell, 2>, 4> cells{};      ///< [S1..S4][simplified, full]
};

/// The whole study.
struct StudyTable {
  ScenarioSetup setup{};           ///< the trajectories' set-up
  ObservabilityOptions options{};  ///< scaling and thresholds
  std::vector<StudyRow> rows;      ///< the 33 rows
};

/**
 * @brief Runs the whole study: every state set of study_selections() on
 *        S1–S4 under both models, algebraic and structure-graph tests.
 */
[[nodiscard]] StudyTable run_observability_study(const ScenarioSetup& setup,
                                                 const ObservabilityOptions& options);

/**
 * @brief The study as a Markdown table of practical rank deficiencies in
 *        METHODS.md's layout (cells simplified / full), followed by the same
 *        table of exact rank deficiencies.
 */
[[nodiscard]] std::string study_markdown(const StudyTable& table);

}  // namespace strapgrav
