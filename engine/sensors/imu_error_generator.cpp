// IMU error generator (see imu_error_generator.hpp).
#include "engine/sensors/imu_error_generator.hpp"

#include <cmath>

namespace strapgrav {

namespace {

/// Salt of the IMU's random streams (detail::stream_seed).
constexpr std::uint64_t kImuStreamSalt = 0x5eedULL;

}  // namespace

ImuErrorGenerator::ImuErrorGenerator(const ImuErrorSpec& s, double dt_s, std::uint64_t seed)
    : spec_(s), dt_s_(dt_s) {
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) throw InputError("imu: dt_s must be > 0");
  init_triad(accel_, spec_.accel, "imu.accel", seed, 0);
  init_triad(gyro_, spec_.gyro, "imu.gyro", seed, 3);
}

void ImuErrorGenerator::init_triad(Triad& t, const TriadErrorSpec& s, const std::string& name,
                                   std::uint64_t seed, std::uint64_t stream) const {
  check_triad_error_spec(s, name);
  t.white_rng.eng.seed(detail::stream_seed(seed, stream + 0, kImuStreamSalt));
  t.gm_rng.eng.seed(detail::stream_seed(seed, stream + 1, kImuStreamSalt));
  t.rw_rng.eng.seed(detail::stream_seed(seed, stream + 2, kImuStreamSalt));
  // Exact discretisation of the first-order Gauss–Markov process
  // ḃ = −b/τ_c + w: b_{k+1} = φ·b_k + σ√(1 − φ²)·n_k, φ = e^{−dt/τ_c}
  // (Brown & Hwang, "Introduction to Random Signals and Applied Kalman
  // Filtering", 4th ed., §4.2); σ = 1.076·B (kGaussMarkovSigmaPerBiasInstability).
  t.gm_sigma = s.bias_instability * kGaussMarkovSigmaPerBiasInstability;
  if (s.bias_corr_time_s > 0.0) {
    t.gm_phi = std::exp(-dt_s_ / s.bias_corr_time_s);
    t.gm_drive = t.gm_sigma * std::sqrt(-std::expm1(-2.0 * dt_s_ / s.bias_corr_time_s));
  }
  if (!spec_.ideal && t.gm_sigma.maxCoeff() > 0.0)
    for (int k = 0; k < 3; ++k) t.gm[k] = t.gm_sigma[k] * t.gm_rng.next();  // stationary start
}

Eigen::Vector3d ImuErrorGenerator::measure(Triad& t, const TriadErrorSpec& s,
                                           const Eigen::Vector3d& x, double temp_c, double dt_s) {
  const bool thermal = std::isfinite(temp_c);
  Eigen::Vector3d scale_ppm = s.scale_ppm;
  Eigen::Vector3d bias = s.bias;
  if (thermal) {
    for (std::size_t k = 0; k < 3; ++k) {
      const auto i = static_cast<Eigen::Index>(k);
      scale_ppm[i] += s.scale_vs_temp_ppm[k].value(temp_c);
      bias[i] += s.bias_vs_temp[k].value(temp_c);
    }
  }
  // (I + S + M)·x with the diagonal of M ignored, plus the asymmetry.
  Eigen::Matrix3d m = s.misalignment_rad;
  m.diagonal().setZero();
  Eigen::Vector3d y = x + (scale_ppm * 1e-6).cwiseProduct(x) + m * x;
  for (int k = 0; k < 3; ++k)
    if (x[k] < 0.0) y[k] += s.scale_negative_ppm[k] * 1e-6 * x[k];

  t.last_bias = bias + t.gm + t.rw;
  y += t.last_bias * dt_s;

  // White noise: σ = N·√dt per increment (ADEV of the rate N/√τ).
  if (s.white_noise.maxCoeff() > 0.0) {
    const double sq = std::sqrt(dt_s);
    for (int k = 0; k < 3; ++k) y[k] += s.white_noise[k] * sq * t.white_rng.next();
  }
  // Propagate the bias states to the next interval.
  if (t.gm_sigma.maxCoeff() > 0.0)
    for (int k = 0; k < 3; ++k) t.gm[k] = t.gm_phi * t.gm[k] + t.gm_drive[k] * t.gm_rng.next();
  if (s.random_walk.maxCoeff() > 0.0) {
    const double sq = std::sqrt(dt_s);
    for (int k = 0; k < 3; ++k) t.rw[k] += s.random_walk[k] * sq * t.rw_rng.next();
  }
  // Quantization with the residual carried: the sum of the outputs equals
  // the sum of the unquantized increments to within half an LSB.
  if (s.quantization > 0.0) {
    for (int k = 0; k < 3; ++k) {
      const double total = y[k] + t.residual[k];
      const double q = s.quantization * std::round(total / s.quantization);
      t.residual[k] = total - q;
      y[k] = q;
    }
  }
  return y;
}

ImuSample ImuErrorGenerator::apply(const ImuSample& truth, double temp_c) {
  ImuSample out = truth;
  out.temp_c = temp_c;
  if (spec_.ideal) return out;
  out.time_s = truth.time_s + spec_.time_offset_s;
  out.dv_mps = measure(accel_, spec_.accel, truth.dv_mps, temp_c, dt_s_);
  out.dtheta_rad = measure(gyro_, spec_.gyro, truth.dtheta_rad, temp_c, dt_s_);
  return out;
}

}  // namespace strapgrav
