// Static-interval detection (see static_detection.hpp).
#include "engine/calibration/static_detection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "engine/formats/json_reader.hpp"

namespace strapgrav {

namespace {
/// Fewest samples per block (a variance needs a few).
constexpr long kMinBlockSamples = 5;
/// Number of axes summed in the block variances.
constexpr double kAxes = 3.0;
/// Tolerance of time comparisons (GPS seconds ~1e9 carry ~1e-7 s of round-off).
constexpr double kTimeTolerance_s = 1e-6;
}  // namespace

Eigen::Vector3d StaticAverage::f_sigma_mps2() const {
  return samples > 0 ? Eigen::Vector3d(f_std_mps2 / std::sqrt(static_cast<double>(samples)))
                     : Eigen::Vector3d::Constant(kNaN);
}

Eigen::Vector3d StaticAverage::omega_sigma_radps() const {
  return samples > 0 ? Eigen::Vector3d(omega_std_radps / std::sqrt(static_cast<double>(samples)))
                     : Eigen::Vector3d::Constant(kNaN);
}

StaticIntervalDetector::StaticIntervalDetector(StaticDetectionOptions o) : o_(o) {
  if (!(o_.block_s > 0.0)) throw InputError("static detection: block_s must be > 0");
  if (!(o_.min_duration_s >= 0.0)) throw InputError("static detection: min_duration_s must be >= 0");
  if (o_.guard_blocks < 0) throw InputError("static detection: guard_blocks must be >= 0");
  if (!(o_.threshold_factor > 1.0)) throw InputError("static detection: threshold_factor must be > 1");
  if (!(o_.floor_quantile > 0.0 && o_.floor_quantile < 1.0))
    throw InputError("static detection: floor_quantile must be within (0, 1)");
  if (!(o_.max_gap_factor > 1.0)) throw InputError("static detection: max_gap_factor must be > 1");
}

void StaticIntervalDetector::add(const ImuSample& s) {
  if (finished_) throw std::logic_error("StaticIntervalDetector::add after finish");
  ++count_;
  if (!std::isfinite(last_t_)) {  // the first sample only fixes the time origin
    last_t_ = s.time_s;
    return;
  }
  const double dt = s.time_s - last_t_;
  if (!(dt > 0.0)) throw InputError("static detection: time not increasing at t = " + std::to_string(s.time_s));
  last_t_ = s.time_s;
  if (!std::isfinite(dt_nom_)) {
    dt_nom_ = dt;
    block_n_ = std::max(kMinBlockSamples, std::lround(o_.block_s / dt_nom_));
    buf_.reserve(static_cast<std::size_t>(block_n_));
  }
  if (dt > o_.max_gap_factor * dt_nom_) {  // a gap: this increment spans it, drop it
    close_block();
    gap_pending_ = true;
    return;
  }
  if (std::isfinite(s.temp_c)) has_temp_ = true;
  buf_.push_back({s.time_s, dt, s.temp_c, s.dv_mps, s.dtheta_rad});
  if (static_cast<long>(buf_.size()) >= block_n_) close_block();
}

void StaticIntervalDetector::close_block() {
  if (buf_.size() < 2) {
    if (!buf_.empty()) gap_pending_ = true;  // a lone sample cannot be tested: break the run
    buf_.clear();
    return;
  }
  Block b;
  b.t0 = buf_.front().t - buf_.front().dt;
  b.t1 = buf_.back().t;
  b.n = static_cast<long>(buf_.size());
  b.gap_before = gap_pending_ || (!blocks_.empty() && std::abs(b.t0 - blocks_.back().t1) > 0.5 * dt_nom_);
  gap_pending_ = false;
  Eigen::Vector3d mean_f = Eigen::Vector3d::Zero(), mean_w = Eigen::Vector3d::Zero();
  b.temp_min = std::numeric_limits<double>::infinity();
  b.temp_max = -std::numeric_limits<double>::infinity();
  for (const Pending& p : buf_) {
    b.sum_dv += p.dv;
    b.sum_dth += p.dth;
    b.sum_dt += p.dt;
    mean_f += p.dv / p.dt;
    mean_w += p.dth / p.dt;
    if (std::isfinite(p.temp)) {
      b.temp_sum += p.temp;
      b.temp_min = std::min(b.temp_min, p.temp);
      b.temp_max = std::max(b.temp_max, p.temp);
      ++b.temp_n;
    }
  }
  const double n = static_cast<double>(b.n);
  mean_f /= n;
  mean_w /= n;
  for (const Pending& p : buf_) {
    b.m2_f += (p.dv / p.dt - mean_f).cwiseAbs2();
    b.m2_w += (p.dth / p.dt - mean_w).cwiseAbs2();
  }
  b.var_f = b.m2_f.sum() / (n - 1.0);
  b.var_w = b.m2_w.sum() / (n - 1.0);
  blocks_.push_back(b);
  buf_.clear();
}

void StaticIntervalDetector::finish() {
  if (finished_) return;
  close_block();
  finished_ = true;
  if (blocks_.empty()) return;
  auto quantile = [&](auto member) {
    std::vector<double> v;
    v.reserve(blocks_.size());
    for (const Block& b : blocks_) v.push_back(b.*member);
    const auto k = static_cast<std::size_t>(o_.floor_quantile * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
    return v[k];
  };
  if (std::isfinite(o_.accel_std_threshold_mps2))
    thr_f_ = kAxes * o_.accel_std_threshold_mps2 * o_.accel_std_threshold_mps2;
  else
    thr_f_ = std::max(o_.threshold_factor * quantile(&Block::var_f),
                      kAxes * o_.min_accel_std_mps2 * o_.min_accel_std_mps2);
  if (std::isfinite(o_.gyro_std_threshold_radps))
    thr_w_ = kAxes * o_.gyro_std_threshold_radps * o_.gyro_std_threshold_radps;
  else
    thr_w_ = std::max(o_.threshold_factor * quantile(&Block::var_w),
                      kAxes * o_.min_gyro_std_radps * o_.min_gyro_std_radps);
  for (Block& b : blocks_) b.is_static = b.var_f <= thr_f_ && b.var_w <= thr_w_;
}

StaticAverage StaticIntervalDetector::combine(std::size_t i0, std::size_t i1) const {
  StaticAverage s;
  s.t_start_s = blocks_[i0].t0;
  s.t_end_s = blocks_[i1 - 1].t1;
  Eigen::Vector3d dv = Eigen::Vector3d::Zero(), dth = Eigen::Vector3d::Zero();
  Eigen::Vector3d m2f = Eigen::Vector3d::Zero(), m2w = Eigen::Vector3d::Zero();
  double dt = 0.0, dof = 0.0, tsum = 0.0;
  long tn = 0;
  double tmin = std::numeric_limits<double>::infinity(), tmax = -tmin;
  for (std::size_t i = i0; i < i1; ++i) {
    const Block& b = blocks_[i];
    dv += b.sum_dv;
    dth += b.sum_dth;
    dt += b.sum_dt;
    m2f += b.m2_f;
    m2w += b.m2_w;
    dof += static_cast<double>(b.n - 1);
    s.samples += b.n;
    tsum += b.temp_sum;
    tn += b.temp_n;
    if (b.temp_n > 0) {
      tmin = std::min(tmin, b.temp_min);
      tmax = std::max(tmax, b.temp_max);
    }
  }
  s.f_mps2 = dv / dt;
  s.omega_radps = dth / dt;
  s.f_std_mps2 = (m2f / dof).cwiseSqrt();
  s.omega_std_radps = (m2w / dof).cwiseSqrt();
  if (tn > 0) {
    s.temp_mean_c = tsum / static_cast<double>(tn);
    s.temp_min_c = tmin;
    s.temp_max_c = tmax;
  }
  return s;
}

std::vector<StaticAverage> StaticIntervalDetector::intervals(double max_chunk_s) const {
  if (!finished_) throw std::logic_error("StaticIntervalDetector::intervals before finish");
  std::vector<StaticAverage> out;
  const auto guard = static_cast<std::size_t>(o_.guard_blocks);
  std::size_t i = 0;
  while (i < blocks_.size()) {
    if (!blocks_[i].is_static) {
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    while (j < blocks_.size() && blocks_[j].is_static && !blocks_[j].gap_before) ++j;
    // Static run [i, j): drop the guard at both ends, keep it if long enough.
    if (j - i > 2 * guard) {
      const std::size_t a = i + guard, b = j - guard;
      if (blocks_[b - 1].t1 - blocks_[a].t0 >= o_.min_duration_s) {
        std::size_t c0 = a;
        while (c0 < b) {
          std::size_t c1 = c0 + 1;
          while (c1 < b && blocks_[c1].t1 - blocks_[c0].t0 <= max_chunk_s) ++c1;
          // Do not leave a short tail: merge it into this chunk.
          if (c1 < b && blocks_[b - 1].t1 - blocks_[c1].t0 < 0.5 * max_chunk_s) c1 = b;
          out.push_back(combine(c0, c1));
          c0 = c1;
        }
      }
    }
    i = j;
  }
  return out;
}

StaticAverage StaticIntervalDetector::average_window(double t0, double t1) const {
  if (!finished_) throw std::logic_error("StaticIntervalDetector::average_window before finish");
  const auto first = std::lower_bound(blocks_.begin(), blocks_.end(), t0,
                                      [](const Block& b, double t) { return b.t0 < t - kTimeTolerance_s; });
  std::size_t i0 = static_cast<std::size_t>(first - blocks_.begin());
  std::size_t i1 = i0;
  while (i1 < blocks_.size() && blocks_[i1].t1 <= t1 + kTimeTolerance_s && (i1 == i0 || !blocks_[i1].gap_before)) ++i1;
  if (i1 == i0) return {};
  return combine(i0, i1);
}

std::vector<StaticAverage> detect_static_intervals(const std::vector<ImuSample>& imu,
                                                    const StaticDetectionOptions& o) {
  StaticIntervalDetector d(o);
  for (const ImuSample& s : imu) d.add(s);
  d.finish();
  return d.intervals();
}

std::vector<int> group_poses(const std::vector<StaticAverage>& intervals, double max_angle_rad) {
  std::vector<int> id(intervals.size(), -1);
  std::vector<Eigen::Vector3d> reps;
  const double cos_max = std::cos(max_angle_rad);
  for (std::size_t i = 0; i < intervals.size(); ++i) {
    const Eigen::Vector3d u = intervals[i].f_mps2.normalized();
    for (std::size_t p = 0; p < reps.size(); ++p)
      if (u.dot(reps[p]) >= cos_max) {
        id[i] = static_cast<int>(p);
        break;
      }
    if (id[i] < 0) {
      id[i] = static_cast<int>(reps.size());
      reps.push_back(u);
    }
  }
  return id;
}

}  // namespace strapgrav
