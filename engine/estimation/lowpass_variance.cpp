#include "engine/estimation/lowpass_variance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "engine/math/lowpass.hpp"

namespace strapgrav {

namespace {
/// The kernel reach of gaussian_lowpass_times, in σ_t.
constexpr double kReachSigmas = 4.0;
}  // namespace

LowpassVariance::LowpassVariance(double t_first_s, double t_last_s, double length_s,
                                 double anchor_interval_s, std::vector<TimeInterval> excluded,
                                 bool hold_vertical_bias)
    : sigma_t_s_(0.0), reach_s_(0.0), excluded_(std::move(excluded)), hold_(hold_vertical_bias),
      last_time_s_(std::numeric_limits<double>::infinity()) {
  if (!(length_s > 0.0)) throw std::invalid_argument("LowpassVariance: length_s must be positive");
  if (!(anchor_interval_s > 0.0))
    throw std::invalid_argument("LowpassVariance: anchor_interval_s must be positive");
  sigma_t_s_ = gaussian_sigma_for_length(length_s);
  reach_s_ = kReachSigmas * sigma_t_s_;
  for (double t = std::floor(t_first_s / anchor_interval_s) * anchor_interval_s; t <= t_last_s + anchor_interval_s;
       t += anchor_interval_s) {
    Anchor a;
    a.time_s = t;
    a.nearest_s = std::numeric_limits<double>::infinity();
    anchors_.push_back(a);
  }
  hi_ = anchors_.size();
}

bool LowpassVariance::excluded(double t) const {
  for (const TimeInterval& iv : excluded_)
    if (iv.contains(t)) return true;
  return false;
}

void LowpassVariance::add_backward(double time_s, const Eigen::Quaterniond& q_nb, const ErrorMatrix& gain,
                                   const ErrorMatrix& p_smoothed) {
  if (!(time_s < last_time_s_))
    throw std::invalid_argument("LowpassVariance::add_backward: epochs must come in decreasing time");
  last_time_s_ = time_s;
  // The reported functional h (columns N, E, D).
  Eigen::Matrix<double, kNumErrorStates, 3> h = Eigen::Matrix<double, kNumErrorStates, 3>::Zero();
  for (int c = 0; c < 3; ++c) h(es::kDg + c, c) = 1.0;
  if (hold_) h.block<3, 1>(es::kBa, 2) = -q_nb.toRotationMatrix().row(2).transpose();
  const Eigen::Matrix<double, kNumErrorStates, 3> ph = p_smoothed * h;
  const Eigen::Matrix3d hph = h.transpose() * ph;
  const bool cut = excluded(time_s);

  // Anchors later than time + reach are complete; those earlier than
  // time − reach have not started.
  while (hi_ > 0 && anchors_[hi_ - 1].time_s - reach_s_ > time_s) --hi_;
  for (std::size_t k = hi_; k-- > 0;) {
    Anchor& a = anchors_[k];
    if (a.time_s + reach_s_ < time_s) break;  // this and every earlier anchor: not yet within reach
    const double u = (time_s - a.time_s) / sigma_t_s_;
    const double w = cut ? 0.0 : std::exp(-0.5 * u * u);
    Eigen::Matrix<double, kNumErrorStates, 3> acc = Eigen::Matrix<double, kNumErrorStates, 3>::Zero();
    if (a.started) acc.noalias() = gain.lazyProduct(a.v);  // U_i = A_i (w_{i+1} P_{i+1} h_{i+1} + U_{i+1})
    const Eigen::Matrix3d cross = h.transpose() * acc;
    for (int c = 0; c < 3; ++c) a.var[c] += w * w * hph(c, c) + 2.0 * w * cross(c, c);
    a.v = w * ph + acc;
    a.started = true;
    if (w > 0.0) {
      a.weight_sum += w;
      a.nearest_s = std::min(a.nearest_s, std::abs(time_s - a.time_s));
    }
  }
}

std::vector<LowpassSigmaSample> LowpassVariance::result() const {
  std::vector<LowpassSigmaSample> out;
  out.reserve(anchors_.size());
  for (const Anchor& a : anchors_) {
    LowpassSigmaSample s;
    s.time_s = a.time_s;
    const bool ok = a.weight_sum > 0.0 && a.nearest_s <= sigma_t_s_;
    for (int c = 0; c < 3; ++c)
      s.sigma_mps2[c] = ok ? std::sqrt(std::max(a.var[c], 0.0)) / a.weight_sum : std::nan("");
    out.push_back(s);
  }
  return out;
}

Eigen::Vector3d interpolate_sigma(const std::vector<LowpassSigmaSample>& anchors, double t) {
  const Eigen::Vector3d nan = Eigen::Vector3d::Constant(std::nan(""));
  if (anchors.empty() || t < anchors.front().time_s || t > anchors.back().time_s) return nan;
  auto it = std::upper_bound(anchors.begin(), anchors.end(), t,
                             [](double x, const LowpassSigmaSample& s) { return x < s.time_s; });
  if (it == anchors.end()) return anchors.back().sigma_mps2;
  const LowpassSigmaSample& b = *it;
  const LowpassSigmaSample& a = *(it - 1);
  const double f = (t - a.time_s) / (b.time_s - a.time_s);
  return a.sigma_mps2 + f * (b.sigma_mps2 - a.sigma_mps2);
}

}  // namespace strapgrav
