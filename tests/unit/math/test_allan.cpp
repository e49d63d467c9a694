// Overlapping Allan deviation: exact values for deterministic inputs, the
// brute-force definition, and the slopes of white noise and random walk.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "engine/math/allan.hpp"

using namespace strapgrav;

namespace {

/// Brute-force overlapping AVAR from cluster averages (IEEE Std 952 eq. C.5):
/// σ²(τ) = 1/(2(N − 2m + 1)) Σ_k (ȳ_{k+m} − ȳ_k)², ȳ_k the mean of y_k..y_{k+m−1}.
double brute_adev(const std::vector<double>& y, std::size_t m) {
  const std::size_t n = y.size();
  double sum = 0.0;
  for (std::size_t k = 0; k + 2 * m <= n; ++k) {
    double a = 0.0;
    double b = 0.0;
    for (std::size_t i = 0; i < m; ++i) {
      a += y[k + i];
      b += y[k + m + i];
    }
    const double d = (b - a) / static_cast<double>(m);
    sum += d * d;
  }
  return std::sqrt(sum / (2.0 * static_cast<double>(n - 2 * m + 1)));
}

std::vector<double> white(std::size_t n, double sigma, unsigned seed) {
  std::mt19937_64 eng(seed);
  std::normal_distribution<double> nd(0.0, sigma);
  std::vector<double> y(n);
  for (auto& v : y) v = nd(eng);
  return y;
}

}  // namespace

TEST(Allan, MatchesBruteForceDefinition) {
  auto y = white(2000, 1.0, 7);
  for (std::size_t i = 0; i < y.size(); ++i) y[i] += 1e3 + 1e-3 * static_cast<double>(i % 17);
  for (std::size_t m : {1u, 2u, 7u, 50u, 333u, 999u}) {
    const AllanPoint p = allan_deviation_at(y, 0.1, m);
    EXPECT_NEAR(p.adev, brute_adev(y, m), 1e-10 * brute_adev(y, m)) << m;
    EXPECT_DOUBLE_EQ(p.tau_s, 0.1 * static_cast<double>(m));
    EXPECT_EQ(p.clusters, 2000 / m);
  }
}

TEST(Allan, ConstantRateHasZeroDeviation) {
  const std::vector<double> y(1000, 3.25);
  for (const auto& p : allan_deviation(y, 0.01)) EXPECT_LT(p.adev, 1e-12);
}

TEST(Allan, RateRampIsRTauOverRoot2) {
  // Rate ramp y = R·t: σ(τ) = R·τ/√2 exactly (IEEE Std 952 Table C.2).
  const double dt = 0.5;
  const double r = 2e-4;
  std::vector<double> y(4000);
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = r * dt * static_cast<double>(i);
  for (const auto& p : allan_deviation(y, dt, 5))
    EXPECT_NEAR(p.adev, r * p.tau_s / std::sqrt(2.0), 1e-9 * r * p.tau_s) << p.tau_s;
}

TEST(Allan, WhiteNoiseSlopeMinusHalf) {
  // White rate noise of σ per sample at dt: N = σ·√dt, σ(τ) = N/√τ.
  const double dt = 0.01;
  const double sigma = 0.5;
  const auto y = white(200000, sigma, 11);
  const auto curve = allan_deviation(y, dt, 5);
  ASSERT_GT(curve.size(), 20u);
  const double n = sigma * std::sqrt(dt);
  for (const auto& p : curve) {
    if (p.clusters < 100) continue;
    const double rel = 3.0 / std::sqrt(2.0 * static_cast<double>(p.clusters - 1));
    EXPECT_NEAR(p.adev / (n / std::sqrt(p.tau_s)), 1.0, rel) << p.tau_s;
  }
}

TEST(Allan, RandomWalkSlopePlusHalf) {
  // Rate random walk K: y_{k+1} = y_k + K√dt·n, σ(τ) = K·√(τ/3) for τ ≫ dt.
  const double dt = 1.0;
  const double k = 1e-3;
  std::mt19937_64 eng(5);
  std::normal_distribution<double> nd;
  std::vector<double> y(400000);
  double b = 0.0;
  for (auto& v : y) {
    v = b;
    b += k * std::sqrt(dt) * nd(eng);
  }
  for (std::size_t m : {10u, 100u, 1000u}) {
    const AllanPoint p = allan_deviation_at(y, dt, m);
    EXPECT_NEAR(p.adev / (k * std::sqrt(p.tau_s / 3.0)), 1.0, 0.12) << p.tau_s;
  }
}

TEST(Allan, TauGridIsLogarithmicAndUnique) {
  const std::vector<double> y = white(10000, 1.0, 3);
  const auto curve = allan_deviation(y, 0.1, 10);
  ASSERT_FALSE(curve.empty());
  EXPECT_DOUBLE_EQ(curve.front().tau_s, 0.1);
  for (std::size_t i = 1; i < curve.size(); ++i) EXPECT_GT(curve[i].tau_s, curve[i - 1].tau_s);
  EXPECT_LE(curve.back().tau_s, 0.1 * 4999.5);
  // 10 per decade over ~3.7 decades, fewer at the start where m repeats.
  EXPECT_GT(curve.size(), 30u);
  EXPECT_LT(curve.size(), 40u);
}

TEST(Allan, RejectsBadArguments) {
  const std::vector<double> y(100, 0.0);
  EXPECT_THROW((void)allan_deviation(y, 0.0), std::invalid_argument);
  EXPECT_THROW((void)allan_deviation(y, -1.0), std::invalid_argument);
  EXPECT_THROW((void)allan_deviation(y, 0.1, 0), std::invalid_argument);
  EXPECT_THROW((void)allan_deviation_at(y, 0.1, 0), std::invalid_argument);
  EXPECT_THROW((void)allan_deviation_at(y, 0.1, 51), std::invalid_argument);
  EXPECT_TRUE(allan_deviation(std::vector<double>{1.0, 2.0}, 0.1).empty());
}
