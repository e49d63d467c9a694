/**
 * @file alignment.hpp
 * @brief Initial attitude: static coarse alignment (levelling and
 *        gyrocompassing) and in-motion alignment from GNSS velocities
 *        (optimization-based, Wahba), with the GNSS track heading as the
 *        fallback. The static periods are found by static_detector.hpp.
 *
 * ## Static coarse alignment (Groves 2013 §5.6.2; Jekeli 2001 §8.1; Titterton & Weston 2004 §10.2)
 * At rest f_b = C_n^b (0, 0, −g)ᵀ and ω_ib^b = C_n^b ω_ie^n. With the mean
 * specific force f̄ = ΣΔv/ΣΔt and rate ω̄ = ΣΔθ/ΣΔt over the static period:
 * ```
 * roll  φ = atan2(−f̄_y, −f̄_z)
 * pitch θ = atan2( f̄_x, √(f̄_y² + f̄_z²))
 * ω_h = R_y(θ) R_x(φ) ω̄ = R_z(ψ)ᵀ ω_ie^n = (Ω cosL cosψ, −Ω cosL sinψ, −Ω sinL)
 * yaw   ψ = atan2(−ω_h,y, ω_h,x)
 * ```
 * 1-σ (Groves eq. 5.108, 5.110): σ_tilt = √(σ_ba² + VRW²/T)/g,
 * σ_yaw = √(σ_bω² + ARW²/T)/(Ω cosL) ⊕ tanL·σ_tilt. Gyrocompassing needs a
 * navigation-grade gyro (σ_bω ≪ Ω cosL ≈ 5·10⁻⁵ rad/s at 50°).
 *
 * ## In-motion alignment (optimization-based alignment: Wu & Pan, IEEE TAES
 * 49(1) 2013; Silson, JGCD 34(4) 2011)
 * With b0 and n0 the body and navigation frames at the window start frozen
 * in inertial space, the velocity equation integrates to β(t) = C_{b0}^{n0} α(t):
 * ```
 * α(t) = ∫ C_b^{b0} f_b dt                                   (IMU only)
 * β(t) = C_n^{n0}(t) v(t) − v(t0) + ∫ C_n^{n0} (ω_ie × v − g) dt   (GNSS only)
 * ```
 * C_{b0}^{n0} follows from Wahba's problem over the GNSS epochs (SVD), the
 * attitude at the window end from C_b^n = C_{n0}^n C_{b0}^{n0} C_b^{b0}. The
 * heading needs horizontal acceleration (a turn, a speed change) within the
 * window; without it the tilt is kept and the heading taken from the GNSS
 * track (a crab angle of a few degrees then remains).
 */
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <span>
#include <vector>

#include "engine/nav/sensor_noise.hpp"
#include "engine/core/types.hpp"

namespace strapgrav {

/// Result of a static coarse alignment.
struct StaticAlignment {
  double roll_rad = 0.0;                                   ///< φ
  double pitch_rad = 0.0;                                  ///< θ
  double yaw_rad = 0.0;                                    ///< ψ, (−π, π]
  Eigen::Vector3d sigma_rpy_rad = Eigen::Vector3d::Zero(); ///< 1-σ of roll, pitch, yaw
  Eigen::Vector3d sigma_ned_rad = Eigen::Vector3d::Zero(); ///< 1-σ of the attitude error ψ N, E, D
  Eigen::Quaterniond q_nb = Eigen::Quaterniond::Identity();///< body → NED
  double t0_s = 0.0;                                       ///< start of the averaged period
  double t1_s = 0.0;                                       ///< end of the averaged period
  Eigen::Vector3d mean_specific_force_b = Eigen::Vector3d::Zero();  ///< f̄, m/s²
  Eigen::Vector3d mean_angular_rate_b = Eigen::Vector3d::Zero();    ///< ω̄, rad/s
};

/// Checks of the static alignment.
struct StaticAlignmentOptions {
  /// Largest accepted | ‖f̄‖ − γ |, m/s² (more: not static, or wrong units).
  double max_gravity_deviation_mps2 = 0.05;
  /// Largest accepted ‖ω̄‖, rad/s (more: the vehicle turned).
  double max_mean_rate_radps = 1e-3;
};

/**
 * @brief Static coarse alignment from a static period of IMU samples.
 * @param samples increments over consecutive intervals (≥ 2; the first
 *        sample's interval start is taken one sample interval before it)
 * @param lat_rad latitude of the period
 * @param h_m     ellipsoidal height (for γ)
 * @param noise   sensor noise model, for the σ only: the sensor's, from its
 *                profile (sensor_noise.hpp); the default is noise-free (σ 0)
 * @throws std::invalid_argument on too few samples, non-increasing or
 *         non-finite data, or data that are not static (see the options)
 */
[[nodiscard]] StaticAlignment align_static(std::span<const ImuSample> samples, double lat_rad,
                                           double h_m = 0.0, const SensorNoise& noise = {},
                                           const StaticAlignmentOptions& options = {});

/// How an in-motion alignment found the heading.
enum class HeadingSource {
  kWahba,        ///< from the IMU/GNSS vector matching (heading observable)
  kGnssTrack,    ///< from the GNSS velocity direction (crab angle unknown)
};

/// Result of an in-motion alignment.
struct MotionAlignment {
  double time_s = 0.0;                                     ///< epoch of the attitude
  double roll_rad = 0.0;                                   ///< φ
  double pitch_rad = 0.0;                                  ///< θ
  double yaw_rad = 0.0;                                    ///< ψ
  Eigen::Vector3d sigma_ned_rad = Eigen::Vector3d::Zero(); ///< 1-σ of ψ N, E, D
  Eigen::Quaterniond q_nb = Eigen::Quaterniond::Identity();///< body → NED at time_s
  HeadingSource heading = HeadingSource::kGnssTrack;       ///< heading source
  double rms_residual_mps = 0.0;                           ///< Wahba residual RMS (0 for the track method)
  int epochs = 0;                                          ///< GNSS epochs used
};

/// Options of the in-motion alignment.
struct MotionAlignmentOptions {
  /// Slowest ground speed that defines a track heading, m/s.
  double min_track_speed_mps = 5.0;
  /// Assumed 1-σ of roll and pitch of the track method (no IMU), rad (2°).
  double track_tilt_sigma_rad = 0.035;
  /// Assumed 1-σ of the track heading (crab angle), rad (3°).
  double track_heading_sigma_rad = 0.05;
  /// Largest heading σ for which the Wahba heading is used, rad (0.3°;
  /// straight flight, where only the Coriolis force of ~0.01 m/s² is
  /// horizontal, gives ≈ σ_ba/0.01 m/s², 0.6° for σ_ba = 10 µg, and falls
  /// back to the track).
  double max_wahba_heading_sigma_rad = 0.005;
  /// IMU reference point → antenna, body FRD, m (corrects the GNSS velocity).
  Eigen::Vector3d lever_arm_b_m = Eigen::Vector3d::Zero();
  /// Sensor noise model: the accelerometer bias σ sets the σ floors, tilt
  /// σ_ba/g and heading σ_ba/a_h (a_h the RMS horizontal specific force) of
  /// the windowed alignment. Set it from the sensor's profile
  /// (sensor_noise.hpp); the default is noise-free (no floors).
  SensorNoise noise{};
};

/**
 * @brief Attitude from one GNSS velocity: yaw = track atan2(v_E, v_N), pitch
 *        = flight-path angle atan2(−v_D, v_h), roll = 0, with the assumed σ
 *        of the options.
 * @throws std::invalid_argument without velocity or below min_track_speed_mps
 */
[[nodiscard]] MotionAlignment align_in_motion(const GnssFix& fix,
                                              const MotionAlignmentOptions& options = {});

/**
 * @brief Optimization-based in-motion alignment over a window (see the file
 *        comment): the attitude at the last GNSS epoch of the window.
 * @param imu  consecutive IMU samples covering the GNSS epochs used
 * @param gnss fixes with velocity inside the IMU span (≥ 3)
 * @throws std::invalid_argument on too few usable epochs or bad data
 */
[[nodiscard]] MotionAlignment align_in_motion(std::span<const ImuSample> imu,
                                              std::span<const GnssFix> gnss,
                                              const MotionAlignmentOptions& options = {});

}  // namespace strapgrav
