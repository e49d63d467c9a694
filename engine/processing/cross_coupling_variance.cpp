#include "engine/processing/cross_coupling_variance.hpp"

#include <algorithm>
#include <cmath>

#include "engine/earth/earth.hpp"
#include "engine/math/lowpass.hpp"
#include "engine/processing/interval_mean.hpp"

namespace strapgrav {

namespace {

/// Body-frame horizontal specific force (f_x, f_y) of each epoch, m/s²,
/// from the smoothed velocity (central differences) and attitude.
void body_horizontal_force(const std::vector<SmoothedEpoch>& e, std::vector<double>& fx, std::vector<double>& fy) {
  const std::size_t n = e.size();
  fx.assign(n, 0.0);
  fy.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 < n ? i + 1 : n - 1;
    const double dt_s = e[b].nav.time_s - e[a].nav.time_s;
    const Eigen::Vector3d acc = dt_s > 0.0 ? Eigen::Vector3d((e[b].nav.vel_ned_mps - e[a].nav.vel_ned_mps) / dt_s)
                                           : Eigen::Vector3d::Zero();
    const Eigen::Vector3d f_n = acc - earth::normal_gravity_ned(e[i].nav.lat_rad, e[i].nav.h_m);
    const Eigen::Vector3d f_b = e[i].nav.q_nb.conjugate() * f_n;
    fx[i] = f_b.x();
    fy[i] = f_b.y();
  }
}

/// Mean of x over the epochs within an interval (NaN: none).
double mean_over(const std::vector<SmoothedEpoch>& e, const std::vector<double>& x, const TimeInterval& iv) {
  return interval_mean(e, iv, [&x](std::size_t i) { return x[i]; });
}

}  // namespace

std::vector<double> cross_coupling_sigma_mps2(const std::vector<SmoothedEpoch>& epochs,
                                              const std::vector<double>& times_s,
                                              const std::vector<TimeInterval>& statics,
                                              const FilterImuModel& imu, double filter_length_s, bool bridge) {
  std::vector<double> out(times_s.size(), 0.0);
  const double sigma_rad = cross_coupling_sigma_rad(imu);
  if (!(sigma_rad > 0.0) || epochs.size() < 3 || times_s.empty()) return out;
  std::vector<double> fx, fy;
  body_horizontal_force(epochs, fx, fy);
  // The references: the pre-flight park (the held bias absorbed its
  // coupling) and, for the drift correction, the post-flight park.
  const TimeInterval first = statics.empty() ? TimeInterval{epochs.front().nav.time_s, epochs.front().nav.time_s}
                                             : statics.front();
  const double fx0 = statics.empty() ? fx.front() : mean_over(epochs, fx, first);
  const double fy0 = statics.empty() ? fy.front() : mean_over(epochs, fy, first);
  if (!std::isfinite(fx0) || !std::isfinite(fy0)) return out;
  std::vector<double> t_in(epochs.size());
  for (std::size_t i = 0; i < epochs.size(); ++i) {
    t_in[i] = epochs[i].nav.time_s;
    fx[i] -= fx0;
    fy[i] -= fy0;
  }
  std::vector<double> t_sorted = times_s;
  std::sort(t_sorted.begin(), t_sorted.end());
  const std::vector<double> lx = gaussian_lowpass_times(t_in, fx, filter_length_s, t_sorted);
  const std::vector<double> ly = gaussian_lowpass_times(t_in, fy, filter_length_s, t_sorted);
  const double t0 = statics.empty() ? t_in.front() : statics.front().mid_s();
  const double t1 = statics.size() < 2 ? t0 : statics.back().mid_s();
  double dx1 = 0.0, dy1 = 0.0;
  bridge = bridge && t1 > t0;
  if (bridge) {
    dx1 = mean_over(epochs, fx, statics.back());
    dy1 = mean_over(epochs, fy, statics.back());
    if (!std::isfinite(dx1) || !std::isfinite(dy1)) bridge = false;
  }
  for (std::size_t o = 0; o < times_s.size(); ++o) {
    const std::size_t k =
        static_cast<std::size_t>(std::lower_bound(t_sorted.begin(), t_sorted.end(), times_s[o]) - t_sorted.begin());
    double dx = std::isfinite(lx[k]) ? lx[k] : 0.0, dy = std::isfinite(ly[k]) ? ly[k] : 0.0;
    if (bridge) {
      const double u = (std::clamp(times_s[o], t0, t1) - t0) / (t1 - t0);
      dx -= u * dx1;
      dy -= u * dy1;
    }
    out[o] = sigma_rad * std::hypot(dx, dy);
  }
  return out;
}

double table_cross_coupling_sigma_rad(const LookupTable& t) {
  if (t.layers.empty() || t.accel.empty()) return kNaN;
  double step_rad = kNaN;
  bool roll = false, pitch = false;
  for (const GridAxis& a : t.accel.front().axes()) {
    if (a.name != 'R' && a.name != 'P') continue;
    (a.name == 'R' ? roll : pitch) = a.count > 1;
    step_rad = std::isfinite(step_rad) ? std::min(step_rad, a.step) : a.step;
  }
  if (!roll || !pitch || !std::isfinite(t.options.gravity_mps2)) return kNaN;
  double white = 0.0;
  for (double w : t.layers.white_sigma_mps2) white = std::max(white, w);
  return 2.0 * white / (t.options.gravity_mps2 * std::sin(step_rad));
}

double calibration_cross_coupling_sigma_rad(const CalibrationDocument& doc) {
  auto pick = [](const std::vector<std::string>& names, auto&& sigma_of) {
    double s = kNaN;
    for (std::size_t j = 0; j < names.size(); ++j)
      if (names[j] == "nonorth_zx" || names[j] == "nonorth_zy") {
        const double v = sigma_of(j);
        if (std::isfinite(v)) s = std::isfinite(s) ? std::max(s, v) : v;
      }
    return s;
  };
  if (doc.bsc) {
    const Eigen::VectorXd sd = doc.bsc->sigmas();
    return pick(doc.bsc->parameter_names,
                [&](std::size_t j) { return j < static_cast<std::size_t>(sd.size()) ? sd[static_cast<Eigen::Index>(j)] : kNaN; });
  }
  if (doc.thermal && !doc.thermal->is_zbias()) {
    const auto& cs = doc.thermal->coeff_sigmas;
    return pick(doc.thermal->parameter_names,
                [&](std::size_t j) { return j < cs.size() && !cs[j].empty() ? cs[j][0] : kNaN; });
  }
  if (doc.lut) return table_cross_coupling_sigma_rad(*doc.lut);
  return kNaN;
}

}  // namespace strapgrav
