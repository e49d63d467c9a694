/**
 * @file static_detection.hpp
 * @brief Detection of static intervals in raw IMU data (no pose list), and
 *        their averages: the observations of multi-position calibration.
 *
 * Method (after Tedaldi, Pretto & Menegatti, "A robust and easy to implement
 * method for IMU calibration without external equipments", ICRA 2014, §IV-A,
 * with a noise-floor threshold instead of an initial static period): the
 * stream is cut into consecutive blocks of block_s; in each block the
 * sample variances of the specific force f = Δv/Δt and of the rate
 * ω = Δθ/Δt (summed over the three axes) are computed exactly (two-pass).
 * A block is static when both are below their thresholds:
 *
 *   var_f ≤ k·Q_q(var_f),   var_ω ≤ k·Q_q(var_ω),
 *
 * Q_q the q-quantile of the block variances of the whole record (the noise
 * floor: most of a lab session is static), k = threshold_factor (the
 * variance of a white-noise block of n samples scatters by √(2/(3(n−1))),
 * 8 % at n = 100, so k = 5 is far outside the noise), each floored at
 * 3·min_*_std² for noise-free data; or explicit per-axis sample-σ
 * thresholds. Consecutive static blocks form a run (a time gap > max_gap_factor
 * sample intervals breaks it); guard_blocks blocks are dropped at each end
 * (the slow start and end of a table move) and the rest is averaged WHOLE:
 *
 *   f̄ = ΣΔv / ΣΔt,   ω̄ = ΣΔθ / ΣΔt
 *
 * (LESSONS.md: calibrators that average only part of each interval double
 * their errors). The per-sample scatter is the variance pooled within the
 * blocks (insensitive to slow drift), so σ(f̄) = σ_f/√n for white noise.
 *
 * Memory: one summary per block (≈ 230 k blocks for 64 h at 1 s), the
 * samples themselves are streamed.
 */
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "engine/core/types.hpp"

namespace strapgrav {

/// Options of the static-interval detection.
struct StaticDetectionOptions {
  double block_s = 1.0;             ///< block length of the variance test, s
  double min_duration_s = 10.0;     ///< shortest interval kept (after the guard), s
  int guard_blocks = 1;             ///< blocks dropped at each end of a static run
  double threshold_factor = 5.0;    ///< variance threshold / noise floor
  double floor_quantile = 0.2;      ///< quantile of the block variances taken as the noise floor
  double accel_std_threshold_mps2 = kNaN;  ///< explicit per-axis sample σ threshold of f (NaN: automatic)
  double gyro_std_threshold_radps = kNaN;  ///< explicit per-axis sample σ threshold of ω (NaN: automatic)
  double min_accel_std_mps2 = 1e-7; ///< lower bound of the automatic f threshold (noise-free data)
  double min_gyro_std_radps = 1e-10;///< lower bound of the automatic ω threshold
  double max_gap_factor = 1.5;      ///< a sample interval longer than this × the nominal one is a gap
};

/// One static interval, averaged whole.
struct StaticAverage {
  double t_start_s = 0.0;  ///< start (time of the sample before the first one used), GPS s
  double t_end_s = 0.0;    ///< end (time of the last sample used), GPS s
  long samples = 0;        ///< samples averaged
  Eigen::Vector3d f_mps2 = Eigen::Vector3d::Zero();          ///< mean specific force ΣΔv/ΣΔt, body
  Eigen::Vector3d omega_radps = Eigen::Vector3d::Zero();     ///< mean angular rate ΣΔθ/ΣΔt, body
  Eigen::Vector3d f_std_mps2 = Eigen::Vector3d::Zero();      ///< per-sample σ of f (pooled within blocks)
  Eigen::Vector3d omega_std_radps = Eigen::Vector3d::Zero(); ///< per-sample σ of ω (pooled within blocks)
  double temp_mean_c = kNaN;  ///< mean sensor temperature (NaN without temp_c)
  double temp_min_c = kNaN;   ///< minimum sensor temperature
  double temp_max_c = kNaN;   ///< maximum sensor temperature

  /// Length ΣΔt, s.
  [[nodiscard]] double duration_s() const { return t_end_s - t_start_s; }
  /// 1-σ of the mean specific force (white noise: σ_f/√n), m/s².
  [[nodiscard]] Eigen::Vector3d f_sigma_mps2() const;
  /// 1-σ of the mean rate, rad/s.
  [[nodiscard]] Eigen::Vector3d omega_sigma_radps() const;
  /// Mid time, GPS s.
  [[nodiscard]] double t_mid_s() const { return 0.5 * (t_start_s + t_end_s); }
};

/**
 * @brief Streaming static-interval detector: add() every sample in time
 *        order, then finish() once, then intervals() as often as needed.
 */
class StaticIntervalDetector {
 public:
  /// @throws InputError on invalid options
  explicit StaticIntervalDetector(StaticDetectionOptions o = {});

  /// Adds one sample (strictly increasing time).
  void add(const ImuSample& s);
  /// Ends the stream: classifies the blocks (thresholds fixed here).
  void finish();

  /**
   * @brief The static intervals, averaged whole; a static run longer than
   *        max_chunk_s is cut into consecutive chunks of about max_chunk_s
   *        (whole blocks), e.g. for a temperature curve along a long hold.
   * @throws std::logic_error before finish()
   */
  [[nodiscard]] std::vector<StaticAverage> intervals(
      double max_chunk_s = std::numeric_limits<double>::infinity()) const;

  /**
   * @brief Average of the blocks that lie wholly within [t0_s, t1_s] and are
   *        not separated by a gap (for a known hold window); samples = 0
   *        when there is none. Does not require the blocks to be static.
   */
  [[nodiscard]] StaticAverage average_window(double t0_s, double t1_s) const;

  /// Variance threshold of f used (sum over axes), (m/s²)².
  [[nodiscard]] double accel_variance_threshold() const { return thr_f_; }
  /// Variance threshold of ω used (sum over axes), (rad/s)².
  [[nodiscard]] double gyro_variance_threshold() const { return thr_w_; }
  /// Nominal sample interval (the first one), s.
  [[nodiscard]] double nominal_dt_s() const { return dt_nom_; }
  /// Samples added.
  [[nodiscard]] long samples() const { return count_; }
  /// True when the data carried temperatures.
  [[nodiscard]] bool has_temperature() const { return has_temp_; }

 private:
  struct Block {
    double t0 = 0, t1 = 0;
    long n = 0;
    Eigen::Vector3d sum_dv = Eigen::Vector3d::Zero(), sum_dth = Eigen::Vector3d::Zero();
    double sum_dt = 0;
    Eigen::Vector3d m2_f = Eigen::Vector3d::Zero(), m2_w = Eigen::Vector3d::Zero();
    double var_f = 0, var_w = 0;
    double temp_sum = 0, temp_min = 0, temp_max = 0;
    long temp_n = 0;
    bool gap_before = false;
    bool is_static = false;
  };
  struct Pending {
    double t, dt, temp;
    Eigen::Vector3d dv, dth;
  };
  void close_block();
  [[nodiscard]] StaticAverage combine(std::size_t i0, std::size_t i1) const;

  StaticDetectionOptions o_;
  std::vector<Block> blocks_;
  std::vector<Pending> buf_;
  double last_t_ = kNaN;
  double dt_nom_ = kNaN;
  long block_n_ = 0;
  long count_ = 0;
  bool gap_pending_ = false;
  bool finished_ = false;
  bool has_temp_ = false;
  double thr_f_ = 0.0, thr_w_ = 0.0;
};

/// Detects and averages the static intervals of a sample vector.
[[nodiscard]] std::vector<StaticAverage> detect_static_intervals(const std::vector<ImuSample>& imu,
                                                                  const StaticDetectionOptions& o = {});

/**
 * @brief Groups intervals into distinct poses: two intervals are the same
 *        pose when their mean specific forces are within max_angle_rad.
 * @return for each interval the index of its pose (0, 1, …, in order of first appearance)
 */
[[nodiscard]] std::vector<int> group_poses(const std::vector<StaticAverage>& intervals,
                                           double max_angle_rad);

}  // namespace strapgrav
