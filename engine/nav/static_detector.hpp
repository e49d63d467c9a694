/**
 * @file static_detector.hpp
 * @brief Detection of static periods for the alignment: windows of IMU data
 *        whose scatter is below thresholds and whose means look like gravity
 *        and the Earth rate, optionally confirmed by slow GNSS fixes.
 */
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "engine/core/time_interval.hpp"
#include "engine/core/types.hpp"

namespace strapgrav {

/// Thresholds of the static-period detection.
struct StaticDetectionConfig {
  /// Window length of the variance test, s.
  double window_s = 1.0;
  /// Largest per-axis sample σ of the specific force in a window, m/s².
  double max_accel_std_mps2 = 0.05;
  /// Largest per-axis sample σ of the angular rate in a window, rad/s.
  double max_gyro_std_radps = 2e-3;
  /// Largest | ‖f̄‖ − g₀ | of a window mean, m/s² (g₀ = 9.80665).
  double max_gravity_deviation_mps2 = 0.1;
  /// Largest ‖ω̄‖ of a window mean, rad/s.
  double max_mean_rate_radps = 5e-3;
  /// Shortest static period reported, s.
  double min_duration_s = 30.0;
  /// A longer interval between IMU samples breaks a period, s.
  double max_gap_s = 0.5;
  /// Largest GNSS ground speed ‖v‖ of a static epoch, m/s.
  double max_gnss_speed_mps = 0.1;
  /// A longer interval between GNSS fixes breaks a GNSS-static run, s.
  double max_gnss_gap_s = 5.0;
};

/**
 * @brief Streaming static-period detector on IMU data alone: windows whose
 *        specific-force and rate scatter are below the thresholds and whose
 *        means look like gravity and the Earth rate, merged into periods.
 *        (Uniform straight motion cannot be told from rest by an IMU; use
 *        the GNSS variant when GNSS is available.)
 */
class StaticDetector {
 public:
  /// @param config thresholds (validated)
  explicit StaticDetector(const StaticDetectionConfig& config = {});
  /// Add the next sample (time order).
  void add(const ImuSample& s);
  /// Close the last window and period; returns all periods found.
  [[nodiscard]] std::vector<TimeInterval> finish();

 private:
  void close_window();
  void close_period();

  StaticDetectionConfig config_;
  double last_time_ = kNaN;
  double window_start_ = kNaN;
  int n_ = 0;
  Eigen::Vector3d sum_f_ = Eigen::Vector3d::Zero(), sum_f2_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_w_ = Eigen::Vector3d::Zero(), sum_w2_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_dv_ = Eigen::Vector3d::Zero(), sum_dth_ = Eigen::Vector3d::Zero();
  double sum_dt_ = 0.0;
  Eigen::Vector3d shift_f_ = Eigen::Vector3d::Zero(), shift_w_ = Eigen::Vector3d::Zero();
  bool in_period_ = false;
  double period_start_ = 0.0, period_end_ = 0.0;
  std::vector<TimeInterval> periods_;
};

/// Static periods of IMU data alone (StaticDetector over the samples).
[[nodiscard]] std::vector<TimeInterval> find_static_periods(std::span<const ImuSample> imu,
                                                            const StaticDetectionConfig& config = {});

/**
 * @brief Static periods confirmed by GNSS: the IMU periods intersected with
 *        the runs of fixes whose speed is at most max_gnss_speed_mps (fixes
 *        without velocity break a run), at least min_duration_s long.
 */
[[nodiscard]] std::vector<TimeInterval> find_static_periods(std::span<const ImuSample> imu,
                                                            std::span<const GnssFix> gnss,
                                                            const StaticDetectionConfig& config = {});

}  // namespace strapgrav
