#include "engine/processing/process.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "engine/core/error.hpp"
#include "engine/core/units.hpp"
#include "engine/earth/earth.hpp"
#include "engine/estimation/lowpass_variance.hpp"
#include "engine/nav/alignment.hpp"
#include "engine/processing/parked_periods.hpp"
#include "engine/processing/reference_gravity.hpp"

namespace strapgrav {

namespace {

/// Sensor temperature at time t from the IMU records (NaN without temp_c).
double temperature_at(const std::vector<ImuSample>& imu, double t) {
  auto it = std::lower_bound(imu.begin(), imu.end(), t,
                             [](const ImuSample& s, double x) { return s.time_s < x; });
  if (it == imu.end()) it = imu.end() - 1;
  return it->temp_c;
}

/// Index of the first IMU sample ending after t.
std::size_t imu_index_after(const std::vector<ImuSample>& imu, double t) {
  return static_cast<std::size_t>(
      std::upper_bound(imu.begin(), imu.end(), t, [](double x, const ImuSample& s) { return x < s.time_s; }) -
      imu.begin());
}

/// Reports progress when the caller asked for it.
void report(const ProcessProgress& progress, const std::string& stage, double f) {
  if (progress) progress(stage, f);
}

/// The ground for the near-ground gravity process: the lowest parking
/// position (the first fix of each parked period).
void set_ground_height(GravityFilterConfig& fc, const std::vector<TimeInterval>& statics,
                       const std::vector<GnssFix>& gnss) {
  for (const TimeInterval& st : statics)
    for (const GnssFix& f : gnss)
      if (f.time_s >= st.t0_s) {
        fc.model.gravity.ground_h_m = std::isnan(fc.model.gravity.ground_h_m)
                                          ? f.h_m
                                          : std::min(fc.model.gravity.ground_h_m, f.h_m);
        break;
      }
}

/// Where the filter starts: its initial state and how it was found.
struct FilterStart {
  NavState init;          ///< initial navigation state of the IMU point; time_s: the filter's start
  std::size_t first = 0;  ///< first IMU sample the filter takes
  std::string alignment;  ///< how the initial attitude was found (report)
};

/// Static alignment (levelling and gyrocompassing) on the first parked
/// period; sets the filter's initial attitude σ.
FilterStart align_on_parked_period(const FlightData& data, const TimeInterval& st,
                                   const ImuCorrection& correction, GravityFilterConfig& fc) {
  FilterStart s0;
  NavState& init = s0.init;
  const GnssFix& f0 = data.gnss.front();
  // The samples of the parked period (the IMU times increase: found by bisection).
  const auto by_time = [](const ImuSample& s, double t) { return s.time_s < t; };
  const auto b = std::lower_bound(data.imu.begin(), data.imu.end(), st.t0_s, by_time);
  const auto past = std::upper_bound(b, data.imu.end(), st.t1_s,
                                  [](double t, const ImuSample& s) { return t < s.time_s; });
  std::vector<ImuSample> still(b, past);
  if (correction)
    for (ImuSample& c : still) correction(c, 0.0, 0.0);
  StaticAlignment al;
  try {
    al = align_static(still, f0.lat_rad, f0.h_m, fc.model.sensor);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("process: static alignment on the first parked period failed: ") + e.what());
  }
  init.q_nb = al.q_nb;
  fc.initial.attitude_ned_rad = al.sigma_ned_rad.cwiseMax(Eigen::Vector3d::Constant(1e-5));
  init.vel_ned_mps.setZero();
  std::ostringstream os;
  os << "static (levelling and gyrocompassing over " << std::fixed << std::setprecision(0)
     << st.duration_s() << " s)";
  s0.alignment = os.str();
  return s0;
}

/// In motion: heading from the GNSS track at the first fast enough fix;
/// the filter starts at the IMU sample after it.
FilterStart align_on_track(const FlightData& data, const std::vector<GnssFix>& track, GravityFilterConfig& fc) {
  FilterStart s0;
  NavState& init = s0.init;
  const GnssFix* fm = nullptr;
  for (const GnssFix& f : track)
    if (f.has_velocity() && f.vel_ned_mps.head<2>().norm() > 10.0) {
      fm = &f;
      break;
    }
  if (fm == nullptr)
    throw InputError("process: no static period at the start and no GNSS velocity above 10 m/s "
                     "for an in-motion alignment");
  MotionAlignmentOptions mo;
  mo.lever_arm_b_m = fc.lever_arm_b_m;
  const MotionAlignment al = align_in_motion(*fm, mo);
  init.q_nb = al.q_nb;
  fc.initial.attitude_ned_rad = al.sigma_ned_rad;
  init.vel_ned_mps = fm->vel_ned_mps;
  s0.first = imu_index_after(data.imu, fm->time_s);
  s0.alignment = "in motion (heading from the GNSS track)";
  return s0;
}

/// Initial state and attitude: aligned on the first parked period when it
/// covers the first minute, else in motion; the position of the IMU point
/// from the first fix at or after the start.
FilterStart filter_start(const FlightData& data, const std::vector<GnssFix>& track,
                         const std::vector<TimeInterval>& statics, const ImuCorrection& correction,
                         GravityFilterConfig& fc) {
  const auto& imu = data.imu;
  const Eigen::Vector3d lever = fc.lever_arm_b_m;
  const bool parked_at_start = !statics.empty() && statics.front().t0_s <= imu.front().time_s + 60.0 &&
                               statics.front().t1_s - imu.front().time_s >= 60.0;
  FilterStart s0 = parked_at_start ? align_on_parked_period(data, statics.front(), correction, fc)
                                   : align_on_track(data, track, fc);
  NavState& init = s0.init;
  const std::size_t first = s0.first;
  // Position of the IMU point from the first fix at or after the start.
  const double t_start = first == 0 ? imu.front().time_s - data.imu_dt_s : imu[first - 1].time_s;
  const GnssFix* fp = &track.front();
  for (const GnssFix& f : track)
    if (f.time_s >= t_start) {
      fp = &f;
      break;
    }
  {
    const Eigen::Vector3d l_n = init.q_nb * lever;
    const auto r = earth::radii(fp->lat_rad);
    init.lat_rad = fp->lat_rad - l_n.x() / (r.meridian_m + fp->h_m);
    init.lon_rad = fp->lon_rad - l_n.y() / ((r.prime_vertical_m + fp->h_m) * std::cos(fp->lat_rad));
    init.h_m = fp->h_m + l_n.z();
    if (first != 0 && fp->has_velocity()) init.vel_ned_mps = fp->vel_ned_mps;
  }
  init.time_s = t_start;
  return s0;
}

/// Zero-velocity updates on the parked periods after the start, and the
/// reference gravity of the first one; returns whether a reference applied.
bool add_parked_constraints(GravityFilter& filter, const std::vector<TimeInterval>& statics,
                            const std::vector<GnssFix>& gnss, const ProcessingConfig& config, double t_start,
                            const DisturbanceField* rtm) {
  for (const TimeInterval& st : statics)
    if (st.t1_s > t_start) filter.add_static_interval({std::max(st.t0_s, t_start), st.t1_s});

  // The reference gravity of the first parked period fixes the split of
  // δg and the accelerometer biases (and the tilt) on the ground; the last
  // one is left free, so that the post-flight estimate measures the closure.
  if (statics.empty()) return false;
  const TimeInterval& st = statics.front();
  const GnssFix* fs = &gnss.front();
  for (const GnssFix& f : gnss)
    if (f.time_s >= st.t0_s) {
      fs = &f;
      break;
    }
  if (const ReferenceGravity* ref = reference_for(config.reference, fs->lat_rad / kDeg_rad, fs->lon_rad / kDeg_rad)) {
    Eigen::Vector3d dg(ref->dgn_mgal * kMgal_mps2, ref->dge_mgal * kMgal_mps2, ref->dg_mgal * kMgal_mps2);
    // The filter's δg is the remainder after the RTM reduction: so is its reference.
    if (rtm != nullptr) dg -= rtm->disturbance_ned(fs->lat_rad, fs->lon_rad, fs->h_m);
    filter.add_gravity_reference({std::max(st.t0_s, t_start), st.t1_s}, dg,
                                 Eigen::Vector3d::Constant(config.reference_sigma_mgal * kMgal_mps2));
    return true;
  }
  return false;
}

/// Forward pass: every IMU sample from `first` (corrected with the current
/// roll and pitch), the GNSS fixes in time order between them.
void run_forward(GravityFilter& filter, const FlightData& data, std::size_t first, double t_start,
                 const ImuCorrection& correction, const ProcessProgress& progress, ProcessResult& res) {
  const auto& imu = data.imu;
  const auto& gnss = data.gnss;
  std::size_t g = 0;
  while (g < gnss.size() && gnss[g].time_s <= t_start) ++g;
  const std::size_t n = imu.size();
  const std::size_t every = std::max<std::size_t>(1, n / 200);
  for (std::size_t i = first; i < n; ++i) {
    ImuSample s = imu[i];
    while (g < gnss.size() && gnss[g].time_s <= s.time_s) {
      filter.add_gnss(gnss[g]);
      ++g;
      ++res.gnss_fixes;
    }
    if (correction) {
      const Eigen::Vector3d e = earth::quaternion_to_euler(filter.navigation().q_nb);
      correction(s, e.x(), e.y());
    }
    filter.add_imu(s);
    if (i % every == 0) report(progress, "filter", 0.8 * static_cast<double>(i - first) / static_cast<double>(n - first));
  }
  res.imu_samples = n - first;
  res.start_s = t_start;
  res.end_s = imu.back().time_s;
}

/// Backward pass: the smoothed epochs in time order, each smoothed
/// covariance fed to the product's σ (unless raw).
std::vector<SmoothedEpoch> smooth_flight(GravityFilter& filter, const ProcessingConfig& config,
                                         const std::vector<ImuSample>& imu, const ProcessResult& res,
                                         LowpassVariance& lowpass_variance, const DisturbanceField* rtm) {
  std::vector<SmoothedEpoch> epochs;
  epochs.reserve(static_cast<std::size_t>((res.end_s - res.start_s) * config.covariance_rate_hz) + 16);
  SmootherObserver observer;
  if (!config.raw)
    observer = [&](const FilterEpoch& e, const ErrorMatrix& gain, const ErrorMatrix& p) {
      lowpass_variance.add_backward(e.time_s, e.nav.q_nb, gain, p);
    };
  filter.smooth([&](const FilterEpoch& e) {
    SmoothedEpoch s;
    s.nav = e.nav;
    s.dg_mps2 = e.aux.gravity_disturbance();
    // Restored: the remainder plus the RTM effect it was reduced by.
    if (rtm != nullptr) s.dg_mps2 += rtm->disturbance_ned(e.nav.lat_rad, e.nav.lon_rad, e.nav.h_m);
    s.sdg_mps2 = e.sigma.segment<3>(es::kDg);
    s.accel_bias_mps2 = e.aux.accel_bias_mps2;
    s.temp_c = temperature_at(imu, e.time_s);
    epochs.push_back(s);
  }, GravityFilter::Order::kForward, observer);
  return epochs;
}

}  // namespace

GravityFilterConfig gravity_filter_config(const ProcessingConfig& c, double imu_dt_s) {
  GravityFilterConfig f;
  f.model.kind = ErrorModelKind::kFull;
  f.model.sensor = filter_sensor_noise(c.imu);
  auto& g = f.model.gravity;
  g.kind = GravityProcessKind::kGaussMarkov3;
  g.domain = CorrelationDomain::kDistance;
  for (int k = 0; k < 3; ++k) {
    g.sigma_mps2[k] = c.gravity_sigma_mgal[static_cast<std::size_t>(k)] * kMgal_mps2;
    g.correlation_distance_m[k] = c.gravity_correlation_km[static_cast<std::size_t>(k)] * 1000.0;
  }
  g.near_ground_band_m = c.gravity_near_ground_band_m;
  g.near_ground_correlation_m = c.gravity_near_ground_correlation_km * 1000.0;
  f.lever_arm_b_m = {c.lever_arm_m[0], c.lever_arm_m[1], c.lever_arm_m[2]};
  f.covariance_interval_s = 1.0 / c.covariance_rate_hz;
  f.max_imu_interval_s = 2.5 * imu_dt_s;
  f.use_gnss_velocity = c.use_gnss_velocity;
  f.default_sigma_pos_ned_m = {c.gnss_sigma_pos_m[0], c.gnss_sigma_pos_m[1], c.gnss_sigma_pos_m[2]};
  f.default_sigma_vel_ned_mps = {c.gnss_sigma_vel_mps[0], c.gnss_sigma_vel_mps[1], c.gnss_sigma_vel_mps[2]};
  f.gate_chi2 = c.gate_chi2;
  f.zupt_sigma_mps = c.zupt_sigma_mps;
  // The product is low-passed at 100+ s: a smoother epoch every second (and
  // at every measurement) carries it; storing every covariance epoch costs
  // three times the smoother time and spills gigabytes on long flights.
  f.store_interval_s = c.store_interval_s;
  return f;
}

ProcessResult process_flight(const FlightData& data, const ProcessingConfig& config,
                             const ImuCorrection& correction, const ProcessProgress& progress) {
  ProcessResult res;
  res.imu_rate_hz = 1.0 / data.imu_dt_s;
  using Clock = std::chrono::steady_clock;
  auto mark = Clock::now();
  auto lap = [&mark]() {
    const auto now = Clock::now();
    const double s = std::chrono::duration<double>(now - mark).count();
    mark = now;
    return s;
  };

  // IMU and GNSS in the same time base: a GNSS file in UTC where GPS time
  // belongs processes into a product hundreds of mGal wrong (issue 12).
  res.time_offset_applied_s = data.gnss_time_offset_s;
  if (config.gnss_time_offset_check) {
    res.time_offset = estimate_time_offset(data.imu, data.gnss);
    res.time_offset_cost_s = lap();
    check_time_offset(res.time_offset, data.gnss_time_offset_s);
  } else {
    res.time_offset.note = "not checked (gnss.time_offset_check is false)";
  }

  // Parked periods, and the in-motion alignment below, from the GNSS
  // velocity, or from the track where the file has positions only.
  const std::vector<GnssFix> track = with_track_velocity(data.gnss);
  res.statics = find_parked_periods(data.gnss, track, config.static_max_speed_mps, config.static_min_duration_s);

  // Initial state and attitude.
  GravityFilterConfig fc = gravity_filter_config(config, data.imu_dt_s);
  // The RTM reduction (issue 17): the DEM read and checked against the track here.
  std::unique_ptr<RtmReduction> rtm;
  if (!config.rtm.dem.empty()) {
    rtm = std::make_unique<RtmReduction>(config.rtm, data.gnss);
    fc.known_disturbance = rtm.get();
  }
  if (config.gravity_near_ground_band_m > 0.0) set_ground_height(fc, res.statics, data.gnss);
  FilterStart start = filter_start(data, track, res.statics, correction, fc);
  res.alignment = std::move(start.alignment);
  const double t_start = start.init.time_s;
  GravityFilter filter(fc, start.init);
  res.reference_used = add_parked_constraints(filter, res.statics, data.gnss, config, t_start, rtm.get());
  res.times.alignment_s = lap();

  run_forward(filter, data, start.first, t_start, correction, progress, res);
  res.times.filter_s = lap();

  // Smoother.
  report(progress, "smoother", 0.8);
  // σ of the low-passed product from the smoothed cross-covariances
  // (lowpass_variance.hpp), anchored every L/12 (10 s at the default 120 s).
  LowpassVariance lowpass_variance(res.start_s, res.end_s, config.filter_length_s, config.filter_length_s / 12.0,
                                   res.statics, config.hold_vertical_bias);
  std::vector<SmoothedEpoch> epochs = smooth_flight(filter, config, data.imu, res, lowpass_variance, rtm.get());
  if (rtm) {
    res.rtm = rtm->report();
    rtm->save_cache();
  }
  res.statistics = filter.statistics();
  res.rejected = filter.rejected();
  res.innovations = filter.position_innovations();

  res.times.smoother_s = lap();
  report(progress, "products", 0.95);
  const std::vector<LowpassSigmaSample> sigma = config.raw ? std::vector<LowpassSigmaSample>{} : lowpass_variance.result();
  res.products = build_products(epochs, res.statics, config, sigma);
  check_product_bounds(res.products.rows);
  // The effect restored, at the product's rows: gravity.csv − rtm.csv is the reduced product.
  if (rtm)
    for (const ProductRow& row : res.products.rows)
      res.rtm_mgal.push_back(rtm->disturbance_ned(row.lat_deg * kDeg_rad, row.lon_deg * kDeg_rad, row.h_m) / kMgal_mps2);
  res.warnings = product_warnings(epochs, res.statics, res.products, config);
  for (ProductWarning& w : line_plan_warnings(res.products.line_plan)) res.warnings.push_back(std::move(w));
  res.epochs = std::move(epochs);
  res.times.products_s = lap();
  report(progress, "done", 1.0);
  return res;
}

}  // namespace strapgrav
