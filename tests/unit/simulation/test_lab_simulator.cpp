// Lab-session simulator: exact static increments (gravity with deflection,
// earth rate), smooth exact moves, thermal lag, pose sets, error extension,
// scenario JSON and the pose log.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "engine/earth/earth.hpp"
#include "engine/core/units.hpp"
#include "engine/calibration/pose_log.hpp"
#include "engine/simulation/lab_scenario.hpp"
#include "engine/simulation/lab_session_directory.hpp"
#include "engine/simulation/lab_simulation.hpp"
#include "engine/simulation/turntable.hpp"

using namespace strapgrav;

namespace {


/// Collects the samples.
struct VectorSink final : LabSink {
  std::vector<ImuSample> v;
  void imu(const ImuSample& s) override { v.push_back(s); }
};

/// An error-free sensor that is not "ideal" (so that the lab extension applies).
ImuErrorSpec zero_errors() {
  ImuErrorSpec s;
  s.profile = "zero";
  return s;
}

LabScenario small_lab() {
  LabScenario s;
  s.rate_hz = 50.0;
  s.site.xi_arcsec = 10.0;
  s.site.eta_arcsec = -5.0;
  s.oven.temperatures_c = {20.0};
  s.oven.settle_s = 5.0;
  s.poses.sets = {"level", "26"};
  s.poses.hold_s = 3.0;
  s.imu = imu_profile("ideal");
  return s;
}

}  // namespace

TEST(LabSimulator, ExampleParsesAndRoundTrips) {
  const nlohmann::json j = parse_json_text(lab_scenario_example_text(), "example");
  const LabScenario s = lab_scenario_from_json(j);
  EXPECT_EQ(s.serial, "SIM-0001");
  const nlohmann::json e1 = to_json(s);
  const nlohmann::json e2 = to_json(lab_scenario_from_json(e1));
  EXPECT_EQ(e1.dump(), e2.dump());
  nlohmann::json bad = j;
  bad["oven"]["settle_minutes"] = 3;
  try {
    (void)lab_scenario_from_json(bad);
    FAIL() << "unknown key accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lab.oven.settle_minutes"), std::string::npos) << e.what();
  }
}

TEST(LabSimulator, PoseSetsAndTableAngles) {
  PoseSequenceSpec p;
  p.sets = {"26"};
  const auto seq = lab_pose_sequence(p);
  ASSERT_EQ(seq.size(), 26u);
  for (const LabPose& q : seq) {
    const Eigen::Vector3d d = table_down_direction(q.outer_rad, q.inner_rad);
    EXPECT_NEAR(d.norm(), 1.0, 1e-15);
    // The label names the axes that point down.
    int nonzero = 0;
    for (int i = 0; i < 3; ++i) nonzero += std::abs(d[i]) > 1e-9 ? 1 : 0;
    EXPECT_EQ(static_cast<std::size_t>(nonzero), (q.label.size() - 5) / 2) << q.label;
  }
  // Grid: roll/pitch as requested, and the yaw a 2-axis table imposes.
  p.sets = {"grid"};
  p.grid_roll_deg = {-45, 0, 30};
  p.grid_pitch_deg = {-15, 10};
  const auto grid = lab_pose_sequence(p);
  ASSERT_EQ(grid.size(), 6u);
  bool heading_changed = false;
  for (const LabPose& q : grid) {
    const Eigen::Vector3d e = earth::quaternion_to_euler(Eigen::Quaterniond(table_attitude(0.0, q.outer_rad, q.inner_rad)));
    const double roll = std::stod(q.label.substr(2, q.label.find(';') - 2));
    const double pitch = std::stod(q.label.substr(q.label.find(";p=") + 3));
    EXPECT_NEAR(e[0] / kDeg_rad, roll, 1e-9) << q.label;
    EXPECT_NEAR(e[1] / kDeg_rad, pitch, 1e-9) << q.label;
    heading_changed = heading_changed || std::abs(e[2]) > 1e-3;
  }
  EXPECT_TRUE(heading_changed);
}

TEST(LabSimulator, StaticIncrementsAreExact) {
  const LabScenario s = small_lab();
  const LabSimulation sim(s);
  VectorSink sink;
  sim.run(sink);
  ASSERT_EQ(static_cast<long>(sink.v.size()), sim.sample_count());
  const double g = s.gravity_mps2();
  const double xi = 10.0 * kArcsec_rad, eta = -5.0 * kArcsec_rad;
  const double lat = s.site.lat_deg * kDeg_rad;
  const double dt = sim.dt_s();
  std::size_t k = 0;
  for (const LabHold& h : sim.holds()) {
    EXPECT_NEAR(h.f_true_mps2.norm(), g, 1e-12);
    EXPECT_NEAR(h.w_true_radps.norm(), earth::kOmegaIe_radps, 1e-18);
    // The rate about the plumb line (up): ω_ie^n·(ξ, η, −1)/n = Ω (ξ cos φ + sin φ)/n.
    const double nd = std::sqrt(1 + xi * xi + eta * eta);
    EXPECT_NEAR(h.w_true_radps.dot(h.f_true_mps2.normalized()),
                earth::kOmegaIe_radps * (xi * std::cos(lat) + std::sin(lat)) / nd, 1e-12 * earth::kOmegaIe_radps);
    if (h.pose.label == "upright") {  // azimuth 0: f = g (ξ, η, −1)/n
      const double n = std::sqrt(1 + xi * xi + eta * eta);
      EXPECT_NEAR(h.f_true_mps2.x(), g * xi / n, 1e-13);
      EXPECT_NEAR(h.f_true_mps2.y(), g * eta / n, 1e-13);
    }
    if (h.pose.label == "upright-turned") {  // turned 180° about the vertical: horizontal components flip
      EXPECT_NEAR(h.f_true_mps2.x(), -g * xi, 1e-12);
      EXPECT_NEAR(h.f_true_mps2.y(), -g * eta, 1e-12);
    }
    while (k < sink.v.size() && sink.v[k].time_s <= h.t_start_s + 1e-7) ++k;
    long n = 0;
    for (; k < sink.v.size() && sink.v[k].time_s <= h.t_end_s + 1e-7; ++k, ++n) {
      EXPECT_EQ(sink.v[k].dv_mps, Eigen::Vector3d(h.f_true_mps2 * dt));
      EXPECT_EQ(sink.v[k].dtheta_rad, Eigen::Vector3d(h.w_true_radps * dt));
    }
    EXPECT_EQ(n, std::lround((h.t_end_s - h.t_start_s) / dt)) << h.pose.label;
  }
}

TEST(LabSimulator, MovesIntegrateToTheNextPose) {
  // Integrating the angle increments (two-sample coning, earth rotation of
  // the NED frame) through every move lands on the table attitude of each hold.
  LabScenario s = small_lab();
  s.poses.sets = {"26", "level"};
  s.table.max_rate_deg_per_s = 30.0;
  s.rate_hz = 200.0;
  const LabSimulation sim(s);
  VectorSink sink;
  sim.run(sink);
  const Eigen::Vector3d zeta = sim.earth_rate_ned_radps() * sim.dt_s();
  const Eigen::Quaterniond q_nn = earth::rotation_vector_to_quaternion(-zeta);
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // home pose at azimuth 0
  Eigen::Vector3d prev = Eigen::Vector3d::Zero();
  std::size_t h = 0;
  double worst = 0.0;
  for (const ImuSample& x : sink.v) {
    const Eigen::Vector3d phi = x.dtheta_rad + prev.cross(x.dtheta_rad) / 12.0;
    prev = x.dtheta_rad;
    q = (q_nn * q * earth::rotation_vector_to_quaternion(phi)).normalized();
    while (h < sim.holds().size() && sim.holds()[h].t_end_s <= x.time_s + 1e-7) {
      if (std::abs(sim.holds()[h].t_end_s - x.time_s) < 1e-7) {
        const LabHold& hd = sim.holds()[h];
        const Eigen::Quaterniond t(table_attitude(0.0, hd.pose.outer_rad, hd.pose.inner_rad));
        worst = std::max(worst, t.angularDistance(q));
      }
      ++h;
    }
  }
  EXPECT_EQ(h, sim.holds().size());
  RecordProperty("worst_attitude_error_nrad", std::to_string(worst * 1e9));
  EXPECT_LT(worst, 2e-8) << "rad";
}

TEST(LabSimulator, ThermalLagAndTemperatureColumn) {
  LabScenario s = small_lab();
  s.rate_hz = 10.0;
  s.oven.temperatures_c = {20.0, 30.0};
  s.oven.settle_s = 3600.0;
  s.oven.sensor_lag_s = 600.0;
  s.poses.sets = {"faces"};
  const LabSimulation sim(s);
  // After the step to 30 °C and the 1-h settle, the sensor is 10·e^{−6} short.
  const LabHold* settle = nullptr;
  for (const LabHold& h : sim.holds())
    if (h.pose.set == "settle" && h.temp_index == 1) settle = &h;
  ASSERT_NE(settle, nullptr);
  EXPECT_NEAR(settle->sensor_start_c, 20.0, 1e-9);
  EXPECT_NEAR(settle->sensor_end_c, 30.0 - 10.0 * std::exp(-6.0), 1e-9);
  VectorSink sink;
  sim.run(sink);
  for (const ImuSample& x : sink.v)
    EXPECT_NEAR(x.temp_c, sim.sensor_temperature_c(x.time_s - s.start_gps_s), 1e-9);
  // A ramp: the lagged sensor trails the oven by rate·τ once settled into the ramp.
  s.oven.ramp_c_per_min = 0.5;
  s.oven.sensor_lag_s = 60.0;
  const LabSimulation ramp(s);
  ASSERT_EQ(ramp.holds()[7].pose.set, "settle");
  const double t_mid = ramp.holds()[7].t_start_s - s.start_gps_s + 600.0;  // 10 τ into the 20-min ramp
  EXPECT_NEAR(ramp.oven_temperature_c(t_mid) - ramp.sensor_temperature_c(t_mid), 0.5 / 60.0 * 60.0, 1e-3);
}

TEST(LabSimulator, ErrorModelAndQuadraticExtension) {
  LabScenario s = small_lab();
  s.imu = zero_errors();
  s.imu.accel.bias = Eigen::Vector3d(10, -20, 30) * kMicroG_mps2;
  const double q_si = 50.0 * kMicroG_mps2 / (kG0_mps2 * kG0_mps2);
  s.lab_errors.quadratic_per_mps2[2][2] = q_si;  // z: K2 = 50 µg/g²
  s.lab_errors.quadratic_per_mps2[0][4] = q_si;  // x: xz cross-axis 50 µg/g²
  const LabSimulation sim(s);
  VectorSink sink;
  sim.run(sink);
  const double dt = sim.dt_s();
  for (const LabHold& h : sim.holds()) {
    if (h.pose.set == "settle") continue;
    const Eigen::Vector3d f = h.f_true_mps2;
    const Eigen::Vector3d expect = f + s.imu.accel.bias + Eigen::Vector3d(q_si * f.x() * f.z(), 0.0, q_si * f.z() * f.z());
    for (const ImuSample& x : sink.v)
      if (x.time_s > h.t_start_s + 1e-7 && x.time_s < h.t_start_s + 0.5) {
        EXPECT_NEAR((x.dv_mps / dt - expect).norm(), 0.0, 1e-12) << h.pose.label;
      }
  }
}

TEST(LabSimulator, WritesDirectoryAndPoseLogRoundTrips) {
  LabScenario s = small_lab();
  s.imu = imu_profile("navigation-grade");
  s.poses.sets = {"faces"};
  const LabSimulation sim(s);
  const auto dir = std::filesystem::temp_directory_path() / "strapgrav_test_lab_sim";
  std::filesystem::remove_all(dir);
  simulate_lab_to_directory(sim, dir.string());
  EXPECT_TRUE(std::filesystem::exists(dir / "imu.csv"));
  const auto holds = read_lab_poses_csv((dir / "poses.csv").string());
  ASSERT_EQ(holds.size(), sim.holds().size());
  for (std::size_t i = 0; i < holds.size(); ++i) {
    EXPECT_EQ(holds[i].pose.label, sim.holds()[i].pose.label);
    EXPECT_EQ(holds[i].t_start_s, sim.holds()[i].t_start_s);
    EXPECT_EQ(holds[i].f_true_mps2, sim.holds()[i].f_true_mps2);
    EXPECT_NEAR(holds[i].euler_rad[2], sim.holds()[i].euler_rad[2], 1e-15);
  }
  const LabScenario back = read_lab_scenario_file((dir / "lab.json").string());
  EXPECT_EQ(back.serial, s.serial);
  EXPECT_DOUBLE_EQ(back.site.gravity_mps2, s.gravity_mps2());
  std::filesystem::remove_all(dir);
}
