/**
 * @file imu_error_generator.hpp
 * @brief Error model of a strapdown IMU for the flight and lab simulators:
 *        biases (turn-on, thermal, bias instability, rate random walk),
 *        white noise, scale factors (incl. asymmetry and temperature),
 *        misalignment/cross-coupling, quantization and a time-tag offset,
 *        applied sample by sample to exact increments. The specification
 *        and the reference profiles: engine/sensors/imu_error_spec.hpp.
 *
 * Measurement model, per triad (accelerometers: dv in m/s; gyros: dθ in rad),
 * over one interval of length dt ending at t (truth x = exact increment):
 *
 *   y = (I + S(T) + M)·x + A(x) + (b₀ + b_T(T) + b_GM(t) + b_RW(t))·dt + n_w,
 *   output = quantize(y)  (residual carried to the next sample)
 *
 *  - S(T) = diag(s + s_T(T))·1e-6: scale factor error, ppm, with its
 *    temperature dependence s_T (TemperaturePoly);
 *  - M: off-diagonal cross-coupling; M(i,j) is the sensitivity of sensor i to
 *    the true input along body axis j (small angles, rad; non-orthogonality
 *    and mounting misalignment together); the diagonal is ignored;
 *  - A(x)_i = s⁻_i·1e-6·x_i for x_i < 0, else 0: the extra scale factor of
 *    negative readings (scale asymmetry, the "second S" of BSSC);
 *  - b₀: constant (turn-on) bias; b_T(T): thermal bias (TemperaturePoly);
 *  - b_GM: first-order Gauss–Markov realisation of the bias instability B
 *    (see kGaussMarkovSigmaPerBiasInstability);
 *  - b_RW: rate random walk, ḃ = K·w(t), b(0) = 0;
 *  - n_w: white noise of density N: σ = N·√dt per increment, so that the
 *    Allan deviation of the rate is N/√τ (VRW / ARW of IEEE Std 952).
 */
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "engine/core/types.hpp"
#include "engine/sensors/detail/random_streams.hpp"
#include "engine/sensors/imu_error_spec.hpp"

namespace strapgrav {

/**
 * @brief Turns exact IMU increments into measured ones, sample by sample.
 *
 * State: the random number streams, the Gauss–Markov and random-walk bias
 * states and the quantization residuals. Each random process has its own
 * std::mt19937_64 stream derived from the seed (SplitMix64), so that
 * switching one error term off leaves the realisations of the others
 * unchanged. The Gauss–Markov states start from their stationary
 * distribution, the random walks from zero.
 */
class ImuErrorGenerator {
 public:
  /**
   * @param s     the error specification
   * @param dt_s  the IMU sample interval, s (the interval of every increment)
   * @param seed  seed of all random processes
   * @throws InputError if dt_s ≤ 0 or the spec is inconsistent
   */
  ImuErrorGenerator(const ImuErrorSpec& s, double dt_s, std::uint64_t seed);

  /**
   * @brief The measured sample for the exact increments `truth`:
   *        (I + S(T) + M)·truth + asymmetry + (bias(T) + GM + RW)·dt + white
   *        noise, quantized; time tag = truth.time_s + time_offset_s;
   *        temp_c = temp_c. Call once per sample, in time order.
   *
   * A non-finite temp_c switches the thermal terms off (and is passed on).
   * An ideal spec returns the truth increments and time tag unchanged.
   */
  ImuSample apply(const ImuSample& truth, double temp_c);

  /// Total accelerometer bias (b₀ + b_T + b_GM + b_RW) used by the last apply(), m/s².
  [[nodiscard]] const Eigen::Vector3d& last_accel_bias_mps2() const { return accel_.last_bias; }
  /// Total gyro bias used by the last apply(), rad/s.
  [[nodiscard]] const Eigen::Vector3d& last_gyro_bias_radps() const { return gyro_.last_bias; }
  /// The specification.
  [[nodiscard]] const ImuErrorSpec& spec() const { return spec_; }
  /// The sample interval, s.
  [[nodiscard]] double dt_s() const { return dt_s_; }

 private:
  struct Triad {
    double gm_phi = 0.0;                  // e^{−dt/τ_c}
    Eigen::Vector3d gm_sigma = Eigen::Vector3d::Zero();      // stationary σ_GM
    Eigen::Vector3d gm_drive = Eigen::Vector3d::Zero();      // σ_GM·√(1 − φ²)
    Eigen::Vector3d gm = Eigen::Vector3d::Zero();            // b_GM
    Eigen::Vector3d rw = Eigen::Vector3d::Zero();            // b_RW
    Eigen::Vector3d residual = Eigen::Vector3d::Zero();      // quantization carry
    Eigen::Vector3d last_bias = Eigen::Vector3d::Zero();
    detail::NormalStream white_rng, gm_rng, rw_rng;
  };
  void init_triad(Triad& t, const TriadErrorSpec& s, const std::string& name,
                  std::uint64_t seed, std::uint64_t stream) const;
  static Eigen::Vector3d measure(Triad& t, const TriadErrorSpec& s, const Eigen::Vector3d& truth,
                                 double temp_c, double dt_s);

  ImuErrorSpec spec_;
  double dt_s_;
  Triad accel_, gyro_;
};

}  // namespace strapgrav
