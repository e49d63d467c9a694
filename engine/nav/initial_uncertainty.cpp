#include "engine/nav/initial_uncertainty.hpp"

#include <stdexcept>

namespace strapgrav {

ErrorMatrix initial_covariance(const InitialUncertainty& ini, const ErrorModelConfig& c) {
  ErrorMatrix p = ErrorMatrix::Zero();
  const bool gm3 = c.gravity.kind == GravityProcessKind::kGaussMarkov3;
  for (int i = 0; i < 3; ++i) {
    p(es::kPos + i, es::kPos + i) = ini.position_ned_m(i) * ini.position_ned_m(i);
    p(es::kVel + i, es::kVel + i) = ini.velocity_ned_mps(i) * ini.velocity_ned_mps(i);
    p(es::kAtt + i, es::kAtt + i) = ini.attitude_ned_rad(i) * ini.attitude_ned_rad(i);
    p(es::kBa + i, es::kBa + i) = c.sensor.accel_bias.sigma * c.sensor.accel_bias.sigma;
    p(es::kBg + i, es::kBg + i) = c.sensor.gyro_bias.sigma * c.sensor.gyro_bias.sigma;
    const double s2 = c.gravity.sigma_mps2(i) * c.gravity.sigma_mps2(i);
    p(es::kDg + i, es::kDg + i) = s2;
    if (gm3) {
      p(es::kDg1 + i, es::kDg1 + i) = kGm3VarX2 * s2;
      p(es::kDg2 + i, es::kDg2 + i) = s2;
      p(es::kDg + i, es::kDg2 + i) = kGm3CovX1X3 * s2;
      p(es::kDg2 + i, es::kDg + i) = kGm3CovX1X3 * s2;
    }
  }
  if (!ini.position_ned_m.allFinite() || !ini.velocity_ned_mps.allFinite() ||
      !ini.attitude_ned_rad.allFinite())
    throw std::invalid_argument("initial_covariance: non-finite initial σ");
  const StateMask m = active_mask(c);
  for (int i = 0; i < kNumErrorStates; ++i) {
    if (m[static_cast<std::size_t>(i)]) continue;
    p.row(i).setZero();
    p.col(i).setZero();
  }
  return p;
}

}  // namespace strapgrav
