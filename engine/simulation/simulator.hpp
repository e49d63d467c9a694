/**
 * @file simulator.hpp
 * @brief The flight simulator: flies a scenario
 *        (engine/simulation/flight_path.hpp), builds the truth trajectory
 *        (engine/simulation/trajectory.hpp) in the synthetic gravity field
 *        (engine/simulation/gravity_field.hpp), integrates the exact IMU
 *        increments, applies the sensor and GNSS error models and streams
 *        IMU samples, GNSS fixes and truth records in time order.
 */
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>

#include "engine/simulation/flight_path.hpp"
#include "engine/simulation/gravity_field.hpp"
#include "engine/simulation/scenario.hpp"
#include "engine/formats/series_io.hpp"
#include "engine/simulation/trajectory.hpp"

namespace strapgrav {

/// Receives the simulated streams (in time order within each stream).
class SimulationSink {
 public:
  virtual ~SimulationSink() = default;
  /// One measured IMU sample.
  virtual void imu(const ImuSample& s) = 0;
  /// One GNSS fix (antenna).
  virtual void gnss(const GnssFix& f) = 0;
  /// One truth record at the IMU reference point.
  virtual void truth(const TruthPoint& p) = 0;
};

/// A reference gravity value at a static (parking) position.
struct ReferencePoint {
  double lat_deg;          ///< IMU reference point
  double lon_deg;          ///< IMU reference point
  double h_m;              ///< IMU reference point
  Eigen::Vector3d dg_mgal; ///< true δg (N, E, D), mGal
  double t_start_s;        ///< static period, GPS s
  double t_end_s;          ///< static period, GPS s
};

/**
 * @brief One simulated flight: holds the field, path and truth trajectory.
 */
class Simulation {
 public:
  /// Flies the scenario (the autopilot runs here). @throws InputError
  explicit Simulation(const Scenario& s);

  /// Runs the sensors and streams everything to `sink`; `progress` (may be
  /// empty) receives the fraction done.
  void run(SimulationSink& sink, const std::function<void(double)>& progress = {}) const;

  /// The truth trajectory.
  [[nodiscard]] const Trajectory& trajectory() const { return *traj_; }
  /// The gravity disturbance field (the truth): the point masses plus the
  /// synthetic terrain's RTM effect when the scenario has one.
  [[nodiscard]] const DisturbanceField& field() const { return *sum_; }
  /// The synthetic terrain (nullptr: none).
  [[nodiscard]] const TerrainField* terrain() const { return terrain_.get(); }
  /// The flown path (lines, static periods).
  [[nodiscard]] const FlightPath& path() const { return path_; }
  /// The scenario as simulated (ideal applied).
  [[nodiscard]] const Scenario& scenario() const { return s_; }
  /// Number of IMU samples run() produces.
  [[nodiscard]] long imu_count() const;
  /// Reference gravity at the pre- and post-flight static positions.
  [[nodiscard]] std::vector<ReferencePoint> references() const;
  /// What scenario.json records besides the scenario: lines, static periods,
  /// references (key "truth").
  [[nodiscard]] nlohmann::json truth_summary() const;

 private:
  Scenario s_;
  std::unique_ptr<PointMassField> field_;
  std::unique_ptr<TerrainField> terrain_;
  std::unique_ptr<SumField> sum_;
  FlightPath path_;
  std::unique_ptr<Trajectory> traj_;
};

/**
 * @brief A processing config that matches the simulation: its lever arm,
 *        the IMU profile and the reference gravity of the parking positions
 *        (what a survey crew would know).
 */
[[nodiscard]] nlohmann::json processing_config_for(const Simulation& sim);

/// Writes imu.csv, gnss.csv, truth.csv, scenario.json, the matching
/// processing config (config.json) and the line plan of the scenario's whole
/// pattern (lines_plan.csv: name,lat1_deg,lon1_deg,lat2_deg,lon2_deg, names as
/// automatic detection calls them, survey_pattern.hpp) into `dir` (created).
/// config.json does not name the plan: `process` uses it when the config's
/// lines.plan says so.
void simulate_to_directory(const Simulation& sim, const std::string& dir,
                           const std::function<void(double)>& progress = {});

/// The simulated recordings kept in memory (what the files would hold).
struct SimulatedRecordings {
  std::vector<ImuSample> imu;      ///< measured IMU samples
  std::vector<GnssFix> gnss;       ///< GNSS fixes (antenna)
  std::vector<TruthRecord> truth;  ///< truth at truth_rate_hz (dg in mGal)
};

/// Runs the simulation into memory.
[[nodiscard]] SimulatedRecordings simulate_to_memory(const Simulation& sim);

/// Scenario with the error-free switch applied (ideal sensors and GNSS).
[[nodiscard]] Scenario make_ideal(Scenario s);

}  // namespace strapgrav
