// Whether an IMU record holds increments in m/s and rad (see imu_units.hpp).
#include "engine/processing/imu_units.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/core/units.hpp"

namespace strapgrav {

ImuUnitsStatistics imu_units_statistics(const std::vector<ImuSample>& imu) {
  std::vector<double> force, rate;
  Eigen::Vector3d dv = Eigen::Vector3d::Zero(), dth = Eigen::Vector3d::Zero();
  double t_start = imu.empty() ? 0.0 : imu.front().time_s;
  for (std::size_t i = 1; i < imu.size(); ++i) {
    dv += imu[i].dv_mps;
    dth += imu[i].dtheta_rad;
    const double span_s = imu[i].time_s - t_start;
    if (span_s >= 1.0) {
      force.push_back(dv.norm() / span_s);
      rate.push_back(dth.norm() / span_s);
      dv.setZero();
      dth.setZero();
      t_start = imu[i].time_s;
    }
  }
  ImuUnitsStatistics s;
  s.blocks = force.size();
  if (s.blocks == 0) return s;
  auto quantile = [](std::vector<double>& v, double q) {
    const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[static_cast<std::size_t>(k)];
  };
  s.median_specific_force_mps2 = quantile(force, 0.5);
  s.p90_rotation_rate_radps = quantile(rate, 0.9);
  return s;
}

void check_imu_units(const std::vector<ImuSample>& imu, const std::string& name) {
  const ImuUnitsStatistics s = imu_units_statistics(imu);
  if (s.blocks < 10) return;  // too short to judge; the processing refuses it for other reasons
  const double dt_s = (imu.back().time_s - imu.front().time_s) / static_cast<double>(imu.size() - 1);
  const double f = s.median_specific_force_mps2;
  if (f < kMinFlightSpecificForce_mps2 || f > kMaxFlightSpecificForce_mps2) {
    std::ostringstream os;
    os << name << ": the velocity increments (dvx_mps, dvy_mps, dvz_mps) give a median specific force of " << f
       << " m/s² over 1-s blocks, where a flight has about 9.8 (0.5–2 g)";
    if (std::abs(f * dt_s - kG0_mps2) < 0.5 * kG0_mps2)
      os << ": they look like accelerations (m/s²); imu.csv holds increments over each sample's interval (m/s)";
    else if (std::abs(f - 1.0) < 0.5)
      os << ": they look like g units; imu.csv holds m/s";
    else
      os << ": not velocity increments in m/s";
    throw InputError(os.str());
  }
  const double w = s.p90_rotation_rate_radps;
  if (w > kMaxFlightRotationRate_radps) {
    std::ostringstream os;
    os << name << ": the angle increments (dthx_rad, dthy_rad, dthz_rad) give a rotation rate of " << w
       << " rad/s (" << w / kDeg_rad << " °/s) over 1-s blocks in a tenth of the flight, where an aircraft stays below 1 rad/s";
    // Both readings of the numbers, so the crew sees which one is the aircraft's.
    os << ": rates (rad/s) given as increments would mean " << w * dt_s / kDeg_rad
       << " °/s, degrees given as radians " << w / kDeg_rad / kDeg_rad
       << " °/s; imu.csv holds increments over each sample's interval in radians";
    throw InputError(os.str());
  }
}

}  // namespace strapgrav
