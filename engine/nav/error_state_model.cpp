#include "engine/nav/error_state_model.hpp"

#include <array>
#include <cmath>

#include <Eigen/Geometry>

#include "engine/core/units.hpp"
#include "engine/earth/earth.hpp"
#include "engine/nav/detail/sparse_rows.hpp"

namespace strapgrav {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

/// Central-difference step in latitude for Γ, rad (≈ 6 m).
constexpr double kGradientStepLat_rad = 1e-6;
/// Central-difference step in height for Γ, m.
constexpr double kGradientStepH_m = 1.0;
/// Γ is reused within this latitude change, rad (≈ 64 m).
constexpr double kGradientReuseLat_rad = 1e-5;
/// Γ is reused within this height change, m.
constexpr double kGradientReuseH_m = 50.0;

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

}  // namespace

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
    const earth::LatitudeSinCos lat(p.lat_rad);
    const earth::Radii r = earth::radii(lat);
    const double rm = r.meridian_m + p.h_m;
    const double rn = r.prime_vertical_m + p.h_m;
    const double sl = lat.sin_lat;
    const double cl = lat.cos_lat;
    const double tl = sl / cl;
    const double om = earth::kOmegaIe_radps;
    const Vector3d& v = p.vel_ned_mps;
    const Vector3d w_ie = earth::earth_rate_ned(lat);
    const Vector3d w_en = earth::transport_rate_ned_tan(tl, p.h_m, v, r);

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
  // Φ diag(q) Φᵀ = Σ_k q_k φ_k φ_kᵀ over the (≤ 15) non-zero densities. Each
  // column φ_k of Φ has few non-zero rows (≈ 9 of 24: the state itself and
  // what it drives), so each outer product touches only those rows and
  // columns: ≈ 1/7 of the dense work, and the same sums (the skipped terms
  // are exact zeros).
  ErrorMatrix qd = ErrorMatrix::Zero();
  std::array<int, kNumErrorStates> rows{};
  for (int k = 0; k < kNumErrorStates; ++k) {
    if (q(k) == 0.0) continue;
    int n = 0;
    for (int i = 0; i < kNumErrorStates; ++i)
      if (phi(i, k) != 0.0) rows[static_cast<std::size_t>(n++)] = i;
    for (int b = 0; b < n; ++b) {
      const int j = rows[static_cast<std::size_t>(b)];
      const double qphi_j = q(k) * phi(j, k);
      for (int a = 0; a < n; ++a) {
        const int i = rows[static_cast<std::size_t>(a)];
        qd(i, j) += qphi_j * phi(i, k);
      }
    }
  }
  qd.diagonal() += q;
  qd *= 0.5 * dt_s;
  return 0.5 * (qd + qd.transpose());
}

ErrorMatrix transition_third_order(const ErrorMatrix& a) {
  using Rm = detail::SparseRows<kNumErrorStates>::RowMajorMatrix;
  const detail::SparseRows<kNumErrorStates> sa(a);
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

ErrorPattern transition_pattern(const ErrorModelConfig& config) {
  // Three points far from any special case: no zero latitude, velocity or
  // force component, and attitudes without a zero entry in C_b^n.
  struct Generic {
    double lat_deg, h_m, vn, ve, vd, fn, fe, fd, roll_deg, pitch_deg, yaw_deg;
  };
  constexpr std::array<Generic, 3> points{{{31.7, 812.0, 61.3, -37.9, 1.7, 0.83, -0.41, -9.62, 7.3, -4.1, 37.0},
                                           {-52.3, 4420.0, -18.2, 93.4, -2.9, -1.37, 2.21, -10.4, -23.0, 11.0, 151.0},
                                           {68.9, 2100.0, 7.9, 4.4, 0.6, 0.12, 0.27, -9.71, 2.9, 1.3, -98.0}}};
  ErrorPattern reach = ErrorPattern::Constant(false);
  for (int i = 0; i < kNumErrorStates; ++i) reach(i, i) = true;
  for (const Generic& g : points) {
    LinearizationPoint p;
    p.lat_rad = g.lat_deg * kDeg_rad;
    p.h_m = g.h_m;
    p.vel_ned_mps = Vector3d(g.vn, g.ve, g.vd);
    p.f_ned_mps2 = Vector3d(g.fn, g.fe, g.fd);
    p.c_nb = (Eigen::AngleAxisd(g.yaw_deg * kDeg_rad, Vector3d::UnitZ()) *
              Eigen::AngleAxisd(g.pitch_deg * kDeg_rad, Vector3d::UnitY()) *
              Eigen::AngleAxisd(g.roll_deg * kDeg_rad, Vector3d::UnitX()))
                 .toRotationMatrix();
    p.horizontal_speed_mps = std::hypot(g.vn, g.ve);
    reach = reach.array() || (system_matrix(p, config).array() != 0.0);
  }
  // Transitive closure: add i ← k ← j until nothing changes (≤ log₂ 24 rounds).
  for (bool grew = true; grew;) {
    grew = false;
    ErrorPattern next = reach;
    for (int i = 0; i < kNumErrorStates; ++i)
      for (int k = 0; k < kNumErrorStates; ++k)
        if (reach(i, k))
          for (int j = 0; j < kNumErrorStates; ++j) next(i, j) = next(i, j) || reach(k, j);
    grew = next != reach;
    reach = next;
  }
  return reach;
}

AuxiliaryState propagate_auxiliary(const AuxiliaryState& aux, const ErrorMatrix& phi) {
  const AuxVector v = phi.bottomRightCorner<kNumAuxStates, kNumAuxStates>() * aux.to_vector();
  return AuxiliaryState::from_vector(v);
}

}  // namespace strapgrav
