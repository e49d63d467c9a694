#include "engine/nav/transition_accumulator.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace strapgrav {

using Eigen::Matrix3d;
using Eigen::Vector3d;

void TransitionAccumulator::reset() {
  steps_ = 0;
  dt_ = lat_dt_ = h_dt_ = speed_dt_ = 0.0;
  v_dt_.setZero();
  f_dt_.setZero();
  c_dt_.setZero();
  product_.setIdentity();
}

void TransitionAccumulator::add(const NavState& before, const NavState& after,
                                const Vector3d& dv_b, const ErrorModelConfig& config) {
  const double dt = after.time_s - before.time_s;
  if (!(dt > 0.0))
    throw std::invalid_argument("TransitionAccumulator::add: non-positive step " +
                                std::to_string(dt) + " s at t = " +
                                std::to_string(after.time_s));
  const Matrix3d c_mid =
      0.5 * (before.q_nb.toRotationMatrix() + after.q_nb.toRotationMatrix());
  const Vector3d v_mid = 0.5 * (before.vel_ned_mps + after.vel_ned_mps);
  const double lat_mid = 0.5 * (before.lat_rad + after.lat_rad);
  const double h_mid = 0.5 * (before.h_m + after.h_m);
  const double speed = std::hypot(v_mid.x(), v_mid.y());
  const Vector3d dv_n = c_mid * dv_b;
  ++steps_;
  dt_ += dt;
  lat_dt_ += lat_mid * dt;
  h_dt_ += h_mid * dt;
  speed_dt_ += speed * dt;
  v_dt_ += v_mid * dt;
  f_dt_ += dv_n;
  c_dt_ += c_mid * dt;
  if (mode_ == TransitionMode::kProduct) {
    LinearizationPoint p;
    p.lat_rad = lat_mid;
    p.h_m = h_mid;
    p.vel_ned_mps = v_mid;
    p.f_ned_mps2 = dv_n / dt;
    p.c_nb = c_mid;
    p.horizontal_speed_mps = speed;
    // Per step exp(F dt) to second order, so that the product converges to
    // the mechanization's own linearization as O(dt²) rather than O(dt).
    const ErrorMatrix a = system_matrix(p, config) * dt;
    ErrorMatrix step = 0.5 * (a * a);
    step += a;
    step.diagonal().array() += 1.0;
    product_ = (step * product_).eval();
  }
}

LinearizationPoint TransitionAccumulator::mean_point() const {
  if (steps_ == 0) throw std::logic_error("TransitionAccumulator::mean_point: empty interval");
  LinearizationPoint p;
  p.lat_rad = lat_dt_ / dt_;
  p.h_m = h_dt_ / dt_;
  p.vel_ned_mps = v_dt_ / dt_;
  p.f_ned_mps2 = f_dt_ / dt_;
  p.c_nb = c_dt_ / dt_;
  p.horizontal_speed_mps = speed_dt_ / dt_;
  return p;
}

ErrorMatrix TransitionAccumulator::transition(const ErrorModelConfig& config) const {
  if (steps_ == 0) return ErrorMatrix::Identity();
  if (mode_ == TransitionMode::kProduct) return product_;
  return transition_third_order(system_matrix(mean_point(), config) * dt_);
}

ErrorMatrix TransitionAccumulator::process_noise(const ErrorMatrix& phi,
                                                 const ErrorModelConfig& config) const {
  if (steps_ == 0) return ErrorMatrix::Zero();
  return discrete_process_noise(phi, process_noise_density(mean_point(), config), dt_);
}

}  // namespace strapgrav
