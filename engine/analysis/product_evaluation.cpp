#include "engine/analysis/product_evaluation.hpp"

#include <algorithm>
#include <cmath>

#include "engine/math/lowpass.hpp"

namespace strapgrav {

ProductAccuracy evaluate_product(const std::vector<ProductRow>& rows, const std::vector<TruthRecord>& truth,
                                 double length_s, const std::vector<TimeInterval>& statics) {
  ProductAccuracy a;
  std::vector<double> t_out;
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (!rows[i].line.empty()) {
      t_out.push_back(rows[i].time_s);
      idx.push_back(i);
    }
  if (t_out.empty() || truth.empty()) return a;
  std::vector<double> t(truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) t[i] = truth[i].nav.time_s;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> x(truth.size());
    for (std::size_t i = 0; i < truth.size(); ++i) {
      bool parked = false;
      for (const auto& s : statics) parked = parked || s.contains(t[i]);
      x[i] = parked ? std::nan("") : truth[i].dg_ned_mgal[k];
    }
    std::vector<double> ref;
    if (length_s > 0.0) {
      ref = gaussian_lowpass_times(t, x, length_s, t_out);
    } else {
      for (double to : t_out) {
        const auto it = std::lower_bound(t.begin(), t.end(), to);
        const std::size_t j = std::min<std::size_t>(static_cast<std::size_t>(it - t.begin()), t.size() - 1);
        const std::size_t j0 = j > 0 ? j - 1 : 0;
        const double u = t[j] > t[j0] ? (to - t[j0]) / (t[j] - t[j0]) : 0.0;
        ref.push_back(x[j0] + u * (x[j] - x[j0]));
      }
    }
    double se = 0, me = 0, mx = 0, ss = 0, st = 0;
    std::size_t n = 0;
    for (std::size_t o = 0; o < idx.size(); ++o) {
      const ProductRow& r = rows[idx[o]];
      if (!std::isfinite(ref[o]) || !std::isfinite(r.dg_mgal[k])) continue;
      const double e = r.dg_mgal[k] - ref[o];
      se += e * e;
      me += e;
      mx = std::max(mx, std::abs(e));
      ss += r.sdg_mgal[k] * r.sdg_mgal[k];
      st += ref[o] * ref[o];
      ++n;
    }
    if (n == 0) continue;
    const double dn = static_cast<double>(n);
    a.samples = n;
    a.rms_error_mgal[k] = std::sqrt(se / dn);
    a.mean_error_mgal[k] = me / dn;
    a.max_error_mgal[k] = mx;
    a.rms_sigma_mgal[k] = std::sqrt(ss / dn);
    a.rms_truth_mgal[k] = std::sqrt(st / dn);
  }
  return a;
}

std::vector<TimeInterval> truth_static_periods(const std::vector<TruthRecord>& truth) {
  constexpr double kStillSpeed_mps = 1e-3;
  constexpr double kMinDuration_s = 30.0;
  std::vector<TimeInterval> statics;
  for (std::size_t i = 0; i < truth.size();) {
    std::size_t j = i;
    while (j + 1 < truth.size() && truth[j + 1].nav.vel_ned_mps.norm() < kStillSpeed_mps) ++j;
    if (truth[j].nav.time_s - truth[i].nav.time_s > kMinDuration_s)
      statics.push_back({truth[i].nav.time_s, truth[j].nav.time_s});
    i = j + 1;
  }
  return statics;
}

}  // namespace strapgrav
