/**
 * @file gnss_error_model.hpp
 * @brief Error model of the GNSS solution for the flight simulator:
 *        white and time-correlated (first-order Gauss–Markov) position
 *        errors, white velocity errors, outages and outliers.
 *
 * Typical kinematic carrier-phase (PPK/PPP) solutions of survey flights have
 * 1–2 cm horizontal and 2–4 cm vertical white noise plus errors correlated
 * over minutes (residual troposphere, orbit and ambiguity effects), and
 * Doppler velocities of a few mm/s; the defaults follow that class.
 * Errors are drawn in NED and applied to the geodetic coordinates with the
 * radii of curvature: Δφ = e_N/(M + h), Δλ = e_E/((N + h) cos φ), Δh = −e_D.
 */
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "engine/formats/json_reader.hpp"
#include "engine/core/types.hpp"
#include "engine/sensors/detail/random_streams.hpp"

namespace strapgrav {

/// A period without GNSS fixes.
struct GnssOutage {
  double start_s;     ///< start, relative to the scenario start, s
  double duration_s;  ///< length, s (> 0)
};

/**
 * @brief GNSS error specification.
 *
 * JSON keys (all optional, strict; vectors [n, e, d] or one number for all):
 * | key | unit | meaning |
 * |---|---|---|
 * | rate_hz | Hz | solution rate (0 < rate ≤ 100) |
 * | white_pos_m | m | 1-σ white position noise, NED |
 * | white_vel_mps | m/s | 1-σ white velocity noise, NED |
 * | corr_pos_m | m | 1-σ (stationary) correlated position error, NED |
 * | corr_time_s | s | its correlation time (> 0) |
 * | outages | [{start_s, duration_s}] | periods without fixes |
 * | ideal | bool | error-free fixes (sigmas 1 mm, 1 mm/s) |
 * | outlier_prob | – | probability per fix of an outlier (0…1) |
 * | outlier_m | m | outlier size: a position jump of this length in a random direction |
 */
struct GnssErrorSpec {
  double rate_hz = 1.0;                                       ///< fixes per second
  Eigen::Vector3d white_pos_m{0.01, 0.01, 0.02};              ///< white position σ, NED, m
  Eigen::Vector3d white_vel_mps{0.005, 0.005, 0.01};          ///< white velocity σ, NED, m/s
  Eigen::Vector3d corr_pos_m{0.01, 0.01, 0.02};               ///< Gauss–Markov position σ, NED, m
  double corr_time_s = 300.0;                                 ///< its correlation time, s
  std::vector<GnssOutage> outages;                            ///< periods without fixes
  bool ideal = false;                                         ///< no errors
  double outlier_prob = 0.0;                                  ///< outlier probability per fix
  double outlier_m = 5.0;                                     ///< outlier magnitude, m
};

/// Reads a GnssErrorSpec strictly (calls o.finish()).
/// @throws InputError naming the field path
[[nodiscard]] GnssErrorSpec gnss_error_spec_from_json(JsonObject& o);

/// The spec as JSON (complete; round-trips).
[[nodiscard]] nlohmann::json to_json(const GnssErrorSpec& s);

/// 1-σ position of an ideal fix, m (tiny but positive, so filters stay regular).
inline constexpr double kIdealGnssSigmaPos_m = 1e-3;
/// 1-σ velocity of an ideal fix, m/s.
inline constexpr double kIdealGnssSigmaVel_mps = 1e-3;

/**
 * @brief Turns true antenna fixes into measured ones, fix by fix, in time
 *        order. Random streams per process (std::mt19937_64, seeded through
 *        SplitMix64), so switching one term off leaves the others unchanged;
 *        the outlier draws are made for every fix, so outlier_prob does not
 *        change the noise realisation either.
 */
class GnssErrorGenerator {
 public:
  /// @throws InputError if the spec is inconsistent
  GnssErrorGenerator(const GnssErrorSpec& s, std::uint64_t seed);

  /// True when t_rel_s (relative to the scenario start) lies in an outage
  /// [start_s, start_s + duration_s).
  [[nodiscard]] bool in_outage(double t_rel_s) const;

  /**
   * @brief The measured fix: truth plus white and Gauss–Markov position
   *        errors (and an occasional outlier) and white velocity errors
   *        (only if the truth has a velocity); sigma_pos_ned_m =
   *        √(white² + corr²), sigma_vel_ned_mps = white (NaN without a
   *        velocity), both floored at 1 mm, 1 mm/s (outliers are not in
   *        the sigmas). The Gauss–Markov state is propagated over the
   *        time since the previous fix (exactly, any spacing), starting from
   *        its stationary distribution. Ideal: the truth with 1 mm / 1 mm/s
   *        sigmas.
   */
  GnssFix apply(const GnssFix& truth);

  /// The NED position error added to the last fix, m (diagnostics, tests).
  [[nodiscard]] const Eigen::Vector3d& last_pos_error_ned_m() const { return last_error_; }
  /// True when the last fix carried an outlier.
  [[nodiscard]] bool last_was_outlier() const { return last_outlier_; }
  /// The specification.
  [[nodiscard]] const GnssErrorSpec& spec() const { return spec_; }

 private:
  GnssErrorSpec spec_;
  detail::NormalStream white_pos_rng_, corr_rng_, vel_rng_, outlier_rng_;
  Eigen::Vector3d corr_ = Eigen::Vector3d::Zero();
  bool started_ = false;
  double last_time_s_ = 0.0;
  Eigen::Vector3d last_error_ = Eigen::Vector3d::Zero();
  bool last_outlier_ = false;
};

}  // namespace strapgrav
