/**
 * @file kalman_filter.hpp
 * @brief The error-state extended Kalman filter of strapgrav: a fixed-size
 *        linear Kalman filter (predict, Joseph-form update with χ² gating)
 *        and GravityFilter, the closed-loop INS/GNSS gravimetry filter that
 *        couples it with the mechanization and the RTS smoother.
 *
 * ## GravityFilter in one paragraph
 * The strapdown mechanization (engine/mechanization.hpp) runs at the IMU rate
 * on bias-corrected increments with gravity γ + δĝ (the fed-back estimate).
 * The covariance is propagated at a lower rate (covariance_interval_s, and at
 * every measurement epoch) with the accumulated transition of
 * TransitionAccumulator. A GNSS fix that falls inside an IMU interval splits
 * the increments at the fix time by linear interpolation (constant rate over
 * the sample), so that the update happens exactly at the fix epoch
 * (LESSONS.md, "From GNSS/INS filters"). Updates: GNSS antenna position and
 * velocity with the lever arm (error_state_model.hpp), zero velocity and
 * optionally zero angular rate on declared static periods; each is gated by
 * the χ² test of its normalized innovation, rejections are reported. After the
 * updates of an epoch the estimate is fed back (closed loop) and the epoch is
 * stored for the RTS smoother (rts_smoother.hpp), which yields the smoothed
 * navigation state, biases and gravity disturbance with their σ.
 *
 * Nothing is allocated per IMU epoch: all matrices are fixed-size, the
 * pending-fix queue and the smoother's record blocks are reused. The
 * covariance products exploit the sparsity of F and Φ (SparseRows).
 *
 * Cost (tests/bench/bench_filter.cpp, one core, CPU time): mechanization
 * ≈ 0.2 µs per IMU epoch, transition accumulation 0.02 µs, covariance
 * prediction ≈ 5.6 µs per covariance epoch, GNSS update ≈ 7 µs, smoother
 * ≈ 20 µs per stored epoch. A 6-hour 300 Hz flight (6.48 M epochs, 10 Hz
 * covariance, 1 Hz GNSS, epochs stored every 1 s): ≈ 4.5 s for filter and
 * smoother, 215 MB peak; stored at every covariance epoch ≈ 14 s (of which
 * ≈ 6 s kernel time for the 2 GB spill file), 0.5 GB peak (10 h: 0.5 GB).
 */
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <deque>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/core/time_interval.hpp"
#include "engine/nav/error_state_model.hpp"
#include "engine/earth/gravity_model.hpp"
#include "engine/nav/mechanization.hpp"
#include "engine/estimation/rts_smoother.hpp"
#include "engine/core/types.hpp"

namespace strapgrav {

/// χ² quantile, 3 degrees of freedom, p = 0.999.
inline constexpr double kChi2Dof3P999 = 16.266;
/// χ² quantile, 3 degrees of freedom, p = 0.9999 (the default gate).
inline constexpr double kChi2Dof3P9999 = 21.108;

/// Outcome of one measurement update.
template <int M>
struct UpdateResult {
  bool accepted = false;                                  ///< false: gated out, state unchanged
  double chi2 = 0.0;                                      ///< νᵀ S⁻¹ ν
  Eigen::Matrix<double, M, 1> innovation = Eigen::Matrix<double, M, 1>::Zero();  ///< ν = y − H x
};

/**
 * @brief Linear Kalman filter with N states and fixed-size matrices.
 *
 * predict: x ← Φx, P ← ΦPΦᵀ + Q_d. update: ν = y − Hx, S = HPHᵀ + R,
 * K = PHᵀS⁻¹, x ← x + Kν, P ← (I − KH) P (I − KH)ᵀ + K R Kᵀ (Joseph form,
 * Bucy & Joseph 1968; Groves 2013 eq. 3.58), P symmetrized.
 */
template <int N>
class KalmanFilter {
 public:
  /// State vector.
  using Vector = Eigen::Matrix<double, N, 1>;
  /// State matrix.
  using Matrix = Eigen::Matrix<double, N, N>;

  /// Zero state and covariance.
  KalmanFilter() = default;

  /**
   * @param x0 initial state
   * @param p0 initial covariance (symmetric, finite, non-negative diagonal)
   * @throws std::invalid_argument otherwise
   */
  KalmanFilter(const Vector& x0, const Matrix& p0) : x_(x0), p_(p0) {
    if (!x0.allFinite() || !p0.allFinite())
      throw std::invalid_argument("KalmanFilter: non-finite initial state or covariance");
    if ((p0 - p0.transpose()).cwiseAbs().maxCoeff() > kSymmetryTolerance * p0.cwiseAbs().maxCoeff())
      throw std::invalid_argument("KalmanFilter: initial covariance not symmetric");
    if (p0.diagonal().minCoeff() < 0.0)
      throw std::invalid_argument("KalmanFilter: initial covariance has a negative variance");
  }

  /// x ← Φx, P ← ΦPΦᵀ + Q_d (sparse products when Φ is at most 60 % full).
  void predict(const Matrix& phi, const Matrix& qd) {
    x_ = (phi * x_).eval();
    const SparseRows<N> sparse(phi);
    if (sparse.nonzeros() <= kSparseFraction * N * N) {
      p_ = sparse.sandwich(p_);
    } else {
      Matrix tmp;
      tmp.noalias() = phi * p_;
      p_.noalias() = tmp * phi.transpose();
    }
    p_ += qd;
    p_ = (0.5 * (p_ + p_.transpose())).eval();
  }

  /**
   * @brief Measurement update y = H x + v, v ~ N(0, R), with χ² gating.
   * @param gate_chi2 reject when νᵀS⁻¹ν exceeds it; ≤ 0 disables gating
   * @throws std::invalid_argument on a non-finite y, H or R, or when S is
   *         not positive definite (e.g. a zero σ)
   */
  template <int M>
  UpdateResult<M> update(const Eigen::Matrix<double, M, N>& h,
                         const Eigen::Matrix<double, M, 1>& y,
                         const Eigen::Matrix<double, M, M>& r, double gate_chi2) {
    if (!y.allFinite() || !h.allFinite() || !r.allFinite())
      throw std::invalid_argument("KalmanFilter::update: non-finite measurement, H or R");
    UpdateResult<M> out;
    out.innovation = y - h * x_;
    const Eigen::Matrix<double, N, M> pht = p_ * h.transpose();
    Eigen::Matrix<double, M, M> s = h * pht + r;
    s = (0.5 * (s + s.transpose())).eval();
    const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(s);
    if (llt.info() != Eigen::Success)
      throw std::invalid_argument(
          "KalmanFilter::update: innovation covariance not positive definite (zero or negative "
          "measurement σ?)");
    out.chi2 = out.innovation.dot(llt.solve(out.innovation));
    if (gate_chi2 > 0.0 && out.chi2 > gate_chi2) return out;
    const Eigen::Matrix<double, N, M> k = llt.solve(pht.transpose()).transpose();
    x_ += k * out.innovation;
    Matrix ikh = -k * h;
    ikh.diagonal().array() += 1.0;
    Matrix tmp;
    tmp.noalias() = ikh * p_;
    p_.noalias() = tmp * ikh.transpose();
    p_.noalias() += k * r * k.transpose();
    p_ = (0.5 * (p_ + p_.transpose())).eval();
    out.accepted = true;
    return out;
  }

  /// State estimate.
  [[nodiscard]] const Vector& x() const { return x_; }
  /// Covariance.
  [[nodiscard]] const Matrix& P() const { return p_; }
  /// Set the state to zero (after closed-loop feedback).
  void reset_state() { x_.setZero(); }

 private:
  /// Relative asymmetry of an initial covariance accepted as rounding.
  static constexpr double kSymmetryTolerance = 1e-12;
  /// Largest fill of Φ for which the sparse products are used.
  static constexpr double kSparseFraction = 0.6;
  Vector x_ = Vector::Zero();
  Matrix p_ = Matrix::Zero();
};

/// The 24-state error filter.
using ErrorStateKalmanFilter = KalmanFilter<kNumErrorStates>;

/// Kind of a measurement.
enum class MeasurementKind : std::uint8_t {
  kPosition = 1,      ///< GNSS antenna position
  kVelocity = 2,      ///< GNSS antenna velocity
  kZeroVelocity = 4,  ///< ZUPT
  kZeroRate = 8,      ///< zero angular rate w.r.t. the Earth (ZARU)
  kGravityReference = 16,  ///< known gravity disturbance at a parking position
};

/// A measurement the χ² gate rejected.
struct RejectedMeasurement {
  double time_s = 0.0;                                    ///< epoch
  MeasurementKind kind = MeasurementKind::kPosition;      ///< which one
  double chi2 = 0.0;                                      ///< its νᵀS⁻¹ν
  Eigen::Vector3d innovation = Eigen::Vector3d::Zero();   ///< ν (m, m/s or rad/s)
};


/**
 * @brief Configuration of GravityFilter. Defaults suit a fixed-wing survey
 *        with a navigation-grade IMU and PPK GNSS at 1–10 Hz.
 */
struct GravityFilterConfig {
  /// Error model, sensor noise, bias and gravity processes.
  ErrorModelConfig model{};
  /// A-priori σ of the navigation states (set the attitude from the alignment).
  InitialUncertainty initial{};
  /// IMU reference point → GNSS antenna, body FRD, m.
  Eigen::Vector3d lever_arm_b_m = Eigen::Vector3d::Zero();
  /// Longest covariance propagation step, s (also ends at every measurement).
  double covariance_interval_s = 0.1;
  /// How the accumulated transition is formed.
  TransitionMode transition = TransitionMode::kSecondOrderMean;
  /// Longest accepted IMU sample interval, s (a longer one is a data gap).
  double max_imu_interval_s = 0.1;
  /// Use the GNSS velocity when the fix has one.
  bool use_gnss_velocity = true;
  /// Position σ N, E, D when the fix gives none, m.
  Eigen::Vector3d default_sigma_pos_ned_m{0.02, 0.02, 0.04};
  /// Velocity σ N, E, D when the fix gives none, m/s.
  Eigen::Vector3d default_sigma_vel_ned_mps{0.01, 0.01, 0.02};
  /// χ² gate of every 3-D update; ≤ 0 disables gating.
  double gate_chi2 = kChi2Dof3P9999;
  /// Gate recovery: after this many consecutive rejections of one kind of
  /// measurement whose innovations change smoothly (each within half the
  /// previous one's size of it; an outlier breaks the run) the next one is
  /// applied with its covariance inflated by
  /// χ²/gate, so that it sits on the gate (0 disables). A gate alone locks a
  /// filter out once its error outgrows its covariance (e.g. a gravity
  /// disturbance the process model cannot follow on the ground): every later
  /// fix is rejected and the solution never returns. Isolated outliers never
  /// reach the count; a persistent disagreement pulls the state back
  /// gradually, each inflated update carrying at most a gate's worth of
  /// information.
  int gate_recovery_after = 5;
  /// Interval of zero-velocity updates on static periods, s.
  double zupt_interval_s = 1.0;
  /// σ of a zero-velocity update (vibration of the parked aircraft), m/s.
  double zupt_sigma_mps = 0.01;
  /// Also apply zero-angular-rate updates on static periods.
  bool use_zaru = false;
  /// σ of the mean angular rate on a static period beyond the ARW, rad/s.
  double zaru_sigma_radps = 1e-6;
  /// Store an epoch for the smoother at least this often, s (and at every
  /// measurement epoch); 0 stores every covariance epoch. Each stored epoch
  /// costs ≈ 10 kB and ≈ 20 µs of smoothing: 1 s (or the GNSS interval) is
  /// plenty for a product low-passed at 100+ s; 0 at 10 Hz triples the
  /// smoother's share and spills gigabytes on long flights.
  double store_interval_s = 1.0;
  /// Smoother memory budget and spill directory.
  SmootherStorage storage{};

  /// Throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/**
 * @brief One output epoch of the filter or the smoother.
 */
struct FilterEpoch {
  double time_s = 0.0;                              ///< GPS s
  NavState nav{};                                   ///< navigation state of the IMU point
  AuxiliaryState aux{};                             ///< biases and gravity process; δg = aux.gravity_disturbance()
  ErrorVector sigma = ErrorVector::Zero();          ///< 1-σ of every error state (smoothed or filtered)
  ErrorVector sigma_filtered = ErrorVector::Zero(); ///< forward-filter 1-σ (P⁺)
  Eigen::Vector3d gravity_filtered_mps2 = Eigen::Vector3d::Zero();  ///< forward-filter δĝ
  /// Smoothed cross-covariance Cov(δg_k, δg_{k+1}) of the δg N, E, D errors
  /// with the next stored epoch, (m/s²)² (zero at the last epoch and for
  /// filtered output): with σ it gives the correlation of consecutive
  /// errors, which a low-pass of the product needs for its σ.
  Eigen::Matrix3d gravity_lag_covariance = Eigen::Matrix3d::Zero();
  std::uint8_t measurements = 0;                    ///< MeasurementKind bits applied at the epoch
};

/// Counters of a filter run.
struct FilterStatistics {
  std::size_t imu_samples = 0;          ///< IMU samples processed
  std::size_t split_samples = 0;        ///< samples split at a GNSS epoch
  std::size_t covariance_epochs = 0;    ///< covariance propagations
  std::size_t position_updates = 0;     ///< accepted GNSS position updates
  std::size_t velocity_updates = 0;     ///< accepted GNSS velocity updates
  std::size_t zupt_updates = 0;         ///< accepted zero-velocity updates
  std::size_t zaru_updates = 0;         ///< accepted zero-rate updates
  std::size_t gravity_reference_updates = 0;  ///< accepted gravity-reference updates
  std::size_t rejected = 0;             ///< gated-out updates (see rejected())
  std::size_t gate_recoveries = 0;      ///< updates applied inflated after a run of rejections
  std::size_t unused_fixes = 0;         ///< fixes after the last IMU sample
  std::size_t stored_epochs = 0;        ///< epochs stored for the smoother
  std::size_t spilled_epochs = 0;       ///< of which spilled to disk
  std::size_t smoother_buffer_bytes = 0;///< memory of the smoother's record buffer
};

namespace detail {
/// The mechanization's gravity: normal gravity (the cached expansion of
/// NormalGravityModel) plus the fed-back δĝ.
class EstimatedGravityModel final : public GravityModel {
 public:
  /// δĝ N, E, D, m/s².
  Eigen::Vector3d disturbance = Eigen::Vector3d::Zero();
  /// γ(φ, h) + δĝ in NED, m/s².
  [[nodiscard]] Eigen::Vector3d gravity_ned(double lat_rad, double lon_rad,
                                            double h_m) const override;

 private:
  NormalGravityModel normal_;
};

/// The total state stored with each smoother epoch (raw doubles).
struct StoredNominal {
  double time_s;              ///< epoch, GPS s
  double lat_rad;             ///< latitude
  double lon_rad;             ///< longitude
  double h_m;                 ///< ellipsoidal height
  double vel[3];              ///< velocity N, E, D
  double q[4];                ///< attitude quaternion w, x, y, z
  double aux[kNumAuxStates];  ///< AuxiliaryState::to_vector()
  std::uint8_t measurements;  ///< MeasurementKind bits of the epoch
};
}  // namespace detail

/// Called in the smoother's backward pass (time decreasing) with each epoch,
/// its smoother gain A_k (zero at the last epoch) and P^s_k: what a
/// functional of several epochs needs for its covariance (lowpass_variance.hpp).
using SmootherObserver =
    std::function<void(const FilterEpoch& epoch, const ErrorMatrix& gain, const ErrorMatrix& p_smoothed)>;

/**
 * @brief Closed-loop 24-state INS/GNSS gravimetry filter with RTS smoothing.
 *
 * Feed IMU samples and GNSS fixes in time order (a fix may be given before
 * the IMU sample whose interval contains it, or after the sample that ends
 * at its time); declare static periods before the filter reaches them; call
 * smooth() once at the end.
 */
class GravityFilter {
 public:
  /**
   * @param config  filter configuration (validated)
   * @param initial navigation state at the start (e.g. from the alignment);
   *                its time is the start of the first IMU sample's interval
   * @param aux     initial bias and gravity estimates
   */
  GravityFilter(const GravityFilterConfig& config, const NavState& initial,
                const AuxiliaryState& aux = {});

  /**
   * @brief Declare a static period for zero-velocity (and zero-rate) updates.
   * @throws std::invalid_argument when t1 ≤ t0 or t1 is already behind the filter
   */
  void add_static_interval(const TimeInterval& interval);

  /**
   * @brief Declare a known gravity disturbance over (part of) a static
   *        period: a δg pseudo-measurement at every zero-velocity epoch in
   *        the interval. On the ground δg_D and the Z-accelerometer bias (and
   *        δg_N/E and the tilt) cannot be told apart; the reference fixes
   *        the split. NaN components are left unconstrained.
   * @param dg_ned_mps2 reference δg N, E, D
   * @param sigma_mps2  its 1-σ per component (> 0)
   */
  void add_gravity_reference(const TimeInterval& interval, const Eigen::Vector3d& dg_ned_mps2,
                             const Eigen::Vector3d& sigma_mps2);

  /**
   * @brief Process one IMU sample (increments over (t_prev, time_s]).
   * @throws std::invalid_argument on non-finite values, a time not after the
   *         previous one, or an interval longer than max_imu_interval_s
   */
  void add_imu(const ImuSample& sample);

  /**
   * @brief Add a GNSS fix (antenna position, optional velocity and σ).
   * @throws std::invalid_argument on non-finite position, σ ≤ 0, a time not
   *         after the previous fix, or a time behind the IMU
   */
  void add_gnss(const GnssFix& fix);

  /**
   * @brief Called at every stored epoch during the forward pass with the
   *        filtered state (sigma = sigma_filtered).
   */
  void set_filtered_sink(std::function<void(const FilterEpoch&)> sink) {
    filtered_sink_ = std::move(sink);
  }

  /// Order of the smoothed output.
  enum class Order { kForward, kReverse };

  /**
   * @brief Finish the forward pass and run the RTS smoother; `sink` gets
   *        every stored epoch, smoothed. kForward buffers the results in
   *        memory (≈ 0.6 kB an epoch), kReverse streams them newest first.
   *        May be called once; the filter accepts no data afterwards.
   */
  void smooth(const std::function<void(const FilterEpoch&)>& sink, Order order = Order::kForward,
              const SmootherObserver& observer = {});

  /// Current (filtered) navigation state.
  [[nodiscard]] const NavState& navigation() const { return nav_; }
  /// Current bias and gravity estimates.
  [[nodiscard]] const AuxiliaryState& auxiliary() const { return aux_; }
  /// Current error covariance.
  [[nodiscard]] const ErrorMatrix& covariance() const { return kf_.P(); }
  /// Counters.
  [[nodiscard]] FilterStatistics statistics() const;
  /// The measurements the gate rejected, in time order.
  [[nodiscard]] const std::vector<RejectedMeasurement>& rejected() const { return rejected_; }
  /// The configuration.
  [[nodiscard]] const GravityFilterConfig& config() const { return config_; }

 private:
  void step(const ImuSample& part);
  void handle_epoch();
  void close_interval();
  void update_gnss(const GnssFix& fix);
  void update_zero_velocity();
  void update_zero_rate();
  template <int M>
  void apply_update(MeasurementKind kind, const Eigen::Matrix<double, M, kNumErrorStates>& h,
                    const Eigen::Matrix<double, M, 1>& y, const Eigen::Matrix<double, M, M>& r,
                    std::size_t& counter);
  void store_epoch(const ErrorVector& fed_back);
  [[nodiscard]] bool in_static(double t);
  void require_open(const char* what) const;

  GravityFilterConfig config_;
  NavState nav_;
  AuxiliaryState aux_;
  detail::EstimatedGravityModel gravity_;
  MechanizationCache mech_cache_;
  ErrorStateKalmanFilter kf_;
  TransitionAccumulator acc_;
  ErrorMatrix phi_since_store_ = ErrorMatrix::Identity();
  ErrorMatrix p_prior_ = ErrorMatrix::Zero();
  std::uint8_t epoch_flags_ = 0;  // accepted updates since the last store
  ImuSample prev_part_{};
  bool have_prev_ = false;
  Eigen::Vector3d last_rate_b_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d dtheta_static_ = Eigen::Vector3d::Zero();  // since the last zero update
  double dt_static_ = 0.0;
  std::deque<GnssFix> pending_;
  double last_fix_time_ = -std::numeric_limits<double>::infinity();
  std::vector<TimeInterval> static_;
  struct GravityReference {
    TimeInterval interval;
    Eigen::Vector3d dg_ned_mps2;
    Eigen::Vector3d sigma_mps2;
  };
  std::vector<GravityReference> references_;
  void update_gravity_reference(double t);
  std::size_t static_index_ = 0;
  double last_zupt_time_ = -std::numeric_limits<double>::infinity();
  double last_store_time_ = -std::numeric_limits<double>::infinity();
  RtsSmoother<kNumErrorStates, detail::StoredNominal> smoother_;
  std::function<void(const FilterEpoch&)> filtered_sink_;
  std::vector<RejectedMeasurement> rejected_;
  /// Consecutive rejections per measurement kind (index: bit position of the kind).
  std::array<int, 8> consecutive_rejections_{};
  /// The last rejected innovation per measurement kind.
  std::array<Eigen::Vector3d, 8> last_rejected_innovation_{};
  FilterStatistics stats_{};
  bool finished_ = false;
};

}  // namespace strapgrav
