#include "engine/math/lowpass.hpp"

#include <cmath>
#include <stdexcept>

namespace strapgrav {

double gaussian_sigma_for_length(double length_s) {
  return length_s * std::sqrt(std::log(2.0) / 2.0) / M_PI;
}

std::vector<double> gaussian_lowpass_at(const std::vector<double>& x, double dt_s, double length_s,
                                        const std::vector<std::size_t>& at) {
  if (!(dt_s > 0.0) || !(length_s > 0.0))
    throw std::invalid_argument("gaussian_lowpass: dt_s and length_s must be positive");
  const double sigma = gaussian_sigma_for_length(length_s) / dt_s;  // in samples
  const long half = static_cast<long>(std::ceil(4.0 * sigma));
  std::vector<double> w(static_cast<std::size_t>(half + 1));
  for (long k = 0; k <= half; ++k) {
    const double u = static_cast<double>(k) / sigma;
    w[static_cast<std::size_t>(k)] = std::exp(-0.5 * u * u);
  }
  const long n = static_cast<long>(x.size());
  std::vector<double> y(at.size(), std::nan(""));
  for (std::size_t o = 0; o < at.size(); ++o) {
    const long i = static_cast<long>(at[o]);
    if (i >= n) throw std::out_of_range("gaussian_lowpass_at: index beyond the series");
    if (std::isnan(x[static_cast<std::size_t>(i)])) continue;
    double s = 0.0, ws = 0.0;
    const long lo = std::max(0L, i - half), hi = std::min(n - 1, i + half);
    for (long j = lo; j <= hi; ++j) {
      const double v = x[static_cast<std::size_t>(j)];
      if (std::isnan(v)) continue;
      const double wj = w[static_cast<std::size_t>(std::labs(j - i))];
      s += wj * v;
      ws += wj;
    }
    y[o] = s / ws;
  }
  return y;
}

std::vector<double> gaussian_lowpass(const std::vector<double>& x, double dt_s, double length_s) {
  std::vector<std::size_t> all(x.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  return gaussian_lowpass_at(x, dt_s, length_s, all);
}

std::vector<double> gaussian_lowpass_times(const std::vector<double>& t, const std::vector<double>& x,
                                           double length_s, const std::vector<double>& t_out) {
  if (t.size() != x.size()) throw std::invalid_argument("gaussian_lowpass_times: sizes differ");
  if (!(length_s > 0.0)) throw std::invalid_argument("gaussian_lowpass_times: length_s must be positive");
  const double sigma = gaussian_sigma_for_length(length_s);
  const double reach = 4.0 * sigma;
  std::vector<double> y(t_out.size(), std::nan(""));
  std::size_t lo = 0;
  for (std::size_t o = 0; o < t_out.size(); ++o) {
    const double to = t_out[o];
    while (lo < t.size() && t[lo] < to - reach) ++lo;
    double s = 0.0, ws = 0.0, nearest = reach;
    for (std::size_t j = lo; j < t.size() && t[j] <= to + reach; ++j) {
      if (std::isnan(x[j])) continue;
      const double u = (t[j] - to) / sigma;
      const double wj = std::exp(-0.5 * u * u);
      s += wj * x[j];
      ws += wj;
      nearest = std::min(nearest, std::abs(t[j] - to));
    }
    if (ws > 0.0 && nearest <= sigma) y[o] = s / ws;
  }
  return y;
}

std::vector<double> gaussian_lowpass_sigma(const std::vector<double>& sigma, double dt_s,
                                           double length_s) {
  return gaussian_lowpass(sigma, dt_s, length_s);
}

}  // namespace strapgrav
