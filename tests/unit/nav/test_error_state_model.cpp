// The 24-state error model: F against a numerical linearization of the actual
// mechanization, H by perturbation, Q positive semidefinite, the GM3 gravity
// process stationary, the closed-loop correction the inverse of the error.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

#include "engine/earth/earth.hpp"
#include "engine/nav/error_model_config.hpp"
#include "engine/nav/error_state.hpp"
#include "engine/nav/error_state_layout.hpp"
#include "engine/nav/error_state_model.hpp"
#include "engine/nav/gnss_observation.hpp"
#include "engine/nav/initial_uncertainty.hpp"
#include "engine/nav/mechanization.hpp"
#include "engine/nav/transition_accumulator.hpp"
#include "engine/processing/processing_config.hpp"

using namespace strapgrav;
using Eigen::Vector3d;

namespace {

constexpr double kImuRate_hz = 300.0;

/// A constant gravity disturbance (for the δg columns).
class ConstantField final : public DisturbanceField {
 public:
  explicit ConstantField(const Vector3d& dg) : dg_(dg) {}
  Vector3d disturbance_ned(double, double, double) const override { return dg_; }

 private:
  Vector3d dg_;
};

/// Synthetic manoeuvring IMU data: specific force and rates varying smoothly.
std::vector<ImuSample> make_imu(double t0, double duration_s) {
  const double dt = 1.0 / kImuRate_hz;
  const int n = static_cast<int>(std::lround(duration_s * kImuRate_hz));
  std::vector<ImuSample> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int k = 1; k <= n; ++k) {
    const double tm = (k - 0.5) * dt;  // mid-interval
    ImuSample s;
    s.time_s = t0 + k * dt;
    const Vector3d f(0.4 + 0.3 * std::sin(0.21 * tm), -0.3 + 0.2 * std::cos(0.13 * tm),
                     -9.81 + 0.1 * std::sin(0.4 * tm));
    const Vector3d w(0.010 * std::sin(0.3 * tm), -0.006 + 0.004 * std::cos(0.17 * tm),
                     0.015 * std::cos(0.11 * tm));
    s.dv_mps = f * dt;
    s.dtheta_rad = w * dt;
    out.push_back(s);
  }
  return out;
}

NavState initial_state() {
  NavState s;
  s.time_s = 1000.0;
  s.lat_rad = 50.0 * M_PI / 180.0;
  s.lon_rad = 10.0 * M_PI / 180.0;
  s.h_m = 3000.0;
  s.vel_ned_mps = Vector3d(90.0, 40.0, -1.5);
  s.q_nb = earth::euler_to_quaternion(0.08, 0.03, 0.5);
  return s;
}

/// Apply a bias error to an IMU sample: the corrected increments of an
/// estimate whose bias is off by (dba, dbg) are ũ − b̂·dt = u − δb·dt.
ImuSample biased(const ImuSample& s, double dt, const Vector3d& dba, const Vector3d& dbg) {
  ImuSample o = s;
  o.dv_mps -= dba * dt;
  o.dtheta_rad -= dbg * dt;
  return o;
}

/// Mechanize from `start` with the IMU data, an error δx injected at the
/// start (navigation, bias and δg parts), and return the final state.
NavState run(const NavState& start, const std::vector<ImuSample>& imu, const ErrorVector& dx) {
  NavState s = start;
  AuxiliaryState aux;
  add_error(dx, s, aux);
  const ConstantField field(aux.gravity_disturbance());
  const DisturbedGravityModel gravity(field);
  ImuSample prev;
  double t = start.time_s;
  for (std::size_t k = 0; k < imu.size(); ++k) {
    const double dt = imu[k].time_s - t;
    const ImuSample cur = biased(imu[k], dt, aux.accel_bias_mps2, aux.gyro_bias_radps);
    s = mechanize(s, k == 0 ? cur : prev, cur, gravity);
    prev = cur;
    t = imu[k].time_s;
  }
  return s;
}

/// Product-mode transition along the unperturbed trajectory.
ErrorMatrix numerical_phi_along(const NavState& start, const std::vector<ImuSample>& imu,
                                const ErrorModelConfig& cfg, NavState* end = nullptr) {
  const NormalGravityModel gravity;
  TransitionAccumulator acc(TransitionMode::kProduct);
  NavState s = start;
  for (std::size_t k = 0; k < imu.size(); ++k) {
    const NavState next = mechanize(s, k == 0 ? imu[k] : imu[k - 1], imu[k], gravity);
    acc.add(s, next, imu[k].dv_mps, cfg);
    s = next;
  }
  if (end != nullptr) *end = s;
  return acc.transition(cfg);
}

/// Central-difference error response of the mechanization to δx.
NavErrorVector linear_response(const NavState& start, const std::vector<ImuSample>& imu,
                               const NavState& nominal_end, const ErrorVector& dx) {
  const NavErrorVector ep = navigation_error(run(start, imu, dx), nominal_end);
  const NavErrorVector em = navigation_error(run(start, imu, -dx), nominal_end);
  return 0.5 * (ep - em);
}

/// Perturbation sizes per state block.
ErrorVector perturbation_sizes() {
  ErrorVector d = ErrorVector::Zero();
  d.segment<3>(es::kPos).setConstant(20.0);
  d.segment<3>(es::kVel).setConstant(0.05);
  d.segment<3>(es::kAtt).setConstant(2e-4);
  d.segment<3>(es::kBa).setConstant(1e-3);
  d.segment<3>(es::kBg).setConstant(1e-5);
  d.segment<3>(es::kDg).setConstant(1e-3);
  return d;
}

ErrorModelConfig full_config() {
  ErrorModelConfig c;
  c.kind = ErrorModelKind::kFull;
  c.sensor = filter_sensor_noise(filter_imu_model("navigation-grade"));
  return c;
}

/// The full model with δg as a random constant: the mechanization runs with
/// a constant disturbance (the GM3 dynamics are tested on their own).
ErrorModelConfig constant_gravity_config() {
  ErrorModelConfig c = full_config();
  c.gravity.kind = GravityProcessKind::kRandomConstant;
  return c;
}

}  // namespace

// F of the full model reproduces the mechanization's error growth, column by
// column, over 10 s of manoeuvring flight: the central-difference response
// (second-order terms cancel) against Φ·δx with Φ = Π exp(F_k dt).
TEST(ErrorStateModel, SystemMatrixMatchesMechanizationOver10s) {
  const NavState start = initial_state();
  const auto imu = make_imu(start.time_s, 10.0);
  const ErrorModelConfig cfg = constant_gravity_config();
  NavState end;
  const ErrorMatrix phi = numerical_phi_along(start, imu, cfg, &end);
  const ErrorVector sizes = perturbation_sizes();
  const char* blocks[] = {"dr", "dv", "psi", "ba", "bg", "dg"};
  for (int i = 0; i < 18; ++i) {
    ErrorVector dx = ErrorVector::Zero();
    dx(i) = sizes(i);
    const NavErrorVector num = linear_response(start, imu, end, dx);
    const NavErrorVector lin = (phi * dx).head<kNumNavStates>();
    // Per-block comparison, relative to that block's response.
    for (int b = 0; b < 3; ++b) {
      const double scale = std::max(num.segment<3>(3 * b).norm(), 1e-12);
      const double diff = (num - lin).segment<3>(3 * b).norm();
      EXPECT_LT(diff, 2e-4 * scale + 1e-9)
          << "column " << ErrorStateLayout::name(i) << " (" << blocks[i / 3] << "), row block "
          << blocks[b] << ": numerical " << num.segment<3>(3 * b).transpose() << " vs Φδx "
          << lin.segment<3>(3 * b).transpose();
    }
  }
}

// Over 200 s the Earth-rate, transport-rate and gravity-gradient terms of the
// full model are visible: the full model matches the mechanization, the
// simplified model does not (position, velocity and attitude columns).
TEST(ErrorStateModel, FullModelTermsMatterOver200s) {
  const NavState start = initial_state();
  const auto imu = make_imu(start.time_s, 200.0);
  ErrorModelConfig full = constant_gravity_config();
  ErrorModelConfig simple = full;
  simple.kind = ErrorModelKind::kSimplified;
  NavState end;
  const ErrorMatrix phi_full = numerical_phi_along(start, imu, full, &end);
  const ErrorMatrix phi_simple = numerical_phi_along(start, imu, simple);
  const ErrorVector sizes = perturbation_sizes();
  for (int i = 0; i < 18; ++i) {
    ErrorVector dx = ErrorVector::Zero();
    dx(i) = sizes(i);
    const NavErrorVector num = linear_response(start, imu, end, dx);
    const double err_full = (num - (phi_full * dx).head<kNumNavStates>()).norm();
    const double err_simple = (num - (phi_simple * dx).head<kNumNavStates>()).norm();
    // Measured: full-model residuals ≤ 4e-5 of the response, simplified
    // model ≥ 1e-2 (the Earth-rate/transport/gradient terms).
    EXPECT_LT(err_full, 2e-4 * num.norm()) << ErrorStateLayout::name(i);
    if (i < kNumNavStates) {
      EXPECT_GT(err_simple, 20.0 * err_full) << ErrorStateLayout::name(i);
    }
  }
}

// The interval-mean second-order transition equals the exact product over a
// 0.1 s covariance interval of 30 IMU epochs.
TEST(ErrorStateModel, AccumulatedTransitionMatchesProduct) {
  const NavState start = initial_state();
  const auto imu = make_imu(start.time_s, 0.1);
  const ErrorModelConfig cfg = full_config();
  const NormalGravityModel gravity;
  TransitionAccumulator fast(TransitionMode::kSecondOrderMean);
  TransitionAccumulator exact(TransitionMode::kProduct);
  NavState s = start;
  for (std::size_t k = 0; k < imu.size(); ++k) {
    const NavState next = mechanize(s, k == 0 ? imu[k] : imu[k - 1], imu[k], gravity);
    fast.add(s, next, imu[k].dv_mps, cfg);
    exact.add(s, next, imu[k].dv_mps, cfg);
    s = next;
  }
  EXPECT_EQ(fast.steps(), 30);
  EXPECT_NEAR(fast.duration_s(), 0.1, 1e-12);
  const ErrorMatrix a = fast.transition(cfg);
  const ErrorMatrix b = exact.transition(cfg);
  // Entries scaled by their size; the ψ→δr entries (½ f Δt²) included.
  Eigen::Index r = 0, c = 0;
  const double worst = (a - b).cwiseAbs().maxCoeff(&r, &c);
  EXPECT_LT(worst, 2e-5 * b.cwiseAbs().maxCoeff()) << r << "," << c << " " << a(r, c) << " vs " << b(r, c);
  EXPECT_NEAR(a(es::kPos, es::kAtt + 1), b(es::kPos, es::kAtt + 1),
              1e-3 * std::abs(b(es::kPos, es::kAtt + 1)));
  // Process noise symmetric and PSD.
  const ErrorMatrix qd = fast.process_noise(a, cfg);
  EXPECT_LT((qd - qd.transpose()).norm(), 1e-30);
  Eigen::SelfAdjointEigenSolver<ErrorMatrix> es(qd);
  EXPECT_GE(es.eigenvalues().minCoeff(), -1e-25);
}

// The structural pattern of Φ holds every non-zero of the transition over
// 20 s of manoeuvres (200 intervals multiplied, as the filter's Φ since the
// stored epoch), in both accumulation modes; and it is far from dense (the
// RTS smoother stores only its entries).
TEST(ErrorStateModel, TransitionPatternHoldsEveryNonZeroOfPhi) {
  const ErrorModelConfig cfg = full_config();
  const ErrorPattern pattern = transition_pattern(cfg);
  const auto stored = pattern.count();
  EXPECT_LT(stored, kNumErrorStates * kNumErrorStates / 2);
  EXPECT_GE(stored, 150);  // nav block, biases into it, δg into δv, the gravity process
  for (int i = 0; i < kNumErrorStates; ++i) EXPECT_TRUE(pattern(i, i));
  const NavState start = initial_state();
  const auto imu = make_imu(start.time_s, 20.0);
  const NormalGravityModel gravity;
  for (const TransitionMode mode : {TransitionMode::kSecondOrderMean, TransitionMode::kProduct}) {
    TransitionAccumulator acc(mode);
    ErrorMatrix since = ErrorMatrix::Identity();
    NavState s = start;
    for (std::size_t k = 0; k < imu.size(); ++k) {
      const NavState next = mechanize(s, k == 0 ? imu[k] : imu[k - 1], imu[k], gravity);
      acc.add(s, next, imu[k].dv_mps, cfg);
      s = next;
      if (acc.steps() == 30) {  // 0.1 s
        const ErrorMatrix phi = acc.transition(cfg);
        EXPECT_TRUE(((phi.array() != 0.0) && !pattern.array()).count() == 0);
        since = (phi * since).eval();
        acc.reset();
      }
    }
    Eigen::Index outside = 0;
    for (int r = 0; r < kNumErrorStates; ++r)
      for (int c = 0; c < kNumErrorStates; ++c)
        if (since(r, c) != 0.0 && !pattern(r, c)) ++outside;
    EXPECT_EQ(outside, 0);
    // Every stored entry is reached by these manoeuvres: the pattern is not
    // padded (up to entries whose terms cancel exactly).
    EXPECT_GT((since.array() != 0.0).count(), stored - 10);
  }
}

// H_position and H_velocity with a lever arm, checked by perturbing the true
// state: the predicted antenna position/velocity of the estimate minus the
// true antenna position/velocity equals H·δx (central differences).
TEST(ErrorStateModel, ObservationMatricesByPerturbation) {
  NavState truth = initial_state();
  const Vector3d lever(1.2, -0.5, -2.0);
  const Vector3d omega(0.05, -0.03, 0.08);  // true ω_ib^b, rad/s
  const Vector3d l_n = truth.q_nb * lever;
  const earth::Geodetic ant = earth::offset_by_ned({truth.lat_rad, truth.lon_rad, truth.h_m}, l_n);
  GnssFix fix;
  fix.time_s = truth.time_s;
  fix.lat_rad = ant.lat_rad;
  fix.lon_rad = ant.lon_rad;
  fix.h_m = ant.h_m;
  const Vector3d v_ant_true = antenna_velocity(truth, omega, lever);
  const ObservationMatrix3 hp = observation_position(truth, lever);
  const ObservationMatrix3 hv = observation_velocity(truth, omega, lever);
  ErrorVector sizes = perturbation_sizes();
  sizes.segment<3>(es::kAtt).setConstant(1e-3);
  sizes.segment<3>(es::kBg).setConstant(1e-3);
  for (int i = 0; i < 18; ++i) {
    ErrorVector dx = ErrorVector::Zero();
    dx(i) = sizes(i);
    Vector3d yp[2];
    Vector3d yv[2];
    for (int s = 0; s < 2; ++s) {
      NavState est = truth;
      AuxiliaryState aux;
      add_error(s == 0 ? dx : ErrorVector(-dx), est, aux);
      const Vector3d omega_est = omega - aux.gyro_bias_radps;  // ω̂ = ω − δb_ω
      yp[s] = antenna_position_residual(est, lever, fix);
      yv[s] = antenna_velocity(est, omega_est, lever) - v_ant_true;
    }
    const Vector3d num_p = 0.5 * (yp[0] - yp[1]);
    const Vector3d num_v = 0.5 * (yv[0] - yv[1]);
    EXPECT_LT((num_p - hp * dx).norm(), 1e-6 * sizes(i) + 1e-9)
        << ErrorStateLayout::name(i) << ": " << num_p.transpose() << " vs "
        << (hp * dx).transpose();
    // Tolerance: the latitude dependence of ω_ie in the lever-arm term is
    // neglected in H (below 1e-9 m/s for 20 m).
    EXPECT_LT((num_v - hv * dx).norm(), 1e-6 * num_v.norm() + 1e-9)
        << ErrorStateLayout::name(i) << ": " << num_v.transpose() << " vs "
        << (hv * dx).transpose();
  }
  // The position residual of an error-free state is zero.
  EXPECT_LT(antenna_position_residual(truth, lever, fix).norm(), 1e-8);
}

// Q from the noise densities is positive semidefinite, discrete Q_d too, and
// the inactive states carry none.
TEST(ErrorStateModel, ProcessNoisePositiveSemidefinite) {
  ErrorModelConfig cfg = full_config();
  cfg.sensor.accel_bias.correlation_time_s = 3600.0;
  cfg.states.bg = {false, false, true};
  const NavState nav = initial_state();
  const auto p = linearization_point(nav, Vector3d(0.3, -0.2, -9.8));
  const ErrorVector q = process_noise_density(p, cfg);
  EXPECT_GE(q.minCoeff(), 0.0);
  EXPECT_GT(q(es::kVel), 0.0);
  EXPECT_GT(q(es::kDg2 + 2), 0.0);
  EXPECT_EQ(q(es::kBg), 0.0);
  EXPECT_NEAR(q(es::kBa), 2.0 * std::pow(cfg.sensor.accel_bias.sigma, 2) / 3600.0 +
                              std::pow(cfg.sensor.accel_bias.random_walk, 2),
              1e-30);
  const ErrorMatrix phi = transition_first_order(system_matrix(p, cfg), 0.1);
  const ErrorMatrix qd = discrete_process_noise(phi, q, 0.1);
  Eigen::SelfAdjointEigenSolver<ErrorMatrix> es(qd);
  EXPECT_GE(es.eigenvalues().minCoeff(), -1e-12 * es.eigenvalues().maxCoeff());
  EXPECT_EQ(qd.row(es::kBg).norm(), 0.0);
}

// The scaled GM3 realisation: its stationary covariance solves the Lyapunov
// equation F P + P Fᵀ + Q = 0, in the time and in the distance domain, and
// the distance-domain process stands still at rest.
TEST(ErrorStateModel, GravityProcessStationary) {
  for (auto domain : {CorrelationDomain::kTime, CorrelationDomain::kDistance}) {
    ErrorModelConfig cfg = full_config();
    cfg.gravity.domain = domain;
    cfg.gravity.sigma_mps2 = Vector3d(5e-5, 7e-5, 2e-4);
    const NavState nav = initial_state();
    const auto p = linearization_point(nav, Vector3d(0.0, 0.0, -9.8));
    const ErrorMatrix f = system_matrix(p, cfg);
    const ErrorVector q = process_noise_density(p, cfg);
    const ErrorMatrix p0 = initial_covariance({}, cfg);
    const Eigen::Matrix<double, 9, 9> fg = f.block<9, 9>(es::kDg, es::kDg);
    const Eigen::Matrix<double, 9, 9> pg = p0.block<9, 9>(es::kDg, es::kDg);
    const Eigen::Matrix<double, 9, 9> lyap =
        fg * pg + pg * fg.transpose() + Eigen::Matrix<double, 9, 9>(q.tail<9>().asDiagonal());
    EXPECT_LT(lyap.cwiseAbs().maxCoeff(), 1e-12 * q.tail<9>().maxCoeff());
  }
  ErrorModelConfig cfg = full_config();
  NavState rest = initial_state();
  rest.vel_ned_mps.setZero();
  const auto p = linearization_point(rest, Vector3d(0.0, 0.0, -9.8));
  EXPECT_EQ((system_matrix(p, cfg).block<9, 9>(es::kDg, es::kDg).norm()), 0.0);
  EXPECT_EQ(process_noise_density(p, cfg).tail<9>().norm(), 0.0);
}

// Closed-loop correction removes exactly the error that add_error injected,
// and navigation_error measures it (to second order).
TEST(ErrorStateModel, CorrectionInvertsError) {
  const NavState truth = initial_state();
  ErrorVector dx;
  for (int i = 0; i < kNumErrorStates; ++i) dx(i) = 1e-3 * std::sin(1.0 + i);
  dx.head<3>() *= 1e3;  // metres
  NavState est = truth;
  AuxiliaryState aux;
  add_error(dx, est, aux);
  const NavErrorVector e = navigation_error(est, truth);
  EXPECT_LT((e - dx.head<9>()).norm(), 1e-6);
  EXPECT_LT((aux.to_vector() - dx.tail<15>()).norm(), 1e-15);
  apply_correction(dx, est, aux);
  EXPECT_LT(navigation_error(est, truth).norm(), 1e-6);
  EXPECT_LT(aux.to_vector().norm(), 1e-15);
  ErrorVector bad = dx;
  bad(4) = std::nan("");
  EXPECT_THROW(apply_correction(bad, est, aux), std::invalid_argument);
}

// The index map of the observability study: subsets, names, selection; and
// the simplified model drops exactly the terms METHODS.md lists.
TEST(ErrorStateModel, LayoutAndSimplifiedModel) {
  ErrorModelConfig cfg = full_config();
  cfg.states.psi = {true, true, true};
  cfg.states.ba = {false, false, true};
  cfg.states.bg = {false, false, false};
  cfg.states.dg = {false, false, true};
  cfg.gravity.kind = GravityProcessKind::kRandomConstant;
  const ErrorStateLayout layout(cfg);
  ASSERT_EQ(layout.size(), 11);
  const auto names = layout.names();
  EXPECT_EQ(names[6], "psi_n");
  EXPECT_EQ(names[9], "ba_z");
  EXPECT_EQ(names[10], "dg_d");
  const NavState nav = initial_state();
  const ErrorMatrix f = system_matrix(nav, Vector3d(0.2, 0.1, -9.8), cfg);
  const Eigen::MatrixXd fs = layout.select(f);
  EXPECT_EQ(fs.rows(), 11);
  EXPECT_EQ(fs(5, 10), 1.0);  // δv_D ← δg_D
  EXPECT_NEAR(fs(5, 9), -nav.q_nb.toRotationMatrix()(2, 2), 1e-15);  // δv_D ← b_a,z
  EXPECT_EQ(f.row(es::kBg).norm() + f.col(es::kBg).norm(), 0.0);

  cfg.kind = ErrorModelKind::kSimplified;
  const ErrorMatrix g = system_matrix(nav, Vector3d(0.2, 0.1, -9.8), cfg);
  EXPECT_EQ((g.block<3, 3>(es::kPos, es::kPos).norm()), 0.0);   // F11
  EXPECT_EQ((g.block<3, 3>(es::kVel, es::kPos).norm()), 0.0);   // F21
  EXPECT_EQ((g.block<3, 3>(es::kVel, es::kVel).norm()), 0.0);   // F22
  EXPECT_EQ((g.block<3, 3>(es::kAtt, es::kPos).norm()), 0.0);   // F31
  EXPECT_EQ((g.block<3, 3>(es::kAtt, es::kVel).norm()), 0.0);   // F32
  EXPECT_EQ((g.block<3, 3>(es::kAtt, es::kAtt).norm()), 0.0);   // Ω_in = 0
  EXPECT_EQ(((g - f).block<3, 3>(es::kVel, es::kAtt).norm()), 0.0);
  EXPECT_THROW((void)layout.select_columns(Eigen::MatrixXd::Zero(3, 5)), std::invalid_argument);
}

// The normal-gravity gradient: the free-air term 2γ/R ≈ 3.086e-6 s⁻² on
// δr_D, and a much smaller latitude term.
TEST(ErrorStateModel, NormalGravityGradient) {
  const auto g = normal_gravity_gradient(50.0 * M_PI / 180.0, 3000.0);
  EXPECT_NEAR(g(2, 2), 3.086e-6, 0.01e-6);
  EXPECT_EQ(g.col(1).norm(), 0.0);
  EXPECT_LT(std::abs(g(2, 0)), 1e-8);
  EXPECT_GT(std::abs(g(2, 0)), 1e-10);
}

// Bad configuration is refused with the field named.
TEST(ErrorStateModel, ValidateRefusesBadValues) {
  ErrorModelConfig cfg;
  EXPECT_NO_THROW(cfg.validate());
  cfg.gravity.correlation_distance_m(2) = 0.0;
  EXPECT_THROW(cfg.validate(), std::invalid_argument);
  cfg = ErrorModelConfig{};
  cfg.sensor.vrw_mps_per_sqrts = -1.0;
  EXPECT_THROW(cfg.validate(), std::invalid_argument);
}
