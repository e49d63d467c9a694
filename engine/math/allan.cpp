#include "engine/math/allan.hpp"

#include <cmath>
#include <stdexcept>

namespace strapgrav {

namespace {

/// Cumulative sum θ_k = dt·Σ_{i<k}(y_i − ȳ), k = 0..N (N + 1 values).
std::vector<double> cumulative_angle(const std::vector<double>& rate, double dt_s) {
  long double mean = 0.0L;
  for (double y : rate) mean += static_cast<long double>(y);
  mean /= static_cast<long double>(rate.size());
  std::vector<double> theta(rate.size() + 1);
  long double acc = 0.0L;
  theta[0] = 0.0;
  for (std::size_t i = 0; i < rate.size(); ++i) {
    acc += (static_cast<long double>(rate[i]) - mean) * static_cast<long double>(dt_s);
    theta[i + 1] = static_cast<double>(acc);
  }
  return theta;
}

/// IEEE Std 952 eq. C.7 from the cumulative sum.
AllanPoint adev_from_theta(const std::vector<double>& theta, double dt_s, std::size_t m) {
  const std::size_t n = theta.size() - 1;
  const std::size_t terms = n - 2 * m + 1;
  long double sum = 0.0L;
  for (std::size_t k = 0; k < terms; ++k) {
    const long double d = static_cast<long double>(theta[k + 2 * m]) -
                          2.0L * static_cast<long double>(theta[k + m]) +
                          static_cast<long double>(theta[k]);
    sum += d * d;
  }
  const double tau_s = static_cast<double>(m) * dt_s;
  const double avar =
      static_cast<double>(sum / (2.0L * static_cast<long double>(terms))) / (tau_s * tau_s);
  return {tau_s, std::sqrt(avar), n / m};
}

void check_dt(double dt_s) {
  if (!(std::isfinite(dt_s) && dt_s > 0.0))
    throw std::invalid_argument("allan_deviation: dt_s must be a positive finite number");
}

}  // namespace

std::vector<AllanPoint> allan_deviation(const std::vector<double>& rate, double dt_s,
                                        int points_per_decade) {
  check_dt(dt_s);
  if (points_per_decade < 1)
    throw std::invalid_argument("allan_deviation: points_per_decade must be >= 1");
  std::vector<AllanPoint> out;
  if (rate.size() < 3) return out;
  const std::vector<double> theta = cumulative_angle(rate, dt_s);
  const std::size_t m_max = (rate.size() - 1) / 2;
  const double step = 1.0 / static_cast<double>(points_per_decade);
  std::size_t last_m = 0;
  for (int i = 0;; ++i) {
    const double mf = std::pow(10.0, static_cast<double>(i) * step);
    const auto m = static_cast<std::size_t>(std::llround(mf));
    if (m > m_max) break;
    if (m == last_m) continue;
    last_m = m;
    out.push_back(adev_from_theta(theta, dt_s, m));
  }
  return out;
}

AllanPoint allan_deviation_at(const std::vector<double>& rate, double dt_s, std::size_t m) {
  check_dt(dt_s);
  if (m < 1 || 2 * m > rate.size())
    throw std::invalid_argument("allan_deviation_at: need 1 <= m and 2m <= N");
  return adev_from_theta(cumulative_angle(rate, dt_s), dt_s, m);
}

}  // namespace strapgrav
