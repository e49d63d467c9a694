#include "engine/nav/error_state_model.hpp"
#include "engine/core/units.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/earth/earth.hpp"

namespace strapgrav {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

/// Seconds per hour.
constexpr double kHour_s = 3600.0;

/// Central-difference step in latitude for Γ, rad (≈ 6 m).
constexpr double kGradientStepLat_rad = 1e-6;
/// Central-difference step in height for Γ, m.
constexpr double kGradientStepH_m = 1.0;
/// Γ is reused within this latitude change, rad (≈ 64 m).
constexpr double kGradientReuseLat_rad = 1e-5;
/// Γ is reused within this height change, m.
constexpr double kGradientReuseH_m = 50.0;

/// Cross-covariance of x1 and x3 of the scaled GM3 process in units of σ².
constexpr double kGm3CovX1X3 = -1.0 / 3.0;
/// Variance of x2 of the scaled GM3 process in units of σ².
constexpr double kGm3VarX2 = 1.0 / 3.0;
/// Driving-noise density of the scaled GM3 process in units of σ²/λ.
constexpr double kGm3NoiseFactor = 16.0 / 3.0;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("error model: " + what);
}

void validate_bias(const BiasModel& b, const std::string& name) {
  require(std::isfinite(b.sigma) && b.sigma >= 0.0, name + ".sigma must be finite and >= 0");
  require(b.correlation_time_s > 0.0 && !std::isnan(b.correlation_time_s),
          name + ".correlation_time_s must be > 0 (infinity: random constant)");
  require(std::isfinite(b.random_walk) && b.random_walk >= 0.0,
          name + ".random_walk must be finite and >= 0");
}

/// Continuous driving-noise density of a bias process.
double bias_noise_density(const BiasModel& b) {
  const double gm =
      std::isinf(b.correlation_time_s) ? 0.0 : 2.0 * b.sigma * b.sigma / b.correlation_time_s;
  return gm + b.random_walk * b.random_walk;
}

/// The 1/τ decay rate of a bias process (0 for a random constant).
double bias_decay_rate(const BiasModel& b) {
  return std::isinf(b.correlation_time_s) ? 0.0 : 1.0 / b.correlation_time_s;
}

/// Rate dξ/dt / λ of the gravity process of axis i (1/s).
double gravity_rate(const LinearizationPoint& p, const GravityProcessModel& g, int i) {
  if (g.domain == CorrelationDomain::kTime) return 1.0 / g.correlation_time_s(i);
  // GravityProcessModel::ground_h_m: near the ground, a rougher field along the 3-D path.
  if (p.h_m < g.ground_h_m + g.near_ground_band_m)
    return std::hypot(p.horizontal_speed_mps, p.vel_ned_mps.z()) / g.near_ground_correlation_m;
  return p.horizontal_speed_mps / g.correlation_distance_m(i);
}

constexpr std::array<std::string_view, kNumErrorStates> kStateNames = {
    "dr_n",  "dr_e",  "dr_d",  "dv_n",  "dv_e",  "dv_d",  "psi_n", "psi_e",
    "psi_d", "ba_x",  "ba_y",  "ba_z",  "bg_x",  "bg_y",  "bg_z",  "dg_n",
    "dg_e",  "dg_d",  "dg1_n", "dg1_e", "dg1_d", "dg2_n", "dg2_e", "dg2_d"};

}  // namespace

SensorNoise SensorNoise::navigation_grade() {
  SensorNoise n;
  n.vrw_mps_per_sqrts = 8.0 * kMicroG_mps2;                 // 8 µg/√Hz
  n.arw_rad_per_sqrts = 0.0018 * kDeg_rad / 60.0;           // 0.0018 °/√h
  n.accel_bias.sigma = 10.0 * kMicroG_mps2;                 // 10 µg
  n.accel_bias.random_walk = 1.0 * kMicroG_mps2 / 60.0;     // 1 µg/√h
  n.gyro_bias.sigma = 0.003 * kDeg_rad / kHour_s;           // 0.003 °/h
  return n;
}

void ErrorModelConfig::validate() const {
  require(std::isfinite(sensor.vrw_mps_per_sqrts) && sensor.vrw_mps_per_sqrts >= 0.0,
          "sensor.vrw must be finite and >= 0");
  require(std::isfinite(sensor.arw_rad_per_sqrts) && sensor.arw_rad_per_sqrts >= 0.0,
          "sensor.arw must be finite and >= 0");
  validate_bias(sensor.accel_bias, "sensor.accel_bias");
  validate_bias(sensor.gyro_bias, "sensor.gyro_bias");
  for (int i = 0; i < 3; ++i) {
    require(std::isfinite(gravity.sigma_mps2(i)) && gravity.sigma_mps2(i) >= 0.0,
            "gravity.sigma must be finite and >= 0");
    require(std::isfinite(gravity.correlation_distance_m(i)) &&
                gravity.correlation_distance_m(i) > 0.0,
            "gravity.correlation_distance_m must be finite and > 0");
    require(std::isfinite(gravity.correlation_time_s(i)) && gravity.correlation_time_s(i) > 0.0,
            "gravity.correlation_time_s must be finite and > 0");
    require(std::isfinite(gravity.near_ground_band_m) && gravity.near_ground_band_m >= 0.0,
            "gravity.near_ground_band_m must be finite and >= 0");
    require(std::isfinite(gravity.near_ground_correlation_m) && gravity.near_ground_correlation_m > 0.0,
            "gravity.near_ground_correlation_m must be finite and > 0");
  }
}

StateMask active_mask(const ErrorModelConfig& c) {
  StateMask m{};
  for (int i = 0; i < 6; ++i) m[static_cast<std::size_t>(i)] = true;
  const bool gm3 = c.gravity.kind == GravityProcessKind::kGaussMarkov3;
  for (std::size_t i = 0; i < 3; ++i) {
    m[es::kAtt + i] = c.states.psi[i];
    m[es::kBa + i] = c.states.ba[i];
    m[es::kBg + i] = c.states.bg[i];
    m[es::kDg + i] = c.states.dg[i];
    m[es::kDg1 + i] = c.states.dg[i] && gm3;
    m[es::kDg2 + i] = c.states.dg[i] && gm3;
  }
  return m;
}

ErrorStateLayout::ErrorStateLayout(const ErrorModelConfig& config)
    : ErrorStateLayout(active_mask(config)) {}

ErrorStateLayout::ErrorStateLayout(const StateMask& mask) : mask_(mask) {
  for (int i = 0; i < kNumErrorStates; ++i)
    if (mask_[static_cast<std::size_t>(i)]) indices_.push_back(i);
}

Eigen::MatrixXd ErrorStateLayout::select(const ErrorMatrix& m) const {
  const Eigen::Index n = size();
  Eigen::MatrixXd out(n, n);
  for (Eigen::Index r = 0; r < n; ++r)
    for (Eigen::Index c = 0; c < n; ++c)
      out(r, c) = m(indices_[static_cast<std::size_t>(r)], indices_[static_cast<std::size_t>(c)]);
  return out;
}

Eigen::MatrixXd ErrorStateLayout::select_columns(const Eigen::MatrixXd& m) const {
  if (m.cols() != kNumErrorStates)
    throw std::invalid_argument("ErrorStateLayout::select_columns: matrix has " +
                                std::to_string(m.cols()) + " columns, expected 24");
  Eigen::MatrixXd out(m.rows(), size());
  for (Eigen::Index c = 0; c < out.cols(); ++c)
    out.col(c) = m.col(indices_[static_cast<std::size_t>(c)]);
  return out;
}

std::vector<std::string> ErrorStateLayout::names() const {
  std::vector<std::string> out;
  out.reserve(indices_.size());
  for (int i : indices_) out.emplace_back(name(i));
  return out;
}

std::string_view ErrorStateLayout::name(int i) {
  if (i < 0 || i >= kNumErrorStates)
    throw std::out_of_range("ErrorStateLayout::name: index " + std::to_string(i));
  return kStateNames[static_cast<std::size_t>(i)];
}

LinearizationPoint linearization_point(const NavState& nav, const Vector3d& f_b) {
  LinearizationPoint p;
  p.lat_rad = nav.lat_rad;
  p.h_m = nav.h_m;
  p.vel_ned_mps = nav.vel_ned_mps;
  p.c_nb = nav.q_nb.toRotationMatrix();
  p.f_ned_mps2 = p.c_nb * f_b;
  p.horizontal_speed_mps = std::hypot(nav.vel_ned_mps.x(), nav.vel_ned_mps.y());
  return p;
}

Matrix3d normal_gravity_gradient(double lat_rad, double h_m) {
  struct Cache {
    bool valid = false;
    double lat = 0.0, h = 0.0;
    Matrix3d gradient = Matrix3d::Zero();
  };
  thread_local Cache cache;
  if (cache.valid && std::abs(lat_rad - cache.lat) <= kGradientReuseLat_rad &&
      std::abs(h_m - cache.h) <= kGradientReuseH_m)
    return cache.gradient;
  const earth::Radii r = earth::radii(lat_rad);
  const Vector3d d_lat = (earth::normal_gravity_ned(lat_rad + kGradientStepLat_rad, h_m) -
                          earth::normal_gravity_ned(lat_rad - kGradientStepLat_rad, h_m)) /
                         (2.0 * kGradientStepLat_rad);
  const Vector3d d_h = (earth::normal_gravity_ned(lat_rad, h_m + kGradientStepH_m) -
                        earth::normal_gravity_ned(lat_rad, h_m - kGradientStepH_m)) /
                       (2.0 * kGradientStepH_m);
  Matrix3d g = Matrix3d::Zero();
  g.col(0) = d_lat / (r.meridian_m + h_m);  // δr_N = (M+h) δφ
  g.col(2) = -d_h;                          // δr_D = −δh
  cache = {true, lat_rad, h_m, g};
  return g;
}

ErrorMatrix system_matrix(const LinearizationPoint& p, const ErrorModelConfig& c) {
  using earth::skew;
  ErrorMatrix f = ErrorMatrix::Zero();
  const Matrix3d eye = Matrix3d::Identity();

  // Couplings present in both models.
  f.block<3, 3>(es::kPos, es::kVel) = eye;
  f.block<3, 3>(es::kVel, es::kAtt) = -skew(p.f_ned_mps2);  // ψ × f^n
  f.block<3, 3>(es::kVel, es::kBa) = -p.c_nb;               // δf_b = −δb_a
  f.block<3, 3>(es::kVel, es::kDg) = eye;                   // ĝ − g = δg error
  f.block<3, 3>(es::kAtt, es::kBg) = -p.c_nb;               // δω_ib = −δb_ω
  f.block<3, 3>(es::kBa, es::kBa) = -bias_decay_rate(c.sensor.accel_bias) * eye;
  f.block<3, 3>(es::kBg, es::kBg) = -bias_decay_rate(c.sensor.gyro_bias) * eye;
  if (c.gravity.kind == GravityProcessKind::kGaussMarkov3) {
    for (int i = 0; i < 3; ++i) {
      const double a = gravity_rate(p, c.gravity, i);
      f(es::kDg + i, es::kDg1 + i) = a;
      f(es::kDg1 + i, es::kDg2 + i) = a;
      f(es::kDg2 + i, es::kDg + i) = -a;
      f(es::kDg2 + i, es::kDg1 + i) = -3.0 * a;
      f(es::kDg2 + i, es::kDg2 + i) = -3.0 * a;
    }
  }

  if (c.kind == ErrorModelKind::kFull) {
    const earth::Radii r = earth::radii(p.lat_rad);
    const double rm = r.meridian_m + p.h_m;
    const double rn = r.prime_vertical_m + p.h_m;
    const double sl = std::sin(p.lat_rad);
    const double cl = std::cos(p.lat_rad);
    const double tl = sl / cl;
    const double om = earth::kOmegaIe_radps;
    const Vector3d& v = p.vel_ned_mps;
    const Vector3d w_ie(om * cl, 0.0, -om * sl);
    const Vector3d w_en(v.y() / rn, -v.x() / rm, -v.y() * tl / rn);

    Matrix3d dwie_dr = Matrix3d::Zero();
    dwie_dr(0, 0) = -om * sl / rm;
    dwie_dr(2, 0) = -om * cl / rm;
    Matrix3d dwen_dr = Matrix3d::Zero();
    dwen_dr(2, 0) = -v.y() / (cl * cl * rm * rn);
    dwen_dr(0, 2) = v.y() / (rn * rn);
    dwen_dr(1, 2) = -v.x() / (rm * rm);
    dwen_dr(2, 2) = -v.y() * tl / (rn * rn);
    Matrix3d dwen_dv = Matrix3d::Zero();
    dwen_dv(0, 1) = 1.0 / rn;
    dwen_dv(1, 0) = -1.0 / rm;
    dwen_dv(2, 1) = -tl / rn;

    Matrix3d frr = Matrix3d::Zero();
    frr(0, 0) = -v.z() / rm;
    frr(0, 2) = v.x() / rm;
    frr(1, 0) = v.y() * tl / rm;
    frr(1, 1) = -v.z() / rn - v.x() * tl / rm;
    frr(1, 2) = v.y() / rn;

    f.block<3, 3>(es::kPos, es::kPos) = frr;
    f.block<3, 3>(es::kVel, es::kPos) =
        skew(v) * (2.0 * dwie_dr + dwen_dr) + normal_gravity_gradient(p.lat_rad, p.h_m);
    f.block<3, 3>(es::kVel, es::kVel) = -skew(2.0 * w_ie + w_en) + skew(v) * dwen_dv;
    f.block<3, 3>(es::kAtt, es::kPos) = -(dwie_dr + dwen_dr);
    f.block<3, 3>(es::kAtt, es::kVel) = -dwen_dv;
    f.block<3, 3>(es::kAtt, es::kAtt) = -skew(w_ie + w_en);
  }

  const StateMask m = active_mask(c);
  for (int i = 0; i < kNumErrorStates; ++i) {
    if (m[static_cast<std::size_t>(i)]) continue;
    f.row(i).setZero();
    f.col(i).setZero();
  }
  return f;
}

ErrorMatrix system_matrix(const NavState& nav, const Vector3d& f_b, const ErrorModelConfig& c) {
  return system_matrix(linearization_point(nav, f_b), c);
}

ErrorMatrix transition_first_order(const ErrorMatrix& f, double dt_s) {
  return ErrorMatrix::Identity() + f * dt_s;
}

ErrorVector process_noise_density(const LinearizationPoint& p, const ErrorModelConfig& c) {
  ErrorVector q = ErrorVector::Zero();
  const double qa = bias_noise_density(c.sensor.accel_bias);
  const double qg = bias_noise_density(c.sensor.gyro_bias);
  for (int i = 0; i < 3; ++i) {
    q(es::kVel + i) = c.sensor.vrw_mps_per_sqrts * c.sensor.vrw_mps_per_sqrts;
    q(es::kAtt + i) = c.sensor.arw_rad_per_sqrts * c.sensor.arw_rad_per_sqrts;
    q(es::kBa + i) = qa;
    q(es::kBg + i) = qg;
    if (c.gravity.kind == GravityProcessKind::kGaussMarkov3) {
      const double s = c.gravity.sigma_mps2(i);
      q(es::kDg2 + i) = gravity_rate(p, c.gravity, i) * kGm3NoiseFactor * s * s;
    }
  }
  const StateMask m = active_mask(c);
  for (int i = 0; i < kNumErrorStates; ++i)
    if (!m[static_cast<std::size_t>(i)]) q(i) = 0.0;
  return q;
}

ErrorMatrix discrete_process_noise(const ErrorMatrix& phi, const ErrorVector& q, double dt_s) {
  // Φ diag(q) Φᵀ = Σ_k q_k φ_k φ_kᵀ over the (≤ 15) non-zero densities.
  ErrorMatrix qd = ErrorMatrix::Zero();
  for (int k = 0; k < kNumErrorStates; ++k) {
    if (q(k) == 0.0) continue;
    qd.noalias() += q(k) * phi.col(k) * phi.col(k).transpose();
  }
  qd.diagonal() += q;
  qd *= 0.5 * dt_s;
  return 0.5 * (qd + qd.transpose());
}

ErrorMatrix transition_third_order(const ErrorMatrix& a) {
  using Rm = SparseRows<kNumErrorStates>::RowMajorMatrix;
  const SparseRows<kNumErrorStates> sa(a);
  Rm inner = a * (1.0 / 3.0);  // I + A/3
  inner.diagonal().array() += 1.0;
  Rm mid;
  sa.multiply(inner, mid);  // A (I + A/3)
  mid *= 0.5;
  mid.diagonal().array() += 1.0;  // I + A/2 (I + A/3)
  Rm phi;
  sa.multiply(mid, phi);
  phi.diagonal().array() += 1.0;  // I + A (I + A/2 (I + A/3))
  return phi;
}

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

AuxVector AuxiliaryState::to_vector() const {
  AuxVector v;
  v << accel_bias_mps2, gyro_bias_radps, gravity;
  return v;
}

AuxiliaryState AuxiliaryState::from_vector(const AuxVector& v) {
  AuxiliaryState a;
  a.accel_bias_mps2 = v.segment<3>(0);
  a.gyro_bias_radps = v.segment<3>(3);
  a.gravity = v.segment<9>(6);
  return a;
}

void apply_correction(const ErrorVector& dx, NavState& nav, AuxiliaryState& aux) {
  if (!dx.allFinite())
    throw std::invalid_argument("apply_correction: non-finite error state at t = " +
                                std::to_string(nav.time_s));
  const earth::Radii r = earth::radii(nav.lat_rad);
  const double rm = r.meridian_m + nav.h_m;
  const double rn = r.prime_vertical_m + nav.h_m;
  nav.lon_rad -= dx(es::kPos + 1) / (rn * std::cos(nav.lat_rad));
  nav.lat_rad -= dx(es::kPos) / rm;
  nav.h_m += dx(es::kPos + 2);
  nav.vel_ned_mps -= dx.segment<3>(es::kVel);
  nav.q_nb = (earth::rotation_vector_to_quaternion(-dx.segment<3>(es::kAtt)) * nav.q_nb)
                 .normalized();
  aux.accel_bias_mps2 -= dx.segment<3>(es::kBa);
  aux.gyro_bias_radps -= dx.segment<3>(es::kBg);
  aux.gravity -= dx.segment<9>(es::kDg);
}

void add_error(const ErrorVector& dx, NavState& nav, AuxiliaryState& aux) {
  const earth::Radii r = earth::radii(nav.lat_rad);
  const double rm = r.meridian_m + nav.h_m;
  const double rn = r.prime_vertical_m + nav.h_m;
  nav.lon_rad += dx(es::kPos + 1) / (rn * std::cos(nav.lat_rad));
  nav.lat_rad += dx(es::kPos) / rm;
  nav.h_m -= dx(es::kPos + 2);
  nav.vel_ned_mps += dx.segment<3>(es::kVel);
  nav.q_nb = (earth::rotation_vector_to_quaternion(dx.segment<3>(es::kAtt)) * nav.q_nb)
                 .normalized();
  aux.accel_bias_mps2 += dx.segment<3>(es::kBa);
  aux.gyro_bias_radps += dx.segment<3>(es::kBg);
  aux.gravity += dx.segment<9>(es::kDg);
}

NavErrorVector navigation_error(const NavState& est, const NavState& truth) {
  const earth::Radii r = earth::radii(truth.lat_rad);
  double dlon = est.lon_rad - truth.lon_rad;
  dlon = std::remainder(dlon, 2.0 * M_PI);
  NavErrorVector e;
  e(0) = (r.meridian_m + truth.h_m) * (est.lat_rad - truth.lat_rad);
  e(1) = (r.prime_vertical_m + truth.h_m) * std::cos(truth.lat_rad) * dlon;
  e(2) = -(est.h_m - truth.h_m);
  e.segment<3>(3) = est.vel_ned_mps - truth.vel_ned_mps;
  e.segment<3>(6) = earth::quaternion_to_rotation_vector(est.q_nb * truth.q_nb.conjugate());
  return e;
}

ObservationMatrix3 observation_position(const NavState& nav, const Vector3d& lever_b) {
  ObservationMatrix3 h = ObservationMatrix3::Zero();
  h.block<3, 3>(0, es::kPos).setIdentity();
  h.block<3, 3>(0, es::kAtt) = -earth::skew(nav.q_nb * lever_b);
  return h;
}

ObservationMatrix3 observation_velocity(const NavState& nav, const Vector3d& omega_ib_b,
                                        const Vector3d& lever_b) {
  using earth::skew;
  const Matrix3d c = nav.q_nb.toRotationMatrix();
  const Vector3d u = c * omega_ib_b.cross(lever_b);
  const Vector3d l_n = c * lever_b;
  ObservationMatrix3 h = ObservationMatrix3::Zero();
  h.block<3, 3>(0, es::kVel).setIdentity();
  h.block<3, 3>(0, es::kAtt) = -skew(u) + skew(earth::earth_rate_ned(nav.lat_rad)) * skew(l_n);
  h.block<3, 3>(0, es::kBg) = c * skew(lever_b);
  return h;
}

Vector3d antenna_velocity(const NavState& nav, const Vector3d& omega_ib_b,
                          const Vector3d& lever_b) {
  const Matrix3d c = nav.q_nb.toRotationMatrix();
  return nav.vel_ned_mps + c * omega_ib_b.cross(lever_b) -
         earth::earth_rate_ned(nav.lat_rad).cross(c * lever_b);
}

Vector3d antenna_position_residual(const NavState& nav, const Vector3d& lever_b,
                                   const GnssFix& fix) {
  const Vector3d d = earth::ned_offset({nav.lat_rad, nav.lon_rad, nav.h_m},
                                       {fix.lat_rad, fix.lon_rad, fix.h_m});
  return nav.q_nb * lever_b - d;
}

AuxiliaryState propagate_auxiliary(const AuxiliaryState& aux, const ErrorMatrix& phi) {
  const AuxVector v = phi.bottomRightCorner<kNumAuxStates, kNumAuxStates>() * aux.to_vector();
  return AuxiliaryState::from_vector(v);
}

}  // namespace strapgrav
