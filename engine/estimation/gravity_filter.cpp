#include "engine/estimation/gravity_filter.hpp"

#include <bit>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "engine/earth/earth.hpp"
#include "engine/nav/gnss_observation.hpp"

namespace strapgrav {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

/// Two times closer than this are the same epoch, s (50 µm at 50 m/s).
constexpr double kTimeTolerance_s = 1e-6;
/// Accepted deviation of the initial attitude quaternion from unit norm.
constexpr double kQuaternionNormTolerance = 1e-6;

std::string at_time(double t) {
  std::ostringstream o;
  o.precision(15);
  o << " at t = " << t << " s";
  return o.str();
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("GravityFilter config: " + what);
}

bool positive_finite(double v) { return std::isfinite(v) && v > 0.0; }

/// The configuration, validated (before the members built from it).
const GravityFilterConfig& validated(const GravityFilterConfig& config) {
  config.validate();
  return config;
}

/// σ per component: the fix's where present, the default where NaN.
Vector3d sigma_or_default(const Vector3d& given, const Vector3d& def, const char* what,
                          double t) {
  Vector3d s;
  for (int i = 0; i < 3; ++i) {
    s(i) = std::isnan(given(i)) ? def(i) : given(i);
    if (!positive_finite(s(i)))
      throw std::invalid_argument("GNSS fix" + at_time(t) + ": " + what + " σ component " +
                                  std::to_string(i) + " is " + std::to_string(s(i)) +
                                  " (must be finite and > 0)");
  }
  return s;
}

ErrorVector sqrt_diagonal(const ErrorMatrix& p) {
  return p.diagonal().cwiseMax(0.0).cwiseSqrt();
}

}  // namespace

void GravityFilterConfig::validate() const {
  model.validate();
  // ErrorModelConfig's sensor noise is zero unless set: a filter without
  // white noise is not a model of any IMU (sensor_noise.hpp).
  require(model.sensor.vrw_mps_per_sqrts > 0.0 && model.sensor.arw_rad_per_sqrts > 0.0,
          "model.sensor: the white noise (vrw, arw) must be > 0: set it from the IMU's profile");
  require(initial.position_ned_m.allFinite() && initial.position_ned_m.minCoeff() > 0.0,
          "initial.position σ must be finite and > 0");
  require(initial.velocity_ned_mps.allFinite() && initial.velocity_ned_mps.minCoeff() > 0.0,
          "initial.velocity σ must be finite and > 0");
  require(initial.attitude_ned_rad.allFinite() && initial.attitude_ned_rad.minCoeff() > 0.0,
          "initial.attitude σ must be finite and > 0");
  require(lever_arm_b_m.allFinite(), "lever_arm_b_m must be finite");
  require(positive_finite(covariance_interval_s), "covariance_interval_s must be > 0");
  require(positive_finite(max_imu_interval_s), "max_imu_interval_s must be > 0");
  require(default_sigma_pos_ned_m.allFinite() && default_sigma_pos_ned_m.minCoeff() > 0.0,
          "default_sigma_pos_ned_m must be finite and > 0");
  require(default_sigma_vel_ned_mps.allFinite() && default_sigma_vel_ned_mps.minCoeff() > 0.0,
          "default_sigma_vel_ned_mps must be finite and > 0");
  require(std::isfinite(gate_chi2), "gate_chi2 must be finite");
  require(gate_recovery_after >= 0, "gate_recovery_after must be >= 0");
  require(positive_finite(zupt_interval_s), "zupt_interval_s must be > 0");
  require(positive_finite(zupt_sigma_mps), "zupt_sigma_mps must be > 0");
  require(std::isfinite(zaru_sigma_radps) && zaru_sigma_radps >= 0.0,
          "zaru_sigma_radps must be finite and >= 0");
  require(std::isfinite(store_interval_s) && store_interval_s >= 0.0,
          "store_interval_s must be finite and >= 0");
}

GravityFilter::GravityFilter(const GravityFilterConfig& config, const NavState& initial,
                             const AuxiliaryState& aux)
    : config_(validated(config)), nav_(initial), aux_(aux), acc_(config.transition),
      smoother_(config.storage, transition_pattern(config.model)) {
  gravity_.known = config_.known_disturbance;
  if (!std::isfinite(initial.time_s) || !std::isfinite(initial.lat_rad) ||
      !std::isfinite(initial.lon_rad) || !std::isfinite(initial.h_m) ||
      !initial.vel_ned_mps.allFinite() || !initial.q_nb.coeffs().allFinite())
    throw std::invalid_argument("GravityFilter: non-finite initial state");
  if (std::abs(initial.q_nb.norm() - 1.0) > kQuaternionNormTolerance)
    throw std::invalid_argument("GravityFilter: initial attitude quaternion not normalized");
  if (!aux.to_vector().allFinite())
    throw std::invalid_argument("GravityFilter: non-finite initial bias or gravity estimate");
  kf_ = ErrorStateKalmanFilter(ErrorVector::Zero(), initial_covariance(config_.initial,
                                                                      config_.model));
  gravity_.disturbance = aux_.gravity_disturbance();
  p_prior_ = kf_.P();
  store_epoch(ErrorVector::Zero());
}

void GravityFilter::require_open(const char* what) const {
  if (finished_)
    throw std::logic_error(std::string("GravityFilter::") + what + ": called after smooth()");
}

void GravityFilter::add_static_interval(const TimeInterval& iv) {
  require_open("add_static_interval");
  if (!std::isfinite(iv.t0_s) || !std::isfinite(iv.t1_s) || !(iv.t1_s > iv.t0_s))
    throw std::invalid_argument("GravityFilter: static interval [" + std::to_string(iv.t0_s) +
                                ", " + std::to_string(iv.t1_s) + "] is empty or not finite");
  if (iv.t1_s < nav_.time_s)
    throw std::invalid_argument("GravityFilter: static interval ending" + at_time(iv.t1_s) +
                                " is already behind the filter" + at_time(nav_.time_s));
  for (const TimeInterval& o : static_)
    if (iv.t0_s < o.t1_s && o.t0_s < iv.t1_s)
      throw std::invalid_argument("GravityFilter: static interval starting" + at_time(iv.t0_s) +
                                  " overlaps another one");
  static_.push_back(iv);
  std::sort(static_.begin(), static_.end(),
            [](const TimeInterval& a, const TimeInterval& b) { return a.t0_s < b.t0_s; });
  static_index_ = 0;
}

void GravityFilter::add_gravity_reference(const TimeInterval& iv, const Vector3d& dg,
                                          const Vector3d& sigma) {
  require_open("add_gravity_reference");
  if (!(iv.t1_s > iv.t0_s)) throw std::invalid_argument("GravityFilter: gravity reference interval is empty");
  for (int k = 0; k < 3; ++k)
    if (std::isfinite(dg[k]) && !(sigma[k] > 0.0))
      throw std::invalid_argument("GravityFilter: gravity reference sigma must be > 0");
  references_.push_back({iv, dg, sigma});
}

void GravityFilter::update_gravity_reference(double t) {
  for (const GravityReference& ref : references_) {
    if (!ref.interval.contains(t)) continue;
    // y = δĝ − δg_ref; unconstrained components get a σ of 1 m/s² (no information).
    ObservationMatrix3 h = ObservationMatrix3::Zero();
    h.block<3, 3>(0, es::kDg).setIdentity();
    Vector3d y = Vector3d::Zero();
    Matrix3d r = Matrix3d::Zero();
    const Vector3d est = aux_.gravity_disturbance();  // nominal; the filter subtracts H·x
    for (int k = 0; k < 3; ++k) {
      const bool known = std::isfinite(ref.dg_ned_mps2[k]);
      y[k] = known ? est[k] - ref.dg_ned_mps2[k] : 0.0;
      r(k, k) = known ? ref.sigma_mps2[k] * ref.sigma_mps2[k] : 1.0;
    }
    apply_update<3>(MeasurementKind::kGravityReference, h, y, r, stats_.gravity_reference_updates);
  }
}

bool GravityFilter::in_static(double t) {
  while (static_index_ < static_.size() && static_[static_index_].t1_s < t - kTimeTolerance_s)
    ++static_index_;
  return static_index_ < static_.size() && static_[static_index_].t0_s <= t + kTimeTolerance_s;
}

void GravityFilter::add_imu(const ImuSample& sample) {
  require_open("add_imu");
  if (!std::isfinite(sample.time_s) || !sample.dv_mps.allFinite() ||
      !sample.dtheta_rad.allFinite())
    throw std::invalid_argument("IMU sample" + at_time(sample.time_s) + ": non-finite value");
  const double dt = sample.time_s - nav_.time_s;
  if (!(dt > kTimeTolerance_s))
    throw std::invalid_argument("IMU sample" + at_time(sample.time_s) +
                                ": time not after the previous one" + at_time(nav_.time_s));
  if (dt > config_.max_imu_interval_s)
    throw std::invalid_argument("IMU data gap of " + std::to_string(dt) + " s before t = " +
                                std::to_string(sample.time_s) + " s (max_imu_interval_s = " +
                                std::to_string(config_.max_imu_interval_s) + ")");
  ImuSample rest = sample;
  while (!pending_.empty() && pending_.front().time_s < rest.time_s - kTimeTolerance_s) {
    // Split at the fix epoch: constant rate over the sample (LESSONS.md).
    const double tf = pending_.front().time_s;
    const double a = (tf - nav_.time_s) / (rest.time_s - nav_.time_s);
    ImuSample part = rest;
    part.time_s = tf;
    part.dv_mps = a * rest.dv_mps;
    part.dtheta_rad = a * rest.dtheta_rad;
    rest.dv_mps -= part.dv_mps;
    rest.dtheta_rad -= part.dtheta_rad;
    step(part);
    ++stats_.split_samples;
    handle_epoch();
  }
  step(rest);
  handle_epoch();
  ++stats_.imu_samples;
}

void GravityFilter::add_gnss(const GnssFix& fix) {
  require_open("add_gnss");
  if (!std::isfinite(fix.time_s) || !std::isfinite(fix.lat_rad) || !std::isfinite(fix.lon_rad) ||
      !std::isfinite(fix.h_m))
    throw std::invalid_argument("GNSS fix" + at_time(fix.time_s) + ": non-finite time or position");
  if (!(fix.time_s > last_fix_time_))
    throw std::invalid_argument("GNSS fix" + at_time(fix.time_s) +
                                ": time not after the previous fix" + at_time(last_fix_time_));
  if (fix.time_s < nav_.time_s - kTimeTolerance_s)
    throw std::invalid_argument("GNSS fix" + at_time(fix.time_s) +
                                " is behind the IMU data already processed" +
                                at_time(nav_.time_s) + " (feed IMU and GNSS in time order)");
  // Validate the σ now, so that bad input is refused where it is given.
  (void)sigma_or_default(fix.sigma_pos_ned_m, config_.default_sigma_pos_ned_m, "position",
                         fix.time_s);
  if (fix.has_velocity())
    (void)sigma_or_default(fix.sigma_vel_ned_mps, config_.default_sigma_vel_ned_mps, "velocity",
                           fix.time_s);
  last_fix_time_ = fix.time_s;
  pending_.push_back(fix);
  if (fix.time_s <= nav_.time_s + kTimeTolerance_s) handle_epoch();
}

void GravityFilter::step(const ImuSample& part) {
  const double dt = part.time_s - nav_.time_s;
  ImuSample cur = part;
  cur.dv_mps -= aux_.accel_bias_mps2 * dt;
  cur.dtheta_rad -= aux_.gyro_bias_radps * dt;
  const NavState before = nav_;
  nav_ = mechanize(before, have_prev_ ? prev_part_ : cur, cur, gravity_, mech_cache_);
  acc_.add(before, nav_, cur.dv_mps, config_.model);
  prev_part_ = cur;
  have_prev_ = true;
  last_rate_b_ = cur.dtheta_rad / dt;
  dtheta_static_ += cur.dtheta_rad;
  dt_static_ += dt;
}

void GravityFilter::handle_epoch() {
  const double t = nav_.time_s;
  const bool fix_due = !pending_.empty() && pending_.front().time_s <= t + kTimeTolerance_s;
  const bool is_static = in_static(t);
  if (!is_static) {
    dtheta_static_.setZero();
    dt_static_ = 0.0;
  }
  const bool zupt_due =
      is_static && t - last_zupt_time_ >= config_.zupt_interval_s - kTimeTolerance_s;
  const bool cov_due = acc_.duration_s() >= config_.covariance_interval_s - kTimeTolerance_s;
  if (!fix_due && !zupt_due && !cov_due) return;

  close_interval();
  p_prior_ = kf_.P();
  while (!pending_.empty() && pending_.front().time_s <= t + kTimeTolerance_s) {
    update_gnss(pending_.front());
    pending_.pop_front();
  }
  if (zupt_due) {
    update_zero_velocity();
    update_gravity_reference(t);
    if (config_.use_zaru && dt_static_ > 0.0) update_zero_rate();
    dtheta_static_.setZero();
    dt_static_ = 0.0;
    last_zupt_time_ = t;
  }
  const ErrorVector dx = kf_.x();
  if (epoch_flags_ != 0) {
    apply_correction(dx, nav_, aux_);
    kf_.reset_state();
    gravity_.disturbance = aux_.gravity_disturbance();
    mech_cache_.valid = false;  // as Strapdown::set_state
  }
  if (epoch_flags_ != 0 || t - last_store_time_ >= config_.store_interval_s - kTimeTolerance_s)
    store_epoch(epoch_flags_ != 0 ? dx : ErrorVector::Zero());
}

void GravityFilter::close_interval() {
  if (acc_.steps() == 0) return;
  const ErrorMatrix phi = acc_.transition(config_.model);
  const ErrorMatrix qd = acc_.process_noise(phi, config_.model);
  const detail::SparseRows<kNumErrorStates> sparse_phi(phi);
  kf_.predict(phi, sparse_phi, qd);
  aux_ = propagate_auxiliary(aux_, phi);
  gravity_.disturbance = aux_.gravity_disturbance();
  if (intervals_since_store_++ == 0) {
    phi_since_store_ = phi;
  } else {
    detail::SparseRows<kNumErrorStates>::RowMajorMatrix out;
    sparse_phi.multiply(phi_since_store_, out);
    phi_since_store_ = out;
  }
  acc_.reset();
  ++stats_.covariance_epochs;
}

template <int M>
void GravityFilter::apply_update(MeasurementKind kind,
                                 const Eigen::Matrix<double, M, kNumErrorStates>& h,
                                 const Eigen::Matrix<double, M, 1>& y,
                                 const Eigen::Matrix<double, M, M>& r, std::size_t& counter) {
  UpdateResult<M> res;
  const auto bit = static_cast<unsigned>(std::countr_zero(static_cast<unsigned>(kind)));
  int& run = consecutive_rejections_[bit];
  Eigen::Vector3d& last = last_rejected_innovation_[bit];
  try {
    res = kf_.template update<M>(h, y, r, config_.gate_chi2);
    // A run counts only rejections whose innovations change smoothly (a
    // diverging solution); an outlier jumps away from the previous one and
    // restarts the run, so an outlier is never let through by the recovery.
    const Eigen::Vector3d nu = res.innovation.template head<3>();
    const bool smooth = run > 0 && (nu - last).norm() <= 0.5 * last.norm();
    if (!res.accepted && !smooth) run = 0;
    if (!res.accepted && config_.gate_recovery_after > 0 && run >= config_.gate_recovery_after) {
      // Gate recovery (GravityFilterConfig::gate_recovery_after): the
      // inflated covariance puts the normalized innovation on the gate.
      const double inflate = res.chi2 / config_.gate_chi2;
      res = kf_.template update<M>(h, y, Eigen::Matrix<double, M, M>(r * inflate), 0.0);
      ++stats_.gate_recoveries;
    }
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(e.what()) + at_time(nav_.time_s));
  }
  if (kind == MeasurementKind::kPosition)
    position_innovations_.push_back({nav_.time_s, static_cast<float>(res.innovation.template head<3>().norm()),
                                     static_cast<float>(res.chi2), res.accepted});
  if (res.accepted) {
    run = 0;
    ++counter;
    epoch_flags_ = static_cast<std::uint8_t>(epoch_flags_ | static_cast<std::uint8_t>(kind));
    return;
  }
  ++run;
  last = res.innovation.template head<3>();
  RejectedMeasurement rej;
  rej.time_s = nav_.time_s;
  rej.kind = kind;
  rej.chi2 = res.chi2;
  rej.innovation = res.innovation.template head<3>();
  rejected_.push_back(rej);
  ++stats_.rejected;
}

void GravityFilter::update_gnss(const GnssFix& fix) {
  const Vector3d& lever = config_.lever_arm_b_m;
  const Vector3d sp =
      sigma_or_default(fix.sigma_pos_ned_m, config_.default_sigma_pos_ned_m, "position",
                       fix.time_s);
  const Vector3d yp = antenna_position_residual(nav_, lever, fix);
  apply_update<3>(MeasurementKind::kPosition, observation_position(nav_, lever), yp,
                  Matrix3d(sp.cwiseAbs2().asDiagonal()), stats_.position_updates);
  if (!config_.use_gnss_velocity || !fix.has_velocity()) return;
  const Vector3d sv =
      sigma_or_default(fix.sigma_vel_ned_mps, config_.default_sigma_vel_ned_mps, "velocity",
                       fix.time_s);
  const Vector3d yv = antenna_velocity(nav_, last_rate_b_, lever) - fix.vel_ned_mps;
  apply_update<3>(MeasurementKind::kVelocity, observation_velocity(nav_, last_rate_b_, lever),
                  yv, Matrix3d(sv.cwiseAbs2().asDiagonal()), stats_.velocity_updates);
}

void GravityFilter::update_zero_velocity() {
  ObservationMatrix3 h = ObservationMatrix3::Zero();
  h.block<3, 3>(0, es::kVel).setIdentity();
  const double s2 = config_.zupt_sigma_mps * config_.zupt_sigma_mps;
  apply_update<3>(MeasurementKind::kZeroVelocity, h, Vector3d(nav_.vel_ned_mps),
                  Matrix3d(Matrix3d::Identity() * s2), stats_.zupt_updates);
}

void GravityFilter::update_zero_rate() {
  // ω̂ − Ĉᵀω_ie = −δb_ω − Cᵀ[ω_ie×]ψ + noise for a body at rest.
  const Matrix3d c = nav_.q_nb.toRotationMatrix();
  const Vector3d w_ie = earth::earth_rate_ned(nav_.lat_rad);
  const Vector3d y = dtheta_static_ / dt_static_ - c.transpose() * w_ie;
  ObservationMatrix3 h = ObservationMatrix3::Zero();
  h.block<3, 3>(0, es::kAtt) = -c.transpose() * earth::skew(w_ie);
  h.block<3, 3>(0, es::kBg) = -Matrix3d::Identity();
  const double arw = config_.model.sensor.arw_rad_per_sqrts;
  const double s2 = config_.zaru_sigma_radps * config_.zaru_sigma_radps + arw * arw / dt_static_;
  apply_update<3>(MeasurementKind::kZeroRate, h, y, Matrix3d(Matrix3d::Identity() * s2),
                  stats_.zaru_updates);
}

void GravityFilter::store_epoch(const ErrorVector& fed_back) {
  using Smoother = RtsSmoother<kNumErrorStates, detail::StoredNominal>;
  Smoother::Epoch e;
  e.time_s = nav_.time_s;
  e.phi = phi_since_store_;
  e.x_prior.setZero();
  e.p_prior = p_prior_;
  e.x_post = fed_back;
  e.p_post = kf_.P();
  e.feedback = fed_back;
  e.payload = detail::pack_nominal(nav_, aux_, epoch_flags_);
  smoother_.add(e);
  ++stats_.stored_epochs;
  if (filtered_sink_) {
    FilterEpoch out;
    out.time_s = nav_.time_s;
    out.nav = nav_;
    out.aux = aux_;
    out.sigma = sqrt_diagonal(kf_.P());
    out.sigma_filtered = out.sigma;
    out.gravity_filtered_mps2 = aux_.gravity_disturbance();
    out.measurements = epoch_flags_;
    filtered_sink_(out);
  }
  phi_since_store_.setIdentity();
  intervals_since_store_ = 0;
  last_store_time_ = nav_.time_s;
  epoch_flags_ = 0;
}

FilterStatistics GravityFilter::statistics() const {
  FilterStatistics s = stats_;
  s.spilled_epochs = std::max(s.spilled_epochs, smoother_.spilled());
  s.smoother_buffer_bytes = std::max(s.smoother_buffer_bytes, smoother_.peak_buffer_bytes());
  return s;
}

void GravityFilter::smooth(const std::function<void(const FilterEpoch&)>& sink, Order order,
                           const SmootherObserver& observer) {
  require_open("smooth");
  if (acc_.steps() > 0 || last_store_time_ < nav_.time_s) {
    close_interval();
    p_prior_ = kf_.P();
    store_epoch(ErrorVector::Zero());
  }
  finished_ = true;
  stats_.unused_fixes = pending_.size();
  stats_.spilled_epochs = smoother_.spilled();
  stats_.smoother_buffer_bytes = smoother_.peak_buffer_bytes();

  std::vector<FilterEpoch> forward;
  if (order == Order::kForward) forward.reserve(smoother_.size());
  using Smoother = RtsSmoother<kNumErrorStates, detail::StoredNominal>;
  smoother_.run([&](const Smoother::Result& r) {
    FilterEpoch e;
    AuxiliaryState aux_filtered;
    detail::unpack_nominal(r.payload, e.nav, aux_filtered);
    e.aux = aux_filtered;
    apply_correction(r.correction, e.nav, e.aux);
    e.time_s = r.time_s;
    e.sigma = r.sigma;
    e.sigma_filtered = sqrt_diagonal(r.p_filtered);
    e.gravity_filtered_mps2 = aux_filtered.gravity_disturbance();
    e.gravity_lag_covariance = r.gain.template middleRows<3>(es::kDg) *
                               r.p_smoothed_next.template middleCols<3>(es::kDg);
    e.measurements = r.payload.measurements;
    if (observer) observer(e, r.gain, r.p);
    if (order == Order::kReverse) {
      sink(e);
    } else {
      forward.push_back(e);
    }
  });
  stats_.smoother_buffer_bytes = std::max(stats_.smoother_buffer_bytes,
                                          smoother_.peak_buffer_bytes());
  for (auto it = forward.rbegin(); it != forward.rend(); ++it) sink(*it);
}

}  // namespace strapgrav
