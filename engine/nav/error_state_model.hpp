/**
 * @file error_state_model.hpp
 * @brief The 24-state error model of the strapdown gravimetry filter: the one
 *        implementation of F, Φ, Q, H and the closed-loop correction that the
 *        EKF, the observability analysis and the error-propagation study share.
 *
 * ## State vector (estimate − truth throughout)
 * | index | block | meaning | unit |
 * |---|---|---|---|
 * | 0–2   | δr   | position error N, E, D: δr_N = (M+h)δφ, δr_E = (N+h)cosφ δλ, δr_D = −δh | m |
 * | 3–5   | δv   | velocity error v̂ − v, NED | m/s |
 * | 6–8   | ψ    | attitude error, NED: Ĉ_b^n = (I + [ψ×]) C_b^n | rad |
 * | 9–11  | δb_a | accelerometer bias error b̂_a − b_a, body | m/s² |
 * | 12–14 | δb_ω | gyro bias error b̂_ω − b_ω, body | rad/s |
 * | 15–17 | δg   | gravity-disturbance error δĝ − δg, NED (x1 of the GM3 process) | m/s² |
 * | 18–20 | x2   | scaled first derivative λ·dδg/dξ, NED | m/s² |
 * | 21–23 | x3   | scaled second derivative λ²·d²δg/dξ², NED | m/s² |
 *
 * The attitude error is the ψ-angle of Groves (2013, §14.2.4, eq. 14.63 ff.):
 * a small rotation of the *true* navigation frame that takes the true
 * attitude to the computed one. The gravity block is ordered by derivative
 * (all x1, then all x2, then all x3) so that every 3×3 block of F is a
 * diagonal or full 3-vector coupling; the brief's per-axis (δg, δg', δg'')
 * triplets are the same process up to this permutation and the scaling below.
 *
 * ## Measurement model of the sensors (what the signs follow from)
 * f̃_b = f_b + b_a + w_a, ω̃_ib = ω_ib + b_ω + w_ω; the mechanization uses
 * f̂_b = f̃_b − b̂_a and ω̂_ib = ω̃_ib − b̂_ω, so δf_b = −δb_a + w_a and
 * δω_ib = −δb_ω + w_ω. The mechanization's gravity is γ(φ̂, ĥ) + δĝ (the
 * gravity estimate is fed back like everything else), the truth's is
 * γ(φ, h) + δg.
 *
 * ## Error dynamics (derived for these definitions; Groves 2013 eq. 14.64–14.71,
 * Jekeli 2001 §7.2, Shin 2005 §2.5 with ψ = −φ)
 * ```
 * δṙ = F_rr δr + δv
 * δv̇ = F_vr δr + F_vv δv − [f^n×] ψ − C_b^n δb_a + δg
 * ψ̇  = F_ψr δr + F_ψv δv − [ω_in^n×] ψ − C_b^n δb_ω
 * ```
 * with (R_M = M+h, R_N = N+h, Ω = ω_ie, ω_in = ω_ie + ω_en)
 * - F_rr = [[−v_D/R_M, 0, v_N/R_M], [v_E tanφ/R_M, −v_D/R_N − v_N tanφ/R_M, v_E/R_N], 0]
 *   (time derivative of the curvilinear-to-metric factors);
 * - F_vr = [v×](2 ∂ω_ie/∂δr + ∂ω_en/∂δr) + Γ, F_vv = −[(2ω_ie + ω_en)×] + [v×] ∂ω_en/∂δv
 *   (Coriolis and transport-rate errors), Γ = ∂γ^n/∂δr the normal-gravity
 *   gradient (radial free-air term and latitude terms, from GeographicLib by
 *   central differences);
 * - F_ψr = −(∂ω_ie/∂δr + ∂ω_en/∂δr), F_ψv = −∂ω_en/∂δv;
 * - ∂ω_ie/∂δr: column N = (−Ω sinφ, 0, −Ω cosφ)/R_M;
 *   ∂ω_en/∂δr: column N = (0, 0, −v_E/(cos²φ R_M R_N)), column D =
 *   (v_E/R_N², −v_N/R_M², −v_E tanφ/R_N²); ∂ω_en/∂δv = [[0, 1/R_N, 0], [−1/R_M, 0, 0], [0, −tanφ/R_N, 0]].
 *
 * This gives METHODS.md's F23 = −[C_b^n f_b ×] and F33 = −Ω_in. The
 * *simplified* model (ErrorModelKind::kSimplified) keeps exactly F_rv = I,
 * F_vψ, F_v,ba, F_vg, F_ψ,bω and the bias/gravity processes; it drops F_rr,
 * F_vr (including Γ), F_vv, F_ψr, F_ψv and F_ψψ (Ω_in = 0).
 *
 * ## Sensor and gravity processes
 * Biases: first-order Gauss–Markov plus random walk per axis,
 * ḃ = −b/τ + w, q = 2σ²/τ + q_rw (τ = ∞: random constant plus random walk).
 *
 * Gravity disturbance per axis: the third-order Gauss–Markov process of
 * Jekeli (2001, §6.4 / Kwon & Jekeli 2001), transfer function 1/(s+β)³,
 * autocovariance C(τ) = σ²(1 + β|τ| + β²τ²/3) e^{−β|τ|} (falls to one half at
 * β|τ| ≈ 2.33). The realisation uses scaled derivatives so that every state
 * is in m/s²: with λ = 1/β,
 * ```
 * d/dξ [x1 x2 x3]ᵀ = (1/λ) [[0,1,0],[0,0,1],[−1,−3,−3]] [x1 x2 x3]ᵀ + [0 0 w]ᵀ,  q_ξ = 16σ²/(3λ)
 * ```
 * whose stationary covariance is σ²·[[1,0,−1/3],[0,1/3,0],[−1/3,0,1]].
 * The independent variable ξ is either time (λ a correlation time) or the
 * horizontal distance flown (λ a correlation distance; then F = (v_h/λ)·M and
 * q_t = v_h·q_ξ, so the process stands still when the aircraft does — the
 * right model for the static closure periods).
 */
#pragma once

#include <Eigen/Core>
#include <array>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/types.hpp"

namespace strapgrav {

/// Number of error states.
inline constexpr int kNumErrorStates = 24;
/// Number of navigation error states (δr, δv, ψ).
inline constexpr int kNumNavStates = 9;
/// Number of auxiliary states (biases and the gravity process).
inline constexpr int kNumAuxStates = kNumErrorStates - kNumNavStates;

/// Error-state vector.
using ErrorVector = Eigen::Matrix<double, kNumErrorStates, 1>;
/// Error-state square matrix (F, Φ, P, Q).
using ErrorMatrix = Eigen::Matrix<double, kNumErrorStates, kNumErrorStates>;
/// A three-row observation matrix.
using ObservationMatrix3 = Eigen::Matrix<double, 3, kNumErrorStates>;
/// Auxiliary-state vector (b_a, b_ω, gravity process).
using AuxVector = Eigen::Matrix<double, kNumAuxStates, 1>;
/// Navigation error vector (δr, δv, ψ).
using NavErrorVector = Eigen::Matrix<double, kNumNavStates, 1>;

/// First indices of the 3-blocks of the error state.
namespace es {
inline constexpr int kPos = 0;    ///< δr N, E, D (m)
inline constexpr int kVel = 3;    ///< δv N, E, D (m/s)
inline constexpr int kAtt = 6;    ///< ψ N, E, D (rad)
inline constexpr int kBa = 9;     ///< δb_a x, y, z (m/s²)
inline constexpr int kBg = 12;    ///< δb_ω x, y, z (rad/s)
inline constexpr int kDg = 15;    ///< δg N, E, D, GM3 state x1 (m/s²)
inline constexpr int kDg1 = 18;   ///< GM3 state x2 = λ·dδg/dξ, N, E, D (m/s²)
inline constexpr int kDg2 = 21;   ///< GM3 state x3 = λ²·d²δg/dξ², N, E, D (m/s²)
}  // namespace es

/// Which local-level error model to build.
enum class ErrorModelKind {
  kSimplified,  ///< no Earth rate, no transport rate, no gravity gradient
  kFull,        ///< full local-level model (Earth rate, transport rate, Γ)
};

/// How the gravity disturbance is modelled.
enum class GravityProcessKind {
  kRandomConstant,  ///< δg constant, derivative states inactive (the system analysis)
  kGaussMarkov3,    ///< third-order Gauss–Markov process (the filter)
};

/// The independent variable of the gravity process.
enum class CorrelationDomain {
  kDistance,  ///< horizontal distance flown; λ is a correlation distance (m)
  kTime,      ///< time; λ is a correlation time (s)
};

/**
 * @brief One sensor triad's bias process per axis: first-order Gauss–Markov
 *        with σ and τ, plus a random walk.
 */
struct BiasModel {
  /// Steady-state (for τ = ∞: a-priori) 1-σ of the bias, unit of the bias.
  double sigma = 0.0;
  /// Correlation time τ, s; infinity: no decay (random constant).
  double correlation_time_s = std::numeric_limits<double>::infinity();
  /// Random-walk density, unit of the bias per √s.
  double random_walk = 0.0;
};

/**
 * @brief Sensor noise model (per axis, identical for the three axes).
 */
struct SensorNoise {
  /// Accelerometer white noise (velocity random walk), m/s/√s = m/s²/√Hz.
  double vrw_mps_per_sqrts = 0.0;
  /// Gyro white noise (angle random walk), rad/√s.
  double arw_rad_per_sqrts = 0.0;
  /// Accelerometer bias process, m/s².
  BiasModel accel_bias{};
  /// Gyro bias process, rad/s.
  BiasModel gyro_bias{};

  /**
   * @brief A navigation-grade IMU of the iMAR iNAT-RQH class: VRW 8 µg/√Hz,
   *        ARW 0.0018 °/√h, accelerometer bias 10 µg random constant with
   *        1 µg/√h random walk, gyro bias 0.003 °/h random constant.
   */
  [[nodiscard]] static SensorNoise navigation_grade();
};

/**
 * @brief The gravity-disturbance process model, per NED axis.
 */
struct GravityProcessModel {
  /// Process kind.
  GravityProcessKind kind = GravityProcessKind::kGaussMarkov3;
  /// Independent variable.
  CorrelationDomain domain = CorrelationDomain::kDistance;
  /// 1-σ of δg N, E, D, m/s² (defaults 10, 10, 20 mGal).
  Eigen::Vector3d sigma_mps2{10e-5, 10e-5, 20e-5};
  /// λ = 1/β per axis in the distance domain, m.
  Eigen::Vector3d correlation_distance_m{5000.0, 5000.0, 5000.0};
  /// λ = 1/β per axis in the time domain, s.
  Eigen::Vector3d correlation_time_s{60.0, 60.0, 60.0};
  /// Near-ground process (distance domain): below `ground_h_m` +
  /// `near_ground_band_m` the field is far rougher than at survey altitude
  /// (the sources are close: a disturbance changes by tens of mGal between
  /// the parking position and a few hundred metres up), so there the
  /// correlation distance is `near_ground_correlation_m` and the distance
  /// runs along the 3-D path (climbs and descents cross the field
  /// vertically). Without it a take-off through such a field is misfitted
  /// and the misfit is pushed into the accelerometer biases and the tilt,
  /// which carry it into every line. NaN `ground_h_m` disables it.
  double ground_h_m = std::numeric_limits<double>::quiet_NaN();
  /// Height band above the ground of the near-ground process, m.
  double near_ground_band_m = 1000.0;
  /// Correlation distance of the near-ground process, m.
  double near_ground_correlation_m = 1000.0;
};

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

/**
 * @brief Everything the error model depends on besides the trajectory.
 */
struct ErrorModelConfig {
  /// Simplified or full local-level dynamics.
  ErrorModelKind kind = ErrorModelKind::kFull;
  /// Active states.
  StateSelection states{};
  /// Sensor noise and bias processes.
  SensorNoise sensor = SensorNoise::navigation_grade();
  /// Gravity-disturbance process.
  GravityProcessModel gravity{};

  /// Throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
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

/**
 * @brief The nominal quantities F depends on: at an instant, or the means
 *        over a propagation interval.
 */
struct LinearizationPoint {
  double lat_rad = 0.0;                                 ///< geodetic latitude
  double h_m = 0.0;                                     ///< ellipsoidal height
  Eigen::Vector3d vel_ned_mps = Eigen::Vector3d::Zero();///< velocity, NED
  Eigen::Vector3d f_ned_mps2 = Eigen::Vector3d::Zero(); ///< specific force C_b^n f_b
  Eigen::Matrix3d c_nb = Eigen::Matrix3d::Identity();   ///< C_b^n (or its interval mean)
  double horizontal_speed_mps = 0.0;                    ///< |v_h| (gravity process in distance)
};

/**
 * @brief Linearization point of a navigation state and the bias-corrected
 *        specific force f̂_b in the body frame.
 */
[[nodiscard]] LinearizationPoint linearization_point(const NavState& nav,
                                                     const Eigen::Vector3d& f_b_mps2);

/**
 * @brief Normal-gravity gradient Γ = ∂γ^n/∂δr (NED metres), 1/s², from
 *        GeographicLib normal gravity by central differences in latitude and
 *        height (the east column is zero: γ does not depend on longitude).
 *        The last value is reused (per thread) while the point stays within
 *        1e-5 rad and 50 m of where it was computed: Γ changes by < 3e-5 of
 *        itself there.
 */
[[nodiscard]] Eigen::Matrix3d normal_gravity_gradient(double lat_rad, double h_m);

/**
 * @brief Continuous-time system matrix F (dδx/dt = F δx + G w), rows and
 *        columns of inactive states zero.
 *
 * F does not depend on the angular rate ω_ib^b in the ψ-angle model, which
 * is why it takes none (the lever-arm observation H_velocity does).
 */
[[nodiscard]] ErrorMatrix system_matrix(const LinearizationPoint& point,
                                        const ErrorModelConfig& config);

/// F(state, f_b, config): system matrix at a navigation state (see above).
[[nodiscard]] ErrorMatrix system_matrix(const NavState& nav, const Eigen::Vector3d& f_b_mps2,
                                        const ErrorModelConfig& config);

/// First-order transition Φ = I + F·dt (METHODS.md, "The Kalman filter").
[[nodiscard]] ErrorMatrix transition_first_order(const ErrorMatrix& f, double dt_s);

/**
 * @brief Diagonal of the continuous process-noise density Q (E[w wᵀ] = Q δ(t−t')):
 *        VRW² on δv, ARW² on ψ, 2σ²/τ + q_rw on the biases, v_h·16σ²/(3λ)
 *        (distance) or 16σ²/(3λ) (time) on x3; zero for inactive states.
 */
[[nodiscard]] ErrorVector process_noise_density(const LinearizationPoint& point,
                                                const ErrorModelConfig& config);

/**
 * @brief Discrete process noise over an interval by the trapezoidal rule,
 *        Q_d = ½ (Φ Q Φᵀ + Q) Δt (Groves 2013 eq. 3.46 in its symmetric form).
 */
[[nodiscard]] ErrorMatrix discrete_process_noise(const ErrorMatrix& phi,
                                                 const ErrorVector& q_density, double dt_s);

/**
 * @brief A fixed-size square matrix stored as its rows' non-zero entries, for
 *        products that exploit the sparsity of F (≈ 90 of 576 entries) and
 *        of Φ (the auxiliary rows have at most three). No allocation.
 * @tparam N dimension
 */
template <int N>
class SparseRows {
 public:
  /// Column-major dense matrix.
  using Matrix = Eigen::Matrix<double, N, N>;
  /// Row-major dense matrix (the operands of the products).
  using RowMajorMatrix = Eigen::Matrix<double, N, N, Eigen::RowMajor>;

  /// The non-zero entries of m (exact zeros are skipped).
  explicit SparseRows(const Matrix& m) {
    int k = 0;
    for (int r = 0; r < N; ++r) {
      start_[static_cast<std::size_t>(r)] = k;
      for (int c = 0; c < N; ++c) {
        const double v = m(r, c);
        if (v == 0.0) continue;
        col_[static_cast<std::size_t>(k)] = c;
        val_[static_cast<std::size_t>(k)] = v;
        ++k;
      }
    }
    start_[static_cast<std::size_t>(N)] = k;
  }

  /// Number of non-zero entries.
  [[nodiscard]] int nonzeros() const { return start_[static_cast<std::size_t>(N)]; }

  /// out = S · x (row-major operands; out must not alias x).
  void multiply(const RowMajorMatrix& x, RowMajorMatrix& out) const {
    for (int r = 0; r < N; ++r) {
      auto row = out.row(r);
      row.setZero();
      for (int k = start_[static_cast<std::size_t>(r)]; k < start_[static_cast<std::size_t>(r) + 1];
           ++k)
        row.noalias() += val_[static_cast<std::size_t>(k)] * x.row(col_[static_cast<std::size_t>(k)]);
    }
  }

  /// S · P · Sᵀ for a symmetric P (two sparse products; the result symmetrized).
  [[nodiscard]] Matrix sandwich(const Matrix& p) const {
    RowMajorMatrix y;
    multiply(RowMajorMatrix(p), y);        // Y = S P
    const RowMajorMatrix yt = y.transpose();  // Yᵀ = P Sᵀ
    RowMajorMatrix out;
    multiply(yt, out);                      // S P Sᵀ
    Matrix m = out;
    return 0.5 * (m + m.transpose());
  }

 private:
  std::array<int, static_cast<std::size_t>(N + 1)> start_{};
  std::array<int, static_cast<std::size_t>(N * N)> col_{};
  std::array<double, static_cast<std::size_t>(N * N)> val_{};
};

/**
 * @brief Φ = I + A + A²/2 + A³/6 (Horner's rule, sparse A = F̄Δt): the
 *        transition of one covariance interval.
 */
[[nodiscard]] ErrorMatrix transition_third_order(const ErrorMatrix& a);

/**
 * @brief A-priori 1-σ of the navigation states at the start of a filter run.
 */
struct InitialUncertainty {
  Eigen::Vector3d position_ned_m{1.0, 1.0, 2.0};        ///< δr σ
  Eigen::Vector3d velocity_ned_mps{0.1, 0.1, 0.1};      ///< δv σ
  Eigen::Vector3d attitude_ned_rad{1e-3, 1e-3, 1e-2};   ///< ψ σ
};

/**
 * @brief Initial covariance: diagonal for the navigation states and biases,
 *        the stationary GM3 covariance σ²·[[1,0,−1/3],[0,1/3,0],[−1/3,0,1]]
 *        per gravity axis (σ² on x1 alone for a random constant); zero rows
 *        and columns for inactive states.
 */
[[nodiscard]] ErrorMatrix initial_covariance(const InitialUncertainty& initial,
                                             const ErrorModelConfig& config);

/**
 * @brief How an accumulated transition over several IMU epochs is formed.
 */
enum class TransitionMode {
  /// Φ = I + A + A²/2 + A³/6 with A = F̄Δt, F̄ from the interval means of
  /// f^n, C_b^n and the nominal state (A = ∫F dt exactly, because F is
  /// linear in f^n and C_b^n): the product of the per-epoch transitions up to
  /// commutator terms, and to third order so that the δr ← b_ω chain
  /// (f Δt³/6) is kept. Fast: three 24×24 products per covariance epoch.
  kSecondOrderMean,
  /// Φ = Π_k exp(F_k dt_k) over the IMU epochs, each factor to second order
  /// (I + F_k dt_k + ½(F_k dt_k)²), F_k at the step midpoint (dense; for
  /// validation and studies).
  kProduct,
};

/**
 * @brief Accumulates the mechanization steps of one covariance interval and
 *        forms its transition matrix and discrete process noise.
 *
 * Feed it every mechanization step; costs O(1) per IMU epoch in
 * kSecondOrderMean mode (no allocation).
 */
class TransitionAccumulator {
 public:
  /// @param mode how Φ is formed
  explicit TransitionAccumulator(TransitionMode mode = TransitionMode::kSecondOrderMean)
      : mode_(mode) {}

  /// Start a new interval (empty: Φ = I, Q_d = 0).
  void reset();

  /**
   * @brief Add one mechanization step.
   * @param before   nominal state at the start of the step
   * @param after    nominal state at its end
   * @param dv_b_mps the bias-corrected velocity increment of the step, body
   * @param config   error model (used in kProduct mode at every step)
   */
  void add(const NavState& before, const NavState& after, const Eigen::Vector3d& dv_b_mps,
           const ErrorModelConfig& config);

  /// Duration of the interval so far, s.
  [[nodiscard]] double duration_s() const { return dt_; }
  /// Number of steps in the interval.
  [[nodiscard]] int steps() const { return steps_; }
  /// Interval-mean linearization point (requires at least one step).
  [[nodiscard]] LinearizationPoint mean_point() const;
  /// Transition matrix of the interval.
  [[nodiscard]] ErrorMatrix transition(const ErrorModelConfig& config) const;
  /// Discrete process noise of the interval for a transition matrix phi.
  [[nodiscard]] ErrorMatrix process_noise(const ErrorMatrix& phi,
                                          const ErrorModelConfig& config) const;

 private:
  TransitionMode mode_;
  int steps_ = 0;
  double dt_ = 0.0;
  double lat_dt_ = 0.0;
  double h_dt_ = 0.0;
  double speed_dt_ = 0.0;
  Eigen::Vector3d v_dt_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_dt_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d c_dt_ = Eigen::Matrix3d::Zero();
  ErrorMatrix product_ = ErrorMatrix::Identity();
};

/**
 * @brief The non-navigation part of the total state: the bias estimates and
 *        the gravity-process estimate that the mechanization uses.
 */
struct AuxiliaryState {
  Eigen::Vector3d accel_bias_mps2 = Eigen::Vector3d::Zero();  ///< b̂_a, body
  Eigen::Vector3d gyro_bias_radps = Eigen::Vector3d::Zero();  ///< b̂_ω, body
  /// GM3 states [x1 N,E,D; x2 N,E,D; x3 N,E,D], m/s²; x1 is δĝ.
  Eigen::Matrix<double, 9, 1> gravity = Eigen::Matrix<double, 9, 1>::Zero();

  /// δĝ N, E, D, m/s².
  [[nodiscard]] Eigen::Vector3d gravity_disturbance() const { return gravity.head<3>(); }
  /// As the 15-vector ordered like error states 9–23.
  [[nodiscard]] AuxVector to_vector() const;
  /// From the 15-vector ordered like error states 9–23.
  [[nodiscard]] static AuxiliaryState from_vector(const AuxVector& v);
};

/**
 * @brief Closed-loop correction: remove the estimated error δx from the
 *        total state (truth = estimate − error):
 *        φ −= δr_N/(M+h), λ −= δr_E/((N+h)cosφ), h += δr_D, v −= δv,
 *        C_b^n ← exp(−[ψ×]) Ĉ_b^n, b̂ −= δb, δĝ-process −= δx_g.
 */
void apply_correction(const ErrorVector& dx, NavState& nav, AuxiliaryState& aux);

/**
 * @brief The inverse of apply_correction: the estimate that has error dx
 *        about a true state (for simulations and tests).
 */
void add_error(const ErrorVector& dx, NavState& nav, AuxiliaryState& aux);

/**
 * @brief Navigation error (δr, δv, ψ) of an estimate with respect to a truth,
 *        in the definitions above (δr from the curvilinear differences at the
 *        truth, ψ the rotation vector of Ĉ Cᵀ).
 */
[[nodiscard]] NavErrorVector navigation_error(const NavState& estimate, const NavState& truth);

/**
 * @brief GNSS position observation matrix for a lever arm l_b (IMU reference
 *        point → antenna, body FRD): δr_a = δr − [l_n×] ψ, l_n = C_b^n l_b.
 *
 * The sign of the ψ column is the one these error definitions give (verified
 * by perturbation in tests/unit/test_error_state_model.cpp); METHODS.md's
 * +[l_n×] belongs to the φ-angle convention Ĉ = (I − [φ×])C.
 */
[[nodiscard]] ObservationMatrix3 observation_position(const NavState& nav,
                                                      const Eigen::Vector3d& lever_b_m);

/**
 * @brief GNSS velocity observation matrix: the antenna's earth-relative
 *        velocity v_a = v + C_b^n(ω_ib^b × l_b) − ω_ie^n × (C_b^n l_b) gives
 *        δv_a = δv + (−[(C Ω_ib l_b)×] + [ω_ie×][l_n×]) ψ + C_b^n [l_b×] δb_ω
 *        (METHODS.md's H_velocity plus the small Earth-rate term).
 * @param omega_ib_b_radps bias-corrected angular rate ω̂_ib^b at the epoch
 */
[[nodiscard]] ObservationMatrix3 observation_velocity(const NavState& nav,
                                                      const Eigen::Vector3d& omega_ib_b_radps,
                                                      const Eigen::Vector3d& lever_b_m);

/// Antenna velocity predicted from the state (formula of observation_velocity), NED.
[[nodiscard]] Eigen::Vector3d antenna_velocity(const NavState& nav,
                                               const Eigen::Vector3d& omega_ib_b_radps,
                                               const Eigen::Vector3d& lever_b_m);

/**
 * @brief Position residual y = predicted − measured antenna position, NED
 *        metres at the nominal point: y = C_b^n l_b − (fix − nav) with the
 *        exact ECEF offset; y ≈ H_position δx + noise.
 */
[[nodiscard]] Eigen::Vector3d antenna_position_residual(const NavState& nav,
                                                        const Eigen::Vector3d& lever_b_m,
                                                        const GnssFix& fix);

/**
 * @brief Discrete propagation of the auxiliary nominal over an interval with
 *        the auxiliary block of Φ (the processes' deterministic part), so that
 *        the error prior stays zero in closed loop.
 */
[[nodiscard]] AuxiliaryState propagate_auxiliary(const AuxiliaryState& aux,
                                                 const ErrorMatrix& phi);

}  // namespace strapgrav
