/**
 * @file gravity_filter.hpp
 * @brief GravityFilter, the closed-loop INS/GNSS gravimetry filter of
 *        strapgrav: the error-state Kalman filter (kalman_filter.hpp) coupled
 *        with the mechanization and the RTS smoother, and its configuration.
 *
 * ## GravityFilter in one paragraph
 * The strapdown mechanization (engine/nav/mechanization.hpp) runs at the IMU rate
 * on bias-corrected increments with gravity γ + δĝ (the fed-back estimate).
 * The covariance is propagated at a lower rate (covariance_interval_s, and at
 * every measurement epoch) with the accumulated transition of
 * TransitionAccumulator. A GNSS fix that falls inside an IMU interval splits
 * the increments at the fix time by linear interpolation (constant rate over
 * the sample), so that the update happens exactly at the fix epoch
 * (LESSONS.md, "From GNSS/INS filters"). Updates: GNSS antenna position and
 * velocity with the lever arm (gnss_observation.hpp), zero velocity and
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

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <vector>

#include "engine/core/time_interval.hpp"
#include "engine/core/types.hpp"
#include "engine/estimation/detail/estimated_gravity_model.hpp"
#include "engine/estimation/detail/stored_nominal.hpp"
#include "engine/estimation/filter_epoch.hpp"
#include "engine/estimation/filter_statistics.hpp"
#include "engine/estimation/kalman_filter.hpp"
#include "engine/estimation/measurement.hpp"
#include "engine/estimation/rts_smoother.hpp"
#include "engine/nav/error_model_config.hpp"
#include "engine/nav/error_state.hpp"
#include "engine/nav/initial_uncertainty.hpp"
#include "engine/nav/mechanization.hpp"
#include "engine/nav/transition_accumulator.hpp"

namespace strapgrav {

/// The 24-state error filter.
using ErrorStateKalmanFilter = KalmanFilter<kNumErrorStates>;

/**
 * @brief Configuration of GravityFilter. Defaults suit a fixed-wing survey
 *        with PPK GNSS at 1–10 Hz; the sensor noise has none (set
 *        model.sensor from the IMU's profile, sensor_noise.hpp).
 */
struct GravityFilterConfig {
  /// Error model, sensor noise, bias and gravity processes.
  ErrorModelConfig model{};
  /// A known part of δg the mechanization adds to normal gravity (the RTM
  /// reduction, issue 17): the measurements are reduced by it and the δg
  /// state, its process and the gravity references are of the remainder.
  /// nullptr: none. Borrowed; must outlive the filter; called from the
  /// filter's thread only.
  const DisturbanceField* known_disturbance = nullptr;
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
  /// Every GNSS position update, accepted or rejected, in time order (one per fix).
  [[nodiscard]] const std::vector<InnovationRecord>& position_innovations() const { return position_innovations_; }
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
  // Φ from the last stored epoch, row-major as the sparse products take it;
  // intervals_since_store_ = 0 means the identity.
  detail::SparseRows<kNumErrorStates>::RowMajorMatrix phi_since_store_ =
      detail::SparseRows<kNumErrorStates>::RowMajorMatrix::Identity();
  int intervals_since_store_ = 0;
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
  std::vector<InnovationRecord> position_innovations_;
  /// Consecutive rejections per measurement kind (index: bit position of the kind).
  std::array<int, 8> consecutive_rejections_{};
  /// The last rejected innovation per measurement kind.
  std::array<Eigen::Vector3d, 8> last_rejected_innovation_{};
  FilterStatistics stats_{};
  bool finished_ = false;
};

}  // namespace strapgrav
