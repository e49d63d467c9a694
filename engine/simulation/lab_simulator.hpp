/**
 * @file lab_simulator.hpp
 * @brief Laboratory calibration session simulator: a strapdown IMU on a
 *        2-axis turntable inside a temperature chamber (oven), held static at
 *        a sequence of poses at a list of oven temperatures.
 *
 * Geometry. The table has a horizontal outer axis pointing at the azimuth
 * α_T (clockwise from north) and an inner axis, perpendicular to it, carried
 * by the outer frame; with outer angle a and inner angle b the IMU attitude is
 *
 *   C_b^n = R_z(α_T) · R_x(a) · R_y(b)          (IMU body FRD mounted on the inner axis)
 *
 * (R_x, R_y, R_z: right-handed elementary rotations). The IMU reference point
 * is at the intersection of the two axes, so the table motion adds no
 * translational acceleration. Any gravity direction in the body can be
 * reached: for the body-frame gravity direction d (unit vector, "d points
 * down"), a = asin(d_y), b = atan2(−d_x, d_z). Roll and pitch (Z-Y-X Euler
 * angles of C_b^n) follow from d alone; the yaw does not, and a 2-axis table
 * imposes it: a pose at roll φ and pitch θ has d = (−sin θ, sin φ cos θ,
 * cos φ cos θ) and a yaw that changes with (φ, θ) (written to poses.csv).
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
 * ImuErrorSpec JSON, engine/imu_error_model.hpp) driven by the sensor
 * temperature, plus LabErrorExtension: what makes parametric (BSC/BSSC)
 * models fail — a quadratic (second-order and cross-axis) response of each
 * accelerometer, i.e. cross-coupling that changes with pose. The
 * temperature-nonlinear bias and scale and the negative-reading scale
 * asymmetry are the ImuErrorSpec's bias_vs_temp / scale_vs_temp_ppm
 * (polynomials of any degree or tables) and scale_negative_ppm.
 *
 * `strapgrav simulate-lab --example` prints a complete commented scenario
 * (lab_scenario_example_text()).
 */
#pragma once

#include <array>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/sensors/imu_error_model.hpp"
#include "engine/calibration/pose_log.hpp"
#include "engine/calibration/static_detection.hpp"
#include "engine/core/types.hpp"

namespace strapgrav {

/// Peak of the normalised minimum-jerk rate s′(u) = 30u²(1 − u)², at u = ½.
inline constexpr double kMinimumJerkPeakRate = 1.875;

/// The laboratory site.
struct LabSiteSpec {
  double lat_deg = 52.3867;      ///< geodetic latitude
  double lon_deg = 9.7125;       ///< longitude
  double h_m = 60.0;             ///< ellipsoidal height of the IMU reference point
  double gravity_mps2 = kNaN;    ///< local scalar gravity |g|; NaN = WGS84 normal gravity at the site
  double xi_arcsec = 0.0;        ///< deflection of the vertical, north–south component ξ
  double eta_arcsec = 0.0;       ///< deflection of the vertical, east–west component η
};

/// The 2-axis turntable.
struct TurntableSpec {
  double azimuth_deg = 0.0;          ///< azimuth α_T of the outer axis, clockwise from north
  double max_rate_deg_per_s = 20.0;  ///< peak axis rate of a move
  double min_move_s = 2.0;           ///< shortest move (also between close poses)
};

/// The temperature chamber.
struct OvenSpec {
  std::vector<double> temperatures_c{20.0};  ///< oven set points, in session order
  double initial_c = kNaN;      ///< oven and sensor temperature at the start; NaN = first set point
  double settle_s = 10800.0;    ///< hold at the home pose after each change (plus the ramp time)
  double sensor_lag_s = 1800.0; ///< first-order time constant of the sensor behind the oven air (0 = none)
  double ramp_c_per_min = 0.0;  ///< oven ramp rate; 0 = a step
};

/// The pose sequence run at every temperature.
struct PoseSequenceSpec {
  /// Pose sets in order: "level" (the 4 horizontal poses: upright at the
  /// table azimuth and turned by 180°, upside down about either axis — the
  /// extra poses of the deflection adjustment), "faces" (6), "edges" (12),
  /// "corners" (8), "26" (= faces, edges, corners), "grid" (roll × pitch),
  /// "custom" (custom_poses).
  std::vector<std::string> sets{"26"};
  double hold_s = 60.0;     ///< static time per pose
  int repetitions = 1;      ///< runs of the sequence per temperature
  std::vector<double> grid_roll_deg;   ///< roll values of the grid
  std::vector<double> grid_pitch_deg;  ///< pitch values of the grid (run in a serpentine)
  std::vector<std::array<double, 2>> custom_poses_deg;  ///< (outer, inner) table angles, deg
};

/**
 * @brief Lab-only sensor error terms beyond ImuErrorSpec: a quadratic
 *        response of each accelerometer,
 *
 *   δf_i = Σ_{j≤k} q_i,jk · f_j · f_k        (q in µg/g² in JSON),
 *
 * with the six products ordered (xx, yy, zz, xy, xz, yz). q_i,ii is the
 * second-order nonlinearity K2 and q_i,ij (j ≠ i) the cross-axis
 * nonlinearity K_ip/K_io of the IEEE accelerometer model (IEEE Std
 * 1293-2018, eq. 3); together they make the effective cross-coupling
 * ∂y_i/∂x_j depend on the pose, which no constant BSC/BSSC model represents.
 */
struct LabErrorExtension {
  /// q (SI: 1/(m/s²)) per sensor axis, products (xx, yy, zz, xy, xz, yz).
  std::array<std::array<double, 6>, 3> quadratic_per_mps2{};

  /// True when every coefficient is zero.
  [[nodiscard]] bool empty() const;
  /// The extra specific force δf for the true specific force f, m/s².
  [[nodiscard]] Eigen::Vector3d accel_error_mps2(const Eigen::Vector3d& f_mps2) const;
};

/// Parses {"quadratic_ug_per_g2": {"x": [6 values], "y": [..], "z": [..]}}
/// (µg/g², products xx, yy, zz, xy, xz, yz; axes not named: zero; strict,
/// calls o.finish()). @throws InputError naming the field path
[[nodiscard]] LabErrorExtension lab_error_extension_from_json(JsonObject& o);
/// The extension in the keys of lab_error_extension_from_json (round-trips).
[[nodiscard]] nlohmann::json to_json(const LabErrorExtension& e);

/// A complete laboratory session.
struct LabScenario {
  std::string name = "lab session";  ///< free text
  std::string serial = "SIM-0001";   ///< IMU serial number (copied into calibrations)
  unsigned seed = 1;                 ///< master seed of the sensor noise
  double start_gps_s = 1047000000.0; ///< GPS time of the session start
  double rate_hz = 100.0;            ///< IMU output rate, 1 … 1000 Hz
  LabSiteSpec site;                  ///< site gravity and deflection
  TurntableSpec table;               ///< turntable
  OvenSpec oven;                     ///< temperature chamber
  PoseSequenceSpec poses;            ///< pose sequence
  ImuErrorSpec imu = imu_profile("navigation-grade");  ///< sensor errors (flight simulator model)
  LabErrorExtension lab_errors;      ///< lab-only errors

  /// The local scalar gravity actually used (resolves NaN), m/s².
  [[nodiscard]] double gravity_mps2() const;
};

/// Parses a lab scenario (strict: unknown keys are errors naming the path).
[[nodiscard]] LabScenario lab_scenario_from_json(const nlohmann::json& j);
/// Reads a lab scenario or the lab.json written by simulate-lab.
[[nodiscard]] LabScenario read_lab_scenario_file(const std::string& path);
/// The complete scenario as JSON (round-trips; gravity resolved).
[[nodiscard]] nlohmann::json to_json(const LabScenario& s);
/// A complete, commented example lab scenario (JSON with // comments).
[[nodiscard]] const std::string& lab_scenario_example_text();

/// The body-frame gravity direction d of a table pose (unit, points down).
[[nodiscard]] Eigen::Vector3d table_down_direction(double outer_rad, double inner_rad);
/// C_b^n of a table pose (table azimuth in rad).
[[nodiscard]] Eigen::Matrix3d table_attitude(double azimuth_rad, double outer_rad, double inner_rad);
/// Table angles (a, b) that put the body direction d (unit) down, a ∈ [−π/2, π/2].
[[nodiscard]] std::array<double, 2> table_angles_for_down(const Eigen::Vector3d& d);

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

/// The pose sequence of the scenario (the selected sets, in order).
[[nodiscard]] std::vector<LabPose> lab_pose_sequence(const PoseSequenceSpec& p);

/// Runs the session into a static-interval detector and finishes it: the
/// intervals `calibrate` finds in the session's imu.csv, without the file.
[[nodiscard]] StaticIntervalDetector run_static_detector(const LabSimulation& sim,
                                                             StaticDetectionOptions o = {});

/// Writes imu.csv (with temp_c), poses.csv and lab.json into `dir` (created).
void simulate_lab_to_directory(const LabSimulation& sim, const std::string& dir,
                               const std::function<void(double)>& progress = {});


}  // namespace strapgrav
