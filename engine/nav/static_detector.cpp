#include "engine/nav/static_detector.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/core/units.hpp"

namespace strapgrav {

namespace {

using Eigen::Vector3d;

std::string at(double t) { return " at t = " + std::to_string(t) + " s"; }

}  // namespace

StaticDetector::StaticDetector(const StaticDetectionConfig& config) : config_(config) {
  auto pos = [](double x) { return std::isfinite(x) && x > 0.0; };
  if (!pos(config.window_s) || !pos(config.max_accel_std_mps2) || !pos(config.max_gyro_std_radps) ||
      !pos(config.max_gravity_deviation_mps2) || !pos(config.max_mean_rate_radps) ||
      !(config.min_duration_s >= 0.0) || !pos(config.max_gap_s) ||
      !pos(config.max_gnss_speed_mps) || !pos(config.max_gnss_gap_s))
    throw std::invalid_argument("StaticDetectionConfig: every threshold must be finite and > 0");
}

void StaticDetector::add(const ImuSample& s) {
  if (!std::isfinite(s.time_s) || !s.dv_mps.allFinite() || !s.dtheta_rad.allFinite())
    throw std::invalid_argument("static detection: non-finite IMU sample" + at(s.time_s));
  if (std::isnan(last_time_)) {  // the first sample only starts the clock
    last_time_ = window_start_ = s.time_s;
    return;
  }
  const double dt = s.time_s - last_time_;
  if (!(dt > 0.0))
    throw std::invalid_argument("static detection: IMU time not increasing" + at(s.time_s));
  if (dt > config_.max_gap_s) {  // a gap ends the window and the period
    close_window();
    close_period();
    last_time_ = window_start_ = s.time_s;
    return;
  }
  const Vector3d f = s.dv_mps / dt;
  const Vector3d w = s.dtheta_rad / dt;
  if (n_ == 0) {
    shift_f_ = f;
    shift_w_ = w;
  }
  const Vector3d df = f - shift_f_;
  const Vector3d dw = w - shift_w_;
  sum_f_ += df;
  sum_f2_ += df.cwiseAbs2();
  sum_w_ += dw;
  sum_w2_ += dw.cwiseAbs2();
  sum_dv_ += s.dv_mps;
  sum_dth_ += s.dtheta_rad;
  sum_dt_ += dt;
  ++n_;
  last_time_ = s.time_s;
  if (s.time_s - window_start_ >= config_.window_s) {
    close_window();
    window_start_ = s.time_s;
  }
}

void StaticDetector::close_window() {
  const int n = n_;
  bool is_static = false;
  if (n >= 2) {
    const double nn = static_cast<double>(n);
    const Vector3d var_f = (sum_f2_ - sum_f_.cwiseAbs2() / nn) / (nn - 1.0);
    const Vector3d var_w = (sum_w2_ - sum_w_.cwiseAbs2() / nn) / (nn - 1.0);
    const Vector3d f_mean = sum_dv_ / sum_dt_;
    const Vector3d w_mean = sum_dth_ / sum_dt_;
    is_static = var_f.cwiseMax(0.0).cwiseSqrt().maxCoeff() <= config_.max_accel_std_mps2 &&
                var_w.cwiseMax(0.0).cwiseSqrt().maxCoeff() <= config_.max_gyro_std_radps &&
                std::abs(f_mean.norm() - kG0_mps2) <= config_.max_gravity_deviation_mps2 &&
                w_mean.norm() <= config_.max_mean_rate_radps;
  }
  if (n >= 2) {
    if (is_static) {
      if (!in_period_) {
        in_period_ = true;
        period_start_ = window_start_;
      }
      period_end_ = last_time_;
    } else {
      close_period();
    }
  }
  n_ = 0;
  sum_f_.setZero();
  sum_f2_.setZero();
  sum_w_.setZero();
  sum_w2_.setZero();
  sum_dv_.setZero();
  sum_dth_.setZero();
  sum_dt_ = 0.0;
}

void StaticDetector::close_period() {
  if (in_period_ && period_end_ - period_start_ >= config_.min_duration_s)
    periods_.push_back({period_start_, period_end_});
  in_period_ = false;
}

std::vector<TimeInterval> StaticDetector::finish() {
  if (n_ > 0 && sum_dt_ >= 0.5 * config_.window_s) close_window();
  close_period();
  std::vector<TimeInterval> out;
  out.swap(periods_);
  return out;
}

std::vector<TimeInterval> find_static_periods(std::span<const ImuSample> imu,
                                              const StaticDetectionConfig& config) {
  StaticDetector d(config);
  for (const ImuSample& s : imu) d.add(s);
  return d.finish();
}

std::vector<TimeInterval> find_static_periods(std::span<const ImuSample> imu,
                                              std::span<const GnssFix> gnss,
                                              const StaticDetectionConfig& config) {
  const std::vector<TimeInterval> from_imu = find_static_periods(imu, config);
  // Runs of slow GNSS fixes.
  std::vector<TimeInterval> runs;
  bool open = false;
  TimeInterval run{};
  double last = kNaN;
  for (const GnssFix& f : gnss) {
    if (!std::isnan(last) && !(f.time_s > last))
      throw std::invalid_argument("static detection: GNSS time not increasing" + at(f.time_s));
    const bool slow = f.has_velocity() && f.vel_ned_mps.norm() <= config.max_gnss_speed_mps;
    if (open && (!slow || f.time_s - last > config.max_gnss_gap_s)) {
      runs.push_back(run);
      open = false;
    }
    if (slow) {
      if (!open) {
        run.t0_s = f.time_s;
        open = true;
      }
      run.t1_s = f.time_s;
    }
    last = f.time_s;
  }
  if (open) runs.push_back(run);
  // Intersection of the two sorted interval lists.
  std::vector<TimeInterval> out;
  std::size_t i = 0;
  std::size_t j = 0;
  while (i < from_imu.size() && j < runs.size()) {
    const double a = std::max(from_imu[i].t0_s, runs[j].t0_s);
    const double b = std::min(from_imu[i].t1_s, runs[j].t1_s);
    if (b - a >= config.min_duration_s) out.push_back({a, b});
    if (from_imu[i].t1_s < runs[j].t1_s) {
      ++i;
    } else {
      ++j;
    }
  }
  return out;
}

}  // namespace strapgrav
