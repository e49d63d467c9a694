// The σ of the low-passed product from the smoothed cross-covariances
// (engine/lowpass_variance.hpp) against the brute-force double sum.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/core/time_interval.hpp"
#include "engine/math/lowpass.hpp"
#include "engine/estimation/lowpass_variance.hpp"

using namespace strapgrav;

namespace {

struct Sequence {
  std::vector<double> t;
  std::vector<ErrorMatrix> gain, p;
  std::vector<Eigen::Quaterniond> q;
};

/// Random gains (contracting, so that the cross-covariances decay) and SPD
/// smoothed covariances at 1-s epochs.
Sequence random_sequence(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Sequence s;
  for (int i = 0; i < n; ++i) {
    s.t.push_back(1000.0 + i);
    ErrorMatrix a = 0.97 * ErrorMatrix::Identity();
    for (int r = 0; r < kNumErrorStates; ++r)
      for (int c = 0; c < kNumErrorStates; ++c) a(r, c) += 0.01 * g(rng);
    if (i == n - 1) a.setZero();  // the last epoch has no successor
    ErrorMatrix l = ErrorMatrix::Zero();
    for (int r = 0; r < kNumErrorStates; ++r)
      for (int c = 0; c <= r; ++c) l(r, c) = g(rng);
    s.gain.push_back(a);
    s.p.push_back(l * l.transpose() + ErrorMatrix::Identity());
    s.q.push_back(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * g(rng), Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized())));
  }
  return s;
}

Eigen::Matrix<double, kNumErrorStates, 3> functional(const Eigen::Quaterniond& q, bool hold) {
  Eigen::Matrix<double, kNumErrorStates, 3> h = Eigen::Matrix<double, kNumErrorStates, 3>::Zero();
  for (int c = 0; c < 3; ++c) h(es::kDg + c, c) = 1.0;
  if (hold) h.block<3, 1>(es::kBa, 2) = -q.toRotationMatrix().row(2).transpose();
  return h;
}

/// Var(Σ w_i h_iᵀ x_i)/(Σ w_i)² with Cov(x_i, x_j) = A_i ⋯ A_{j−1} P_j (i ≤ j).
Eigen::Vector3d brute_force_sigma(const Sequence& s, double t_o, double length_s,
                                  const TimeInterval& cut, bool hold) {
  const double sig = gaussian_sigma_for_length(length_s);
  const auto n = s.t.size();
  std::vector<double> w(n);
  double wsum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double u = (s.t[i] - t_o) / sig;
    const bool excluded = s.t[i] >= cut.t0_s && s.t[i] <= cut.t1_s;
    w[i] = excluded || std::abs(s.t[i] - t_o) > 4.0 * sig ? 0.0 : std::exp(-0.5 * u * u);
    wsum += w[i];
  }
  Eigen::Vector3d var = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const auto hi = functional(s.q[i], hold);
    ErrorMatrix chain = ErrorMatrix::Identity();  // A_i ⋯ A_{j−1}
    for (std::size_t j = i; j < n; ++j) {
      const auto hj = functional(s.q[j], hold);
      const Eigen::Matrix3d c = hi.transpose() * chain * s.p[j] * hj;
      for (int k = 0; k < 3; ++k) var[k] += (j == i ? 1.0 : 2.0) * w[i] * w[j] * c(k, k);
      chain = chain * s.gain[j];
    }
  }
  return var.cwiseSqrt() / wsum;
}

}  // namespace

TEST(LowpassVariance, MatchesTheBruteForceDoubleSum) {
  const Sequence s = random_sequence(90, 7);
  const double length_s = 60.0;  // σ_t 11.2 s, reach 45 s: the anchors see the whole span
  const TimeInterval cut{1010.0, 1020.0};
  for (const bool hold : {false, true}) {
    LowpassVariance lv(s.t.front(), s.t.back(), length_s, 5.0, {cut}, hold);
    for (std::size_t i = s.t.size(); i-- > 0;) lv.add_backward(s.t[i], s.q[i], s.gain[i], s.p[i]);
    const auto anchors = lv.result();
    int compared = 0;
    for (const LowpassSigmaSample& a : anchors) {
      if (a.time_s < s.t.front() || a.time_s > s.t.back()) continue;
      const Eigen::Vector3d ref = brute_force_sigma(s, a.time_s, length_s, cut, hold);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(a.sigma_mps2[k], ref[k], 1e-9 * ref[k]) << a.time_s << " " << k;
      ++compared;
    }
    EXPECT_GE(compared, 15);
  }
}

TEST(LowpassVariance, UncorrelatedEpochsAverageDown) {
  // Zero gains: independent errors, so the σ of the weighted mean is
  // σ·√(Σw²)/Σw, well below the full-correlation value σ.
  Sequence s = random_sequence(200, 3);
  for (auto& a : s.gain) a.setZero();
  for (auto& p : s.p) p = ErrorMatrix::Identity();
  LowpassVariance lv(s.t.front(), s.t.back(), 120.0, 10.0, {}, false);
  for (std::size_t i = s.t.size(); i-- > 0;) lv.add_backward(s.t[i], s.q[i], s.gain[i], s.p[i]);
  const double sig = gaussian_sigma_for_length(120.0);
  const double expected = 1.0 / std::sqrt(2.0 * std::sqrt(M_PI) * sig);  // √(Σw²)/Σw for a 1-s Gaussian
  const Eigen::Vector3d mid = interpolate_sigma(lv.result(), 1100.0);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(mid[k], expected, 0.01 * expected);
}

TEST(LowpassVariance, RefusesEpochsOutOfOrder) {
  LowpassVariance lv(0.0, 100.0, 120.0, 10.0, {}, false);
  lv.add_backward(50.0, Eigen::Quaterniond::Identity(), ErrorMatrix::Zero(), ErrorMatrix::Identity());
  EXPECT_THROW(lv.add_backward(60.0, Eigen::Quaterniond::Identity(), ErrorMatrix::Zero(), ErrorMatrix::Identity()),
               std::invalid_argument);
  EXPECT_THROW(LowpassVariance(0.0, 1.0, 0.0, 10.0, {}, false), std::invalid_argument);
}
