/**
 * @file lab_simulation.hpp
 * @brief Laboratory calibration session simulator: a strapdown IMU on a
 *        2-axis turntable inside a temperature chamber (oven), held static at
 *        a sequence of poses at a list of oven temperatures. The scenario:
 *        engine/simulation/lab_scenario.hpp; the table geometry:
 *        engine/simulation/turntable.hpp.
 *
 * Static increments are exact (at rest the specific force is the reaction to
 * gravity, and the gyros sense the earth rate; Jekeli 2001, ch. 4):
 *
 *   f^b = C_n^b · (−g^n),   ω_ib^b = C_n^b · ω_ie^n,
 *   g^n = g · (−ξ, −η, 1)ᵀ / √(1 + ξ² + η²),
 *
 * with the local scalar gravity g and the deflection of the vertical (ξ
 * north–south, η east–west component; ξ = Φ − φ, η = (Λ − λ)·cos φ, so a
 * positive ξ tilts the plumb line north and gives the gravity vector a south
 * component −g·ξ; Hofmann-Wellenhof & Moritz, Physical Geodesy, 2006, ch. 2;
 * Jekeli 2001, ch. 6). ω_ie^n is the WGS84
 * earth rate at the geodetic latitude of the site.
 *
 * Table motion between poses: both axes follow a minimum-jerk (quintic)
 * profile s(u) = 10u³ − 15u⁴ + 6u⁵ from the previous to the next angle (each
 * angle unwrapped to the equivalent nearest the previous one), so rates and
 * accelerations are continuous; the move lasts max(|Δa|, |Δb|)·1.875/ω_max
 * (1.875 = peak of s′), at least min_move_s, rounded up to whole samples.
 * The IMU records throughout; the increments of a sample inside a move are
 * the exact integrals ∫f^b dt and ∫ω_ib^b dt (types.hpp) by 5-point
 * Gauss–Legendre quadrature of the smooth profile over the sample interval
 * (error far below round-off at lab rates), with
 * ω_nb^b = (ȧ·cos b, ḃ, ȧ·sin b) and f^b = C_n^b·(−g^n). Every hold and move
 * spans an integer number of samples, so no sample straddles a corner of the
 * profile. Holds and their times are listed in poses.csv; a move is the gap
 * between consecutive holds.
 *
 * Session: at each oven temperature T_i (in order) the oven steps (or ramps
 * at ramp_c_per_min) to T_i while the table holds the home pose (level,
 * outer = inner = 0) for settle_s (plus the ramp time), then the pose
 * sequence (the selected pose sets, in order) is run `repetitions` times,
 * each pose held hold_s. The sensor temperature lags the oven air with a
 * first-order time constant τ (sensor_lag_s):
 *   dT_s/dt = (T_oven(t) − T_s)/τ, solved in closed form on each linear piece
 * of the oven profile: T_s(t0+u) = a + r·u − rτ + (T_s(t0) − a + rτ)·e^{−u/τ}.
 *
 * Sensor errors: the ImuErrorGenerator of the flight simulator (the same
 * ImuErrorSpec JSON, engine/sensors/imu_error_spec.hpp) driven by the sensor
 * temperature, plus LabErrorExtension: what makes parametric (BSC/BSSC)
 * models fail — a quadratic (second-order and cross-axis) response of each
 * accelerometer, i.e. cross-coupling that changes with pose. The
 * temperature-nonlinear bias and scale and the negative-reading scale
 * asymmetry are the ImuErrorSpec's bias_vs_temp / scale_vs_temp_ppm
 * (polynomials of any degree or tables) and scale_negative_ppm.
 */
#pragma once

#include <Eigen/Core>
#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

#include "engine/calibration/pose_log.hpp"
#include "engine/calibration/static_detection.hpp"
#include "engine/core/types.hpp"
#include "engine/simulation/lab_scenario.hpp"

namespace strapgrav {

/// Peak of the normalised minimum-jerk rate s′(u) = 30u²(1 − u)², at u = ½.
inline constexpr double kMinimumJerkPeakRate = 1.875;

/// Receives the simulated IMU samples in time order.
class LabSink {
 public:
  virtual ~LabSink() = default;
  /// One measured sample.
  virtual void imu(const ImuSample& s) = 0;
};

/**
 * @brief One simulated lab session: the schedule (holds and moves), the
 *        temperature profile, and the sensor run.
 */
class LabSimulation {
 public:
  /// Plans the session. @throws InputError on an inconsistent scenario
  explicit LabSimulation(const LabScenario& s);

  /// Runs the sensor and streams every sample to `sink`; `progress` (may be
  /// empty) receives the fraction done.
  void run(LabSink& sink, const std::function<void(double)>& progress = {}) const;

  /// The static holds (pose log), in time order.
  [[nodiscard]] const std::vector<LabHold>& holds() const { return holds_; }
  /// The scenario.
  [[nodiscard]] const LabScenario& scenario() const { return s_; }
  /// Number of samples run() produces.
  [[nodiscard]] long sample_count() const { return samples_; }
  /// Session length, s.
  [[nodiscard]] double duration_s() const { return static_cast<double>(samples_) * dt_s_; }
  /// Sample interval, s.
  [[nodiscard]] double dt_s() const { return dt_s_; }
  /// Gravity vector g^n at the site (with the deflection), m/s².
  [[nodiscard]] const Eigen::Vector3d& gravity_ned_mps2() const { return g_n_; }
  /// Earth rate ω_ie^n at the site, rad/s.
  [[nodiscard]] const Eigen::Vector3d& earth_rate_ned_radps() const { return w_ie_n_; }
  /// Oven air temperature at t_rel_s (seconds since the start), °C.
  [[nodiscard]] double oven_temperature_c(double t_rel_s) const;
  /// Sensor temperature at t_rel_s, °C.
  [[nodiscard]] double sensor_temperature_c(double t_rel_s) const;
  /// Summary written into lab.json ("summary": samples, duration, holds, gravity).
  [[nodiscard]] nlohmann::json summary() const;

 private:
  /// A piece of the schedule: a hold or a move, [k0, k1) in samples.
  struct Segment {
    long k0 = 0, k1 = 0;           // sample range: sample k covers (t_k, t_{k+1}]
    bool move = false;
    double a0 = 0, b0 = 0, a1 = 0, b1 = 0;  // table angles at start/end
    int hold = -1;                 // index into holds_ (holds)
  };
  /// A linear piece of the oven profile.
  struct OvenPiece {
    double t0_s = 0, t1_s = 0;     // relative times
    double oven0_c = 0, rate_c_per_s = 0;
    double sensor0_c = 0;          // sensor temperature at t0
  };
  void plan();
  void add_move(long& k, double& a, double& b, double a1, double b1);
  void add_hold(long& k, const LabPose& p, double a, double b, long n, int temp_index, int rep);
  void add_oven_piece(double t0_s, double t1_s, double target_c);
  [[nodiscard]] double sensor_at(const OvenPiece& p, double t_rel_s) const;

  LabScenario s_;
  double dt_s_ = 0.01;
  double azimuth_rad_ = 0.0;
  Eigen::Vector3d g_n_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_ie_n_ = Eigen::Vector3d::Zero();
  std::vector<Segment> segments_;
  std::vector<LabHold> holds_;
  std::vector<OvenPiece> oven_;
  long samples_ = 0;
};

/// Runs the session into a static-interval detector and finishes it: the
/// intervals `calibrate` finds in the session's imu.csv, without the file.
[[nodiscard]] StaticIntervalDetector run_static_detector(const LabSimulation& sim,
                                                             StaticDetectionOptions o = {});

}  // namespace strapgrav
