// The RTS smoother: on linear-Gaussian problems it equals the batch
// (whole-interval) least-squares solution to 1e-9, in open and closed loop,
// with the 24-state model's own Φ/Q/H, and spilled storage gives results
// identical to in-memory storage.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <filesystem>
#include <random>
#include <vector>

#include "engine/earth/earth.hpp"
#include "engine/nav/error_model_config.hpp"
#include "engine/nav/error_state.hpp"
#include "engine/nav/error_state_model.hpp"
#include "engine/nav/gnss_observation.hpp"
#include "engine/nav/initial_uncertainty.hpp"
#include "engine/estimation/kalman_filter.hpp"
#include "engine/estimation/rts_smoother.hpp"
#include "engine/processing/processing_config.hpp"

using namespace strapgrav;

namespace {

/// A linear-Gaussian problem: x_{k+1} = Φ_k x_k + w_k, z_k = H_k x_k + v_k.
template <int N>
struct Problem {
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  Vec m0 = Vec::Zero();
  Mat p0 = Mat::Zero();
  std::vector<Mat> phi;                 // phi[k]: k → k+1
  std::vector<Mat> q;                   // q[k]: noise of k → k+1
  std::vector<Eigen::MatrixXd> h;       // h[k]: rows × N (0 rows: no measurement)
  std::vector<Eigen::MatrixXd> r;
  std::vector<Eigen::VectorXd> z;
  [[nodiscard]] int epochs() const { return static_cast<int>(h.size()); }
};

/// Batch solution in covariance form: the joint Gaussian prior of all
/// states conditioned on all measurements (handles singular Q and P0).
template <int N>
void batch_solution(const Problem<N>& pb, Eigen::VectorXd& mean, Eigen::MatrixXd& cov) {
  const int k_n = pb.epochs();
  const int n = N * k_n;
  Eigen::VectorXd m(n);
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(n, n);
  // Marginal priors and cross covariances Cov(x_j, x_i) = Φ_{j←i} P_i.
  std::vector<Eigen::Matrix<double, N, N>> p(k_n);
  m.segment<N>(0) = pb.m0;
  p[0] = pb.p0;
  for (int k = 1; k < k_n; ++k) {
    m.segment<N>(N * k) = pb.phi[k - 1] * m.segment<N>(N * (k - 1));
    p[k] = pb.phi[k - 1] * p[k - 1] * pb.phi[k - 1].transpose() + pb.q[k - 1];
  }
  for (int i = 0; i < k_n; ++i) {
    Eigen::Matrix<double, N, N> trans = Eigen::Matrix<double, N, N>::Identity();
    for (int j = i; j < k_n; ++j) {
      if (j > i) trans = pb.phi[j - 1] * trans;
      const Eigen::Matrix<double, N, N> c = trans * p[i];
      s.block<N, N>(N * j, N * i) = c;
      s.block<N, N>(N * i, N * j) = c.transpose();
    }
  }
  int rows = 0;
  for (const auto& hk : pb.h) rows += static_cast<int>(hk.rows());
  Eigen::MatrixXd hx = Eigen::MatrixXd::Zero(rows, n);
  Eigen::MatrixXd rx = Eigen::MatrixXd::Zero(rows, rows);
  Eigen::VectorXd zx(rows);
  int row = 0;
  for (int k = 0; k < k_n; ++k) {
    const auto mk = pb.h[k].rows();
    if (mk == 0) continue;
    hx.block(row, N * k, mk, N) = pb.h[k];
    rx.block(row, row, mk, mk) = pb.r[k];
    zx.segment(row, mk) = pb.z[k];
    row += static_cast<int>(mk);
  }
  const Eigen::MatrixXd sht = s * hx.transpose();
  const Eigen::MatrixXd inn = hx * sht + rx;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(inn);
  mean = m + sht * ldlt.solve(zx - hx * m);
  cov = s - sht * ldlt.solve(sht.transpose());
}

/// The stored payload: the nominal total state (raw doubles).
template <int N>
struct Nominal {
  double v[N];
};

/// Forward Kalman filter and RTS smoother; smoothed means and covariances of
/// all epochs in time order. Open loop: the filter state is the total state.
/// Closed loop: the filter state is d = truth − nominal (y = z − H·nominal =
/// H d + v), fed back into the nominal after every epoch and reset to zero;
/// the smoothed total is the stored nominal plus the smoother's correction.
template <int N>
void rts_solution(const Problem<N>& pb, bool closed_loop, const SmootherStorage& storage,
                  Eigen::VectorXd& mean, Eigen::MatrixXd& cov_blocks,
                  Eigen::MatrixXd* lag_blocks = nullptr,
                  const typename RtsSmoother<N, Nominal<N>>::Pattern& phi_pattern =
                      RtsSmoother<N, Nominal<N>>::Pattern::Constant(true)) {
  using Vec = Eigen::Matrix<double, N, 1>;
  using Smoother = RtsSmoother<N, Nominal<N>>;
  Smoother sm(storage, phi_pattern);
  const int k_n = pb.epochs();
  Vec nominal = closed_loop ? pb.m0 : Vec::Zero();
  KalmanFilter<N> kf(closed_loop ? Vec::Zero() : pb.m0, pb.p0);
  for (int k = 0; k < k_n; ++k) {
    typename Smoother::Epoch e;
    e.time_s = k;
    if (k > 0) {
      kf.predict(pb.phi[k - 1], pb.q[k - 1]);
      if (closed_loop) nominal = pb.phi[k - 1] * nominal;
      e.phi = pb.phi[k - 1];
    }
    e.x_prior = kf.x();
    e.p_prior = kf.P();
    const auto& hk = pb.h[k];
    for (Eigen::Index i = 0; i < hk.rows(); ++i) {  // scalar sequential updates
      const Eigen::Matrix<double, 1, N> h1 = hk.row(i);
      Eigen::Matrix<double, 1, 1> y;
      y(0) = pb.z[k](i) - (closed_loop ? (h1 * nominal)(0) : 0.0);
      const Eigen::Matrix<double, 1, 1> r1 = pb.r[k].block(i, i, 1, 1);
      const auto res = kf.template update<1>(h1, y, r1, 0.0);
      EXPECT_TRUE(res.accepted);
    }
    e.x_post = kf.x();
    e.p_post = kf.P();
    if (closed_loop) {
      e.feedback = e.x_post;
      nominal += kf.x();
      kf.reset_state();
    }
    for (int i = 0; i < N; ++i) e.payload.v[i] = nominal(i);
    sm.add(e);
  }
  mean.resize(N * k_n);
  cov_blocks.resize(N, N * k_n);
  int seen = 0;
  sm.run([&](const typename Smoother::Result& r) {
    const int k = static_cast<int>(r.time_s);
    const Vec stored = Eigen::Map<const Vec>(r.payload.v);
    mean.template segment<N>(N * k) = stored + r.correction;
    cov_blocks.template block<N, N>(0, N * k) = r.p;
    if (lag_blocks != nullptr) {
      lag_blocks->resize(N, N * k_n);
      lag_blocks->template block<N, N>(0, N * k) = r.gain * r.p_smoothed_next;
    }
    ++seen;
  });
  EXPECT_EQ(seen, k_n);
}

/// A random time-varying toy with N = 4 (position, velocity, bias, drift).
Problem<4> make_toy(int epochs, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Problem<4> pb;
  pb.m0 << 1.0, -0.5, 0.2, 0.0;
  Eigen::Matrix4d a;
  for (int i = 0; i < 16; ++i) a(i) = g(rng);
  pb.p0 = a * a.transpose() * 0.1 + Eigen::Matrix4d::Identity() * 0.05;
  for (int k = 0; k < epochs; ++k) {
    // Marginally stable (a batch in covariance form loses digits on an
    // exploding Φ^k; the RTS does not).
    Eigen::Matrix4d phi = 0.97 * Eigen::Matrix4d::Identity();
    phi(0, 1) = 0.5;
    phi(1, 2) = -0.3 + 0.1 * g(rng);
    phi(2, 3) = 0.3;
    phi(3, 3) = 0.95;
    for (int i = 0; i < 16; ++i) phi(i) += 0.02 * g(rng);
    pb.phi.push_back(phi);
    Eigen::Matrix4d b;
    for (int i = 0; i < 16; ++i) b(i) = g(rng);
    Eigen::Matrix4d q = 0.01 * b * b.transpose();
    q.row(3).setZero();  // a singular Q (random constant-like drift state)
    q.col(3).setZero();
    pb.q.push_back(q);
    const int m = (k % 3 == 1) ? 0 : 2;  // some epochs without measurements
    Eigen::MatrixXd h(m, 4);
    for (int i = 0; i < h.size(); ++i) h(i) = g(rng);
    Eigen::MatrixXd r = Eigen::MatrixXd::Identity(m, m) * 0.3;
    Eigen::VectorXd z(m);
    for (int i = 0; i < m; ++i) z(i) = g(rng);
    pb.h.push_back(h);
    pb.r.push_back(r);
    pb.z.push_back(z);
  }
  return pb;
}

/// Compare RTS with batch, each state scaled by its smoothed σ at the epoch
/// (the statistical scale); states with zero σ (frozen) are skipped.
template <int N>
void expect_equal_to_batch(const Problem<N>& pb, const Eigen::VectorXd& mean,
                           const Eigen::MatrixXd& cov_blocks, double tol) {
  Eigen::VectorXd bm;
  Eigen::MatrixXd bc;
  batch_solution(pb, bm, bc);
  double worst_m = 0.0;
  double worst_p = 0.0;
  for (int k = 0; k < pb.epochs(); ++k) {
    const Eigen::VectorXd sig = bc.diagonal().segment<N>(N * k).cwiseMax(0.0).cwiseSqrt();
    for (int i = 0; i < N; ++i) {
      if (sig(i) == 0.0) continue;
      worst_m = std::max(worst_m, std::abs(mean(N * k + i) - bm(N * k + i)) / sig(i));
      for (int j = 0; j < N; ++j) {
        if (sig(j) == 0.0) continue;
        worst_p = std::max(worst_p, std::abs(cov_blocks(i, N * k + j) - bc(N * k + i, N * k + j)) /
                                        (sig(i) * sig(j)));
      }
    }
  }
  EXPECT_LT(worst_m, tol);
  EXPECT_LT(worst_p, tol);
}

}  // namespace

TEST(RtsSmoother, ToyEqualsBatchLeastSquares) {
  const auto pb = make_toy(40, 7);
  Eigen::VectorXd mean;
  Eigen::MatrixXd cov;
  rts_solution(pb, false, {}, mean, cov);
  expect_equal_to_batch<4>(pb, mean, cov, 1e-9);
}

// The lag-one cross-covariance A_k P^s_{k+1} equals the batch solution's
// off-diagonal block Cov(x_k, x_{k+1}).
TEST(RtsSmoother, LagOneCrossCovarianceEqualsBatch) {
  const auto pb = make_toy(30, 13);
  Eigen::VectorXd mean, bm;
  Eigen::MatrixXd cov, lag, bc;
  lag.resize(4, 4 * pb.epochs());
  rts_solution(pb, true, {}, mean, cov, &lag);
  batch_solution(pb, bm, bc);
  double worst = 0.0;
  for (int k = 0; k + 1 < pb.epochs(); ++k) {
    const Eigen::Matrix4d batch = bc.block<4, 4>(4 * k, 4 * (k + 1));
    const Eigen::Vector4d sk = bc.diagonal().segment<4>(4 * k).cwiseSqrt();
    const Eigen::Vector4d sk1 = bc.diagonal().segment<4>(4 * (k + 1)).cwiseSqrt();
    const Eigen::Matrix4d diff = lag.block<4, 4>(0, 4 * k) - batch;
    worst = std::max(worst, (sk.asDiagonal().inverse() * diff * sk1.asDiagonal().inverse())
                                .cwiseAbs()
                                .maxCoeff());
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_EQ((lag.block<4, 4>(0, 4 * (pb.epochs() - 1)).norm()), 0.0);  // last epoch
}

TEST(RtsSmoother, ClosedLoopEqualsOpenLoop) {
  const auto pb = make_toy(40, 11);
  Eigen::VectorXd m_open, m_closed;
  Eigen::MatrixXd c_open, c_closed;
  rts_solution(pb, false, {}, m_open, c_open);
  rts_solution(pb, true, {}, m_closed, c_closed);
  EXPECT_LT((m_open - m_closed).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((c_open - c_closed).cwiseAbs().maxCoeff(), 1e-9);
  expect_equal_to_batch<4>(pb, m_closed, c_closed, 1e-9);
}

TEST(RtsSmoother, SpilledEqualsInMemory) {
  const auto pb = make_toy(57, 3);
  Eigen::VectorXd m_mem, m_tmp, m_dir;
  Eigen::MatrixXd c_mem, c_tmp, c_dir;
  rts_solution(pb, true, {}, m_mem, c_mem);
  using Rec = RtsSmoother<4, Nominal<4>>;
  SmootherStorage tiny;
  tiny.memory_budget_bytes = 5 * Rec::kRecordBytes;  // chunks of 5 epochs, 11 spilled
  rts_solution(pb, true, tiny, m_tmp, c_tmp);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("strapgrav-rts-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  tiny.spill_directory = dir.string();
  tiny.memory_budget_bytes = 1;  // one epoch per chunk
  rts_solution(pb, true, tiny, m_dir, c_dir);
  EXPECT_TRUE(std::filesystem::is_empty(dir)) << "the spill file is unlinked";
  std::filesystem::remove_all(dir);
  EXPECT_EQ((m_mem - m_tmp).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((c_mem - c_tmp).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((m_mem - m_dir).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((c_mem - c_dir).cwiseAbs().maxCoeff(), 0.0);
}

TEST(RtsSmoother, StoreSpillsAndDrainsInReverse) {
  SmootherStorage s;
  s.memory_budget_bytes = 3 * sizeof(int);
  ReverseRecordStore store(sizeof(int), s);
  for (int i = 0; i < 10; ++i) store.push(&i);
  EXPECT_EQ(store.size(), 10u);
  EXPECT_EQ(store.spilled_records(), 9u);
  EXPECT_EQ(store.chunk_records(), 3u);
  std::vector<int> seen;
  store.drain_reverse([&](const unsigned char* p) {
    int v;
    std::memcpy(&v, p, sizeof v);
    seen.push_back(v);
  });
  ASSERT_EQ(seen.size(), 10u);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(seen[static_cast<std::size_t>(i)], 9 - i);
  EXPECT_EQ(store.size(), 0u);
  EXPECT_LE(store.peak_buffer_bytes(), 3 * sizeof(int));
}

// The 24-state model's own Φ (time-varying, manoeuvring), Q and lever-arm
// H: the RTS of ErrorStateKalmanFilter equals the batch solution, with the
// GM3 gravity process, and with frozen states (random-constant gravity:
// zero rows of P, singular P⁻).
TEST(RtsSmoother, TwentyFourStateModelEqualsBatch) {
  for (auto kind : {GravityProcessKind::kGaussMarkov3, GravityProcessKind::kRandomConstant}) {
    ErrorModelConfig cfg;
    cfg.sensor = filter_sensor_noise(filter_imu_model("navigation-grade"));
    cfg.gravity.kind = kind;
    cfg.gravity.domain = CorrelationDomain::kTime;
    cfg.gravity.correlation_time_s = Eigen::Vector3d(30.0, 40.0, 20.0);
    cfg.sensor.accel_bias.correlation_time_s = 300.0;
    const int epochs = 16;
    const double dt = 1.0;
    Problem<kNumErrorStates> pb;
    InitialUncertainty ini;
    pb.p0 = initial_covariance(ini, cfg);
    std::mt19937 rng(5);
    std::normal_distribution<double> g(0.0, 1.0);
    const Eigen::Vector3d lever(0.5, -0.3, -1.5);
    for (int k = 0; k < epochs; ++k) {
      NavState nav;
      nav.lat_rad = 0.8;
      nav.h_m = 3000.0;
      nav.vel_ned_mps = Eigen::Vector3d(80.0 + 2.0 * k, 10.0 * std::sin(0.3 * k), 0.5);
      nav.q_nb = earth::euler_to_quaternion(0.2 * std::sin(0.4 * k), 0.05, 0.3 * k);
      const Eigen::Vector3d f_b(0.5 * std::cos(0.2 * k), 0.3, -9.8);
      const ErrorMatrix phi = transition_first_order(system_matrix(nav, f_b, cfg), dt);
      const auto lp = linearization_point(nav, f_b);
      pb.phi.push_back(phi);
      pb.q.push_back(discrete_process_noise(phi, process_noise_density(lp, cfg), dt));
      Eigen::MatrixXd h(6, kNumErrorStates);
      h.topRows<3>() = observation_position(nav, lever);
      h.bottomRows<3>() = observation_velocity(nav, Eigen::Vector3d(0.01, -0.02, 0.05), lever);
      Eigen::VectorXd sig(6);
      sig << 0.02, 0.02, 0.04, 0.01, 0.01, 0.02;
      Eigen::VectorXd z(6);
      for (int i = 0; i < 6; ++i) z(i) = sig(i) * 3.0 * g(rng);
      pb.h.push_back(h);
      pb.r.push_back(Eigen::MatrixXd(sig.cwiseAbs2().asDiagonal()));
      pb.z.push_back(z);
    }
    Eigen::VectorXd mean;
    Eigen::MatrixXd cov;
    rts_solution(pb, true, {}, mean, cov);
    expect_equal_to_batch<kNumErrorStates>(pb, mean, cov, 1e-9);
    // Φ stored on the model's structural pattern: the same numbers, exactly,
    // from records a third the size of Φ (spilled, so the file holds them too).
    Eigen::VectorXd mean_p;
    Eigen::MatrixXd cov_p;
    SmootherStorage tiny;
    tiny.memory_budget_bytes = 1;
    rts_solution(pb, true, tiny, mean_p, cov_p, nullptr, transition_pattern(cfg));
    EXPECT_EQ((mean - mean_p).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((cov - cov_p).cwiseAbs().maxCoeff(), 0.0);
  }
}

// A record holds Φ only on the declared pattern, and a Φ with a non-zero
// outside it is refused (a wrong pattern would silently drop a coupling).
TEST(RtsSmoother, StoresPhiOnItsPatternAndRefusesNonZerosOutside) {
  using Sm = RtsSmoother<3, int>;
  Sm::Pattern pattern = Sm::Pattern::Constant(false);
  pattern.diagonal().setConstant(true);
  pattern(0, 1) = true;
  Sm sm({}, pattern);
  EXPECT_EQ(Sm::kRecordBytes - sm.record_bytes(), 5 * sizeof(double));
  EXPECT_EQ(Sm().record_bytes(), Sm::kRecordBytes);
  Sm::Epoch e;
  e.time_s = 0.0;
  e.p_prior = Eigen::Matrix3d::Identity();
  e.p_post = Eigen::Matrix3d::Identity();
  e.phi(0, 1) = 0.25;
  sm.add(e);
  e.time_s = 1.0;
  e.phi(2, 0) = 1e-300;
  try {
    sm.add(e);
    ADD_FAILURE() << "a non-zero outside the pattern was accepted";
  } catch (const std::logic_error& err) {
    EXPECT_NE(std::string(err.what()).find("Φ(2, 0)"), std::string::npos) << err.what();
  }
  EXPECT_EQ(sm.size(), 1u);
}

TEST(RtsSmoother, RefusesEpochsOutOfOrderAndBadCovariance) {
  using Sm = RtsSmoother<2, int>;
  Sm sm;
  Sm::Epoch e;
  e.time_s = 1.0;
  e.p_prior = Eigen::Matrix2d::Identity();
  e.p_post = Eigen::Matrix2d::Identity();
  sm.add(e);
  e.time_s = 0.5;
  EXPECT_THROW(sm.add(e), std::invalid_argument);
  e.time_s = 2.0;
  e.p_prior << 1.0, 2.0, 2.0, 1.0;  // indefinite
  sm.add(e);
  EXPECT_THROW(sm.run([](const Sm::Result&) {}), std::runtime_error);
}
