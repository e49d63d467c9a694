#include "engine/analysis/observability_scenarios.hpp"
#include "engine/core/units.hpp"

#include <cctype>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/earth/earth.hpp"

namespace strapgrav {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

/// Base period of the attitude oscillations, s.
constexpr double kBasePeriod_s = 60.0;
/// The golden ratio (1+√5)/2: T_p/T_r.
const double kGoldenRatio = 0.5 * (1.0 + std::sqrt(5.0));
/// √5: T_y/T_r.
const double kSqrt5 = std::sqrt(5.0);
/// Largest number of epochs accepted (a guard against a mistyped rate).
constexpr double kMaxEpochs = 1e6;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("scenario setup: " + what);
}

bool has_attitude_motion(ObservabilityScenario s) {
  return s == ObservabilityScenario::kS2 || s == ObservabilityScenario::kS4;
}

bool has_horizontal_force(ObservabilityScenario s) {
  return s == ObservabilityScenario::kS3 || s == ObservabilityScenario::kS4;
}

/// Roll, pitch, heading and their rates at time t (S2/S4 oscillations).
struct EulerMotion {
  Vector3d angle_rad = Vector3d::Zero();  ///< roll, pitch, heading
  Vector3d rate_radps = Vector3d::Zero(); ///< their time derivatives
};

EulerMotion attitude_motion(const ScenarioSetup& s, double t) {
  EulerMotion m;
  const double a = s.attitude_amplitude_deg * kDeg_rad;
  for (int i = 0; i < 3; ++i) {
    const double w = 2.0 * M_PI / s.attitude_periods_s(i);
    m.angle_rad(i) = a * std::sin(w * t);
    m.rate_radps(i) = a * w * std::cos(w * t);
  }
  return m;
}

/// ω_nb^b from Z-Y-X Euler angles and their rates.
Vector3d body_rate_from_euler(const EulerMotion& m) {
  const double roll = m.angle_rad(0);
  const double pitch = m.angle_rad(1);
  const double droll = m.rate_radps(0);
  const double dpitch = m.rate_radps(1);
  const double dyaw = m.rate_radps(2);
  return {droll - dyaw * std::sin(pitch),
          dpitch * std::cos(roll) + dyaw * std::sin(roll) * std::cos(pitch),
          -dpitch * std::sin(roll) + dyaw * std::cos(roll) * std::cos(pitch)};
}

}  // namespace

std::string_view scenario_name(ObservabilityScenario s) {
  switch (s) {
    case ObservabilityScenario::kS1: return "S1";
    case ObservabilityScenario::kS2: return "S2";
    case ObservabilityScenario::kS3: return "S3";
    case ObservabilityScenario::kS4: return "S4";
  }
  throw std::invalid_argument("scenario_name: unknown scenario");
}

std::string_view scenario_description(ObservabilityScenario s) {
  switch (s) {
    case ObservabilityScenario::kS1:
      return "level, heading north; specific force (0, 0, -g)";
    case ObservabilityScenario::kS2:
      return "roll, pitch, heading oscillating (10 deg; 60, 97.1, 134.2 s); specific force (0, 0, -g)";
    case ObservabilityScenario::kS3:
      return "level, heading north; along-track specific force rising 0 -> 0.5 m/s^2";
    case ObservabilityScenario::kS4:
      return "S2 attitude with S3 along-track specific force";
  }
  throw std::invalid_argument("scenario_description: unknown scenario");
}

ObservabilityScenario parse_scenario(std::string_view text) {
  std::string t(text);
  for (char& c : t) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (ObservabilityScenario s : kAllObservabilityScenarios)
    if (t == scenario_name(s)) return s;
  throw std::invalid_argument("scenario '" + std::string(text) + "': expected S1, S2, S3 or S4");
}

Vector3d ScenarioSetup::default_attitude_periods() {
  return {kBasePeriod_s, kBasePeriod_s * kGoldenRatio, kBasePeriod_s * kSqrt5};
}

int ScenarioSetup::epochs() const {
  validate();
  return static_cast<int>(std::lround(window_s / dt_s)) + 1;
}

void ScenarioSetup::validate() const {
  require(std::isfinite(lat_deg) && std::abs(lat_deg) < 89.0, "lat_deg must be in (-89, 89)");
  require(std::isfinite(lon_deg), "lon_deg must be finite");
  require(std::isfinite(h_m) && h_m > -1000.0 && h_m < 50000.0, "h_m must be in (-1000, 50000)");
  require(std::isfinite(speed_mps) && speed_mps >= 0.0, "speed_mps must be finite and >= 0");
  require(std::isfinite(dt_s) && dt_s > 0.0, "dt_s must be finite and > 0");
  require(std::isfinite(window_s) && window_s >= dt_s, "window_s must be finite and >= dt_s");
  require(window_s / dt_s <= kMaxEpochs, "window_s / dt_s must not exceed 1e6 epochs");
  require(std::isfinite(attitude_amplitude_deg) && std::abs(attitude_amplitude_deg) < 60.0,
          "attitude_amplitude_deg must be in (-60, 60)");
  require(attitude_periods_s.allFinite() && (attitude_periods_s.array() > 0.0).all(),
          "attitude_periods_s must be finite and > 0");
  require(std::isfinite(final_force_mps2), "final_force_mps2 must be finite");
}

std::vector<ScenarioEpoch> scenario_trajectory(ObservabilityScenario scenario,
                                               const ScenarioSetup& setup) {
  const int n = setup.epochs();
  const double lat0 = setup.lat_deg * kDeg_rad;
  const double g = earth::normal_gravity_ned(lat0, setup.h_m).z();  // γ_D > 0
  const bool moving_attitude = has_attitude_motion(scenario);
  const double a_max = has_horizontal_force(scenario) ? setup.final_force_mps2 : 0.0;

  std::vector<ScenarioEpoch> out;
  out.reserve(static_cast<std::size_t>(n));
  double lat = lat0;
  double prev_rate = 0.0;  // dφ/dt at the previous epoch
  for (int k = 0; k < n; ++k) {
    const double t = k * setup.dt_s;
    ScenarioEpoch e;
    e.nav.time_s = t;
    e.nav.lon_rad = setup.lon_deg * kDeg_rad;
    e.nav.h_m = setup.h_m;
    // Along-track force a(t) = a_max t/T; v_N = v₀ + a_max t²/(2T).
    const double a = a_max * t / setup.window_s;
    const double v_n = setup.speed_mps + 0.5 * a_max * t * t / setup.window_s;
    e.nav.vel_ned_mps = Vector3d(v_n, 0.0, 0.0);
    const double rate = v_n / (earth::radii(lat).meridian_m + setup.h_m);
    if (k > 0) lat += 0.5 * (prev_rate + rate) * setup.dt_s;
    prev_rate = rate;
    e.nav.lat_rad = lat;

    const EulerMotion m = moving_attitude ? attitude_motion(setup, t) : EulerMotion{};
    e.nav.q_nb = earth::euler_to_quaternion(m.angle_rad(0), m.angle_rad(1), m.angle_rad(2));
    const Matrix3d c_nb = e.nav.q_nb.toRotationMatrix();
    e.f_ned_mps2 = Vector3d(a, 0.0, -g);
    e.f_b_mps2 = c_nb.transpose() * e.f_ned_mps2;
    const Vector3d w_in = earth::earth_rate_ned(lat) +
                          earth::transport_rate_ned(lat, setup.h_m, e.nav.vel_ned_mps);
    e.omega_ib_b_radps = body_rate_from_euler(m) + c_nb.transpose() * w_in;
    out.push_back(e);
  }
  return out;
}

LinearizationPoint scenario_linearization_point(const ScenarioEpoch& epoch) {
  LinearizationPoint p = linearization_point(epoch.nav, epoch.f_b_mps2);
  p.f_ned_mps2 = epoch.f_ned_mps2;
  return p;
}

}  // namespace strapgrav
