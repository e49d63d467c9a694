// Laboratory calibration session simulator (see lab_simulation.hpp).
#include "engine/simulation/lab_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/error.hpp"
#include "engine/core/units.hpp"
#include "engine/earth/earth.hpp"
#include "engine/sensors/imu_error_generator.hpp"
#include "engine/simulation/detail/elementary_rotations.hpp"
#include "engine/simulation/turntable.hpp"

namespace strapgrav {

namespace {

constexpr double kTwoPi = 2.0 * M_PI;
constexpr double kSecondsPerMinute = 60.0;
/// Samples between progress reports.
constexpr long kProgressEvery = 1L << 16;

/// 5-point Gauss–Legendre nodes and weights on [−1, 1] (Abramowitz & Stegun, Table 25.4).
constexpr double kGaussNodes[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                   0.5384693101056831, 0.9061798459386640};
constexpr double kGaussWeights[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                     0.4786286704993665, 0.2369268850561891};

/// x shifted by a multiple of 2π to the value nearest `ref`.
double nearest_equivalent(double x, double ref) {
  return x + kTwoPi * std::round((ref - x) / kTwoPi);
}

}  // namespace

using detail::rot_x;
using detail::rot_y;
using detail::rot_z;

LabSimulation::LabSimulation(const LabScenario& s) : s_(s) {
  if (!(s_.rate_hz >= 1.0 && s_.rate_hz <= 1000.0)) throw InputError("lab.rate_hz: must be within 1 ... 1000");
  if (s_.oven.temperatures_c.empty()) throw InputError("lab.oven.temperatures_c: at least one set point");
  if (!(s_.poses.hold_s > 0.0)) throw InputError("lab.poses.hold_s: must be > 0");
  if (s_.poses.repetitions < 1) throw InputError("lab.poses.repetitions: must be >= 1");
  if (!(s_.table.max_rate_deg_per_s > 0.0)) throw InputError("lab.table.max_rate_deg_per_s: must be > 0");
  dt_s_ = 1.0 / s_.rate_hz;
  azimuth_rad_ = s_.table.azimuth_deg * kDeg_rad;
  const double g = s_.gravity_mps2();
  const double xi = s_.site.xi_arcsec * kArcsec_rad, eta = s_.site.eta_arcsec * kArcsec_rad;
  g_n_ = g * Eigen::Vector3d(-xi, -eta, 1.0) / std::sqrt(1.0 + xi * xi + eta * eta);
  w_ie_n_ = earth::earth_rate_ned(s_.site.lat_deg * kDeg_rad);
  plan();
}

void LabSimulation::add_oven_piece(double t0_s, double t1_s, double target_c) {
  // Closes the current (last) piece at t0_s and starts a ramp to target_c
  // ending at t1_s (t1_s == t0_s: a step), followed by a constant piece.
  OvenPiece& last = oven_.back();
  const double oven_at = last.oven0_c + last.rate_c_per_s * (t0_s - last.t0_s);
  const double sensor_now = sensor_at(last, t0_s);
  last.t1_s = t0_s;
  if (t1_s > t0_s) {
    oven_.push_back({t0_s, t1_s, oven_at, (target_c - oven_at) / (t1_s - t0_s), sensor_now});
    const OvenPiece& ramp = oven_.back();
    const double sensor_end = sensor_at(ramp, t1_s);
    oven_.push_back({t1_s, std::numeric_limits<double>::infinity(), target_c, 0.0, sensor_end});
  } else {
    oven_.push_back({t0_s, std::numeric_limits<double>::infinity(), target_c, 0.0, sensor_now});
  }
}

double LabSimulation::sensor_at(const OvenPiece& p, double t) const {
  const double u = t - p.t0_s;
  const double a = p.oven0_c, r = p.rate_c_per_s;
  const double tau = s_.oven.sensor_lag_s;
  if (!(tau > 0.0)) return a + r * u;
  // dT/dt = (a + r·u − T)/τ: T = a + r·u − rτ + (T0 − a + rτ)·e^{−u/τ}.
  return a + r * u - r * tau + (p.sensor0_c - a + r * tau) * std::exp(-u / tau);
}

double LabSimulation::oven_temperature_c(double t) const {
  auto it = std::upper_bound(oven_.begin(), oven_.end(), t,
                             [](double x, const OvenPiece& p) { return x < p.t0_s; });
  const OvenPiece& p = (it == oven_.begin()) ? oven_.front() : *(it - 1);
  return p.oven0_c + p.rate_c_per_s * (t - p.t0_s);
}

double LabSimulation::sensor_temperature_c(double t) const {
  auto it = std::upper_bound(oven_.begin(), oven_.end(), t,
                             [](double x, const OvenPiece& p) { return x < p.t0_s; });
  const OvenPiece& p = (it == oven_.begin()) ? oven_.front() : *(it - 1);
  return sensor_at(p, t);
}

void LabSimulation::add_move(long& k, double& a, double& b, double a1, double b1) {
  a1 = nearest_equivalent(a1, a);
  b1 = nearest_equivalent(b1, b);
  const double delta = std::max(std::abs(a1 - a), std::abs(b1 - b));
  if (delta < 1e-12) return;
  const double t_s = std::max(delta * kMinimumJerkPeakRate / (s_.table.max_rate_deg_per_s * kDeg_rad), s_.table.min_move_s);
  const long n = std::max(1L, static_cast<long>(std::ceil(t_s / dt_s_ - 1e-9)));
  Segment seg;
  seg.k0 = k;
  seg.k1 = k + n;
  seg.move = true;
  seg.a0 = a;
  seg.b0 = b;
  seg.a1 = a1;
  seg.b1 = b1;
  segments_.push_back(seg);
  k += n;
  a = a1;
  b = b1;
}

void LabSimulation::add_hold(long& k, const LabPose& p, double a, double b, long n, int temp_index,
                             int rep) {
  LabHold h;
  h.index = static_cast<int>(holds_.size());
  h.pose = p;
  h.pose.outer_rad = a;  // unwrapped angles as commanded
  h.pose.inner_rad = b;
  h.temp_index = temp_index;
  h.repetition = rep;
  h.t_start_s = s_.start_gps_s + static_cast<double>(k) * dt_s_;
  h.t_end_s = s_.start_gps_s + static_cast<double>(k + n) * dt_s_;
  h.oven_c = s_.oven.temperatures_c[static_cast<std::size_t>(temp_index)];
  const Eigen::Matrix3d c_nb = table_attitude(azimuth_rad_, a, b);
  h.euler_rad = earth::quaternion_to_euler(Eigen::Quaterniond(c_nb));
  h.f_true_mps2 = c_nb.transpose() * (-g_n_);
  h.w_true_radps = c_nb.transpose() * w_ie_n_;
  holds_.push_back(h);
  Segment seg;
  seg.k0 = k;
  seg.k1 = k + n;
  seg.a0 = seg.a1 = a;
  seg.b0 = seg.b1 = b;
  seg.hold = h.index;
  segments_.push_back(seg);
  k += n;
}

void LabSimulation::plan() {
  const std::vector<LabPose> seq = lab_pose_sequence(s_.poses);
  if (seq.empty()) throw InputError("lab.poses: the pose sequence is empty");
  const double initial = std::isfinite(s_.oven.initial_c) ? s_.oven.initial_c : s_.oven.temperatures_c.front();
  oven_.push_back({0.0, std::numeric_limits<double>::infinity(), initial, 0.0, initial});
  const long n_hold = std::max(1L, std::lround(s_.poses.hold_s / dt_s_));
  long k = 0;
  double a = 0.0, b = 0.0;
  double oven_now = initial;
  const LabPose home{"settle", "home", 0.0, 0.0};
  for (std::size_t ti = 0; ti < s_.oven.temperatures_c.size(); ++ti) {
    const double target = s_.oven.temperatures_c[ti];
    add_move(k, a, b, 0.0, 0.0);
    const double t0 = static_cast<double>(k) * dt_s_;
    const double ramp_s = (s_.oven.ramp_c_per_min > 0.0)
                              ? std::abs(target - oven_now) / s_.oven.ramp_c_per_min * kSecondsPerMinute
                              : 0.0;
    add_oven_piece(t0, t0 + ramp_s, target);
    oven_now = target;
    const long n_settle = std::lround((s_.oven.settle_s + ramp_s) / dt_s_);
    if (n_settle > 0) add_hold(k, home, a, b, n_settle, static_cast<int>(ti), -1);
    for (int rep = 0; rep < s_.poses.repetitions; ++rep)
      for (const LabPose& p : seq) {
        add_move(k, a, b, p.outer_rad, p.inner_rad);
        add_hold(k, p, a, b, n_hold, static_cast<int>(ti), rep);
      }
  }
  samples_ = k;
  for (LabHold& h : holds_) {
    h.sensor_start_c = sensor_temperature_c(h.t_start_s - s_.start_gps_s);
    h.sensor_end_c = sensor_temperature_c(h.t_end_s - s_.start_gps_s);
  }
}

void LabSimulation::run(LabSink& sink, const std::function<void(double)>& progress) const {
  ImuErrorGenerator gen(s_.imu, dt_s_, s_.seed);
  const bool ext = !s_.lab_errors.empty();
  const Eigen::Matrix3d rz_t = rot_z(azimuth_rad_).transpose();
  const Eigen::Vector3d minus_g_t = rz_t * (-g_n_);   // R_z^T (−g^n)
  const Eigen::Vector3d w_ie_t = rz_t * w_ie_n_;      // R_z^T ω_ie^n
  std::size_t piece = 0;
  ImuSample truth;
  const double inv_total = samples_ > 0 ? 1.0 / static_cast<double>(samples_) : 0.0;
  for (const Segment& seg : segments_) {
    Eigen::Vector3d f_hold = Eigen::Vector3d::Zero(), w_hold = Eigen::Vector3d::Zero();
    if (!seg.move) {
      f_hold = holds_[static_cast<std::size_t>(seg.hold)].f_true_mps2;
      w_hold = holds_[static_cast<std::size_t>(seg.hold)].w_true_radps;
    }
    const double move_t = static_cast<double>(seg.k1 - seg.k0) * dt_s_;
    const double da = seg.a1 - seg.a0, db = seg.b1 - seg.b0;
    for (long k = seg.k0; k < seg.k1; ++k) {
      const double t_rel = static_cast<double>(k + 1) * dt_s_;
      truth.time_s = s_.start_gps_s + t_rel;
      if (!seg.move) {
        truth.dv_mps = f_hold * dt_s_;
        truth.dtheta_rad = w_hold * dt_s_;
      } else {
        // Exact increments: 5-point Gauss–Legendre over (t_k, t_k+1] of the
        // minimum-jerk profile.
        Eigen::Vector3d dv = Eigen::Vector3d::Zero(), dth = Eigen::Vector3d::Zero();
        const double tau0 = static_cast<double>(k - seg.k0) * dt_s_;
        for (int q = 0; q < 5; ++q) {
          const double tau = tau0 + 0.5 * dt_s_ * (1.0 + kGaussNodes[q]);
          const double u = tau / move_t;
          const double s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
          const double sd = 30.0 * u * u * (1.0 - u) * (1.0 - u) / move_t;
          const double a = seg.a0 + da * s, b = seg.b0 + db * s;
          const double adot = da * sd, bdot = db * sd;
          const Eigen::Matrix3d c_bt = (rot_x(a) * rot_y(b)).transpose();  // C_b^n = R_z·this
          const Eigen::Vector3d f = c_bt * minus_g_t;
          const Eigen::Vector3d w = Eigen::Vector3d(adot * std::cos(b), bdot, adot * std::sin(b)) + c_bt * w_ie_t;
          const double wq = 0.5 * dt_s_ * kGaussWeights[q];
          dv += wq * f;
          dth += wq * w;
        }
        truth.dv_mps = dv;
        truth.dtheta_rad = dth;
      }
      while (piece + 1 < oven_.size() && t_rel >= oven_[piece + 1].t0_s) ++piece;
      const double temp = sensor_at(oven_[piece], t_rel);
      ImuSample meas = gen.apply(truth, temp);
      if (ext && !s_.imu.ideal)
        meas.dv_mps += s_.lab_errors.accel_error_mps2(truth.dv_mps / dt_s_) * dt_s_;
      sink.imu(meas);
      if (progress && (k % kProgressEvery) == 0) progress(static_cast<double>(k) * inv_total);
    }
  }
  if (progress) progress(1.0);
}

nlohmann::json LabSimulation::summary() const {
  std::size_t settle = 0;
  for (const LabHold& h : holds_) settle += (h.pose.set == "settle") ? 1 : 0;
  return {{"samples", samples_},
          {"duration_s", duration_s()},
          {"duration_h", duration_s() / 3600.0},
          {"holds", holds_.size()},
          {"pose_holds", holds_.size() - settle},
          {"settle_holds", settle},
          {"gravity_mps2", s_.gravity_mps2()},
          {"gravity_ned_mps2", {g_n_.x(), g_n_.y(), g_n_.z()}},
          {"earth_rate_ned_radps", {w_ie_n_.x(), w_ie_n_.y(), w_ie_n_.z()}}};
}

StaticIntervalDetector run_static_detector(const LabSimulation& sim, StaticDetectionOptions o) {
  struct Feed final : LabSink {
    StaticIntervalDetector& det;
    explicit Feed(StaticIntervalDetector& d) : det(d) {}
    void imu(const ImuSample& s) override { det.add(s); }
  };
  StaticIntervalDetector det(o);
  Feed feed(det);
  sim.run(feed);
  det.finish();
  return det;
}

}  // namespace strapgrav
