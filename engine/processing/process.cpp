#include "engine/processing/process.hpp"
#include "engine/core/units.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "engine/nav/alignment.hpp"
#include "engine/earth/earth.hpp"
#include "engine/formats/json_reader.hpp"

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
  const auto& imu = data.imu;
  const auto& gnss = data.gnss;
  auto report = [&](const std::string& stage, double f) {
    if (progress) progress(stage, f);
  };

  // Parked periods, and the in-motion alignment below, from the GNSS
  // velocity, or from the track where the file has positions only.
  const std::vector<GnssFix> track = with_track_velocity(gnss);
  res.statics = detect_static_periods(track, config.static_max_speed_mps, config.static_min_duration_s);
  // A track velocity averages over ±kTrackVelocityHalfSpan_s, so a park found
  // from it may reach into the first and last seconds of taxiing: the
  // zero-velocity updates keep that far from its ends.
  if (std::any_of(gnss.begin(), gnss.end(), [](const GnssFix& f) { return !f.has_velocity(); }))
    for (StaticInterval& st : res.statics) {
      st.t_start_s += kTrackVelocityHalfSpan_s;
      st.t_end_s -= kTrackVelocityHalfSpan_s;
    }

  // Initial state and attitude.
  GravityFilterConfig fc = gravity_filter_config(config, data.imu_dt_s);
  // The ground for the near-ground gravity process: the lowest parking position.
  if (config.gravity_near_ground_band_m > 0.0)
    for (const StaticInterval& st : res.statics)
      for (const GnssFix& f : gnss)
        if (f.time_s >= st.t_start_s) {
          fc.model.gravity.ground_h_m = std::isnan(fc.model.gravity.ground_h_m)
                                            ? f.h_m
                                            : std::min(fc.model.gravity.ground_h_m, f.h_m);
          break;
        }
  const Eigen::Vector3d lever = fc.lever_arm_b_m;
  NavState init;
  std::size_t first = 0;
  const GnssFix& f0 = gnss.front();
  if (!res.statics.empty() && res.statics.front().t_start_s <= imu.front().time_s + 60.0 &&
      res.statics.front().t_end_s - imu.front().time_s >= 60.0) {
    const StaticInterval& st = res.statics.front();
    std::vector<ImuSample> still;
    for (const ImuSample& s : imu) {
      if (s.time_s > st.t_end_s) break;
      if (s.time_s >= st.t_start_s) {
        ImuSample c = s;
        if (correction) correction(c, 0.0, 0.0);
        still.push_back(c);
      }
    }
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
       << st.t_end_s - st.t_start_s << " s)";
    res.alignment = os.str();
  } else {
    // In motion: heading from the GNSS track at the first fast enough fix.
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
    mo.lever_arm_b_m = lever;
    const MotionAlignment al = align_in_motion(*fm, mo);
    init.q_nb = al.q_nb;
    fc.initial.attitude_ned_rad = al.sigma_ned_rad;
    init.vel_ned_mps = fm->vel_ned_mps;
    first = imu_index_after(imu, fm->time_s);
    res.alignment = "in motion (heading from the GNSS track)";
  }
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

  GravityFilter filter(fc, init);
  for (const StaticInterval& st : res.statics)
    if (st.t_end_s > t_start) filter.add_static_interval({std::max(st.t_start_s, t_start), st.t_end_s});

  // The reference gravity of the first parked period fixes the split of
  // δg and the accelerometer biases (and the tilt) on the ground; the last
  // one is left free, so that the post-flight estimate measures the closure.
  if (!res.statics.empty()) {
    const StaticInterval& st = res.statics.front();
    const GnssFix* fs = &gnss.front();
    for (const GnssFix& f : gnss)
      if (f.time_s >= st.t_start_s) {
        fs = &f;
        break;
      }
    if (const ReferenceGravity* ref = reference_for(config.reference, fs->lat_rad / kDeg_rad, fs->lon_rad / kDeg_rad)) {
      const Eigen::Vector3d dg(ref->dgn_mgal * kMgal_mps2, ref->dge_mgal * kMgal_mps2, ref->dg_mgal * kMgal_mps2);
      filter.add_gravity_reference({std::max(st.t_start_s, t_start), st.t_end_s}, dg,
                                   Eigen::Vector3d::Constant(config.reference_sigma_mgal * kMgal_mps2));
      res.reference_used = true;
    }
  }

  res.times.alignment_s = lap();

  // Forward pass.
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
    if (i % every == 0) report("filter", 0.8 * static_cast<double>(i - first) / static_cast<double>(n - first));
  }
  res.imu_samples = n - first;
  res.start_s = t_start;
  res.end_s = imu.back().time_s;

  res.times.filter_s = lap();

  // Smoother.
  report("smoother", 0.8);
  std::vector<SmoothedEpoch> epochs;
  epochs.reserve(static_cast<std::size_t>((res.end_s - res.start_s) * config.covariance_rate_hz) + 16);
  // σ of the low-passed product from the smoothed cross-covariances
  // (lowpass_variance.hpp), anchored every L/12 (10 s at the default 120 s).
  std::vector<TimeInterval> parked;
  for (const StaticInterval& st : res.statics) parked.push_back({st.t_start_s, st.t_end_s});
  LowpassVariance lowpass_variance(res.start_s, res.end_s, config.filter_length_s, config.filter_length_s / 12.0,
                                   parked, config.hold_vertical_bias);
  SmootherObserver observer;
  if (!config.raw)
    observer = [&](const FilterEpoch& e, const ErrorMatrix& gain, const ErrorMatrix& p) {
      lowpass_variance.add_backward(e.time_s, e.nav.q_nb, gain, p);
    };
  filter.smooth([&](const FilterEpoch& e) {
    SmoothedEpoch s;
    s.nav = e.nav;
    s.dg_mps2 = e.aux.gravity_disturbance();
    s.sdg_mps2 = e.sigma.segment<3>(es::kDg);
    s.accel_bias_mps2 = e.aux.accel_bias_mps2;
    s.temp_c = temperature_at(imu, e.time_s);
    epochs.push_back(s);
  }, GravityFilter::Order::kForward, observer);
  res.statistics = filter.statistics();
  res.rejected = filter.rejected();

  res.times.smoother_s = lap();
  report("products", 0.95);
  const std::vector<LowpassSigmaSample> sigma = config.raw ? std::vector<LowpassSigmaSample>{} : lowpass_variance.result();
  res.products = build_products(epochs, res.statics, config, sigma);
  res.epochs = std::move(epochs);
  res.times.products_s = lap();
  report("done", 1.0);
  return res;
}

nlohmann::json process_report(const ProcessResult& r, const ProcessingConfig& config) {
  const auto& st = r.statistics;
  nlohmann::json rejected = nlohmann::json::array();
  for (const auto& x : r.rejected)
    rejected.push_back({{"time_s", x.time_s}, {"kind", static_cast<int>(x.kind)}, {"chi2", x.chi2},
                        {"innovation", {x.innovation.x(), x.innovation.y(), x.innovation.z()}}});
  nlohmann::json statics = nlohmann::json::array();
  for (const auto& s : r.statics) statics.push_back({{"t_start_s", s.t_start_s}, {"t_end_s", s.t_end_s}});
  return {{"config", to_json(config)},
          {"alignment", r.alignment},
          {"imu_rate_hz", r.imu_rate_hz},
          {"imu_samples", r.imu_samples},
          {"gnss_fixes", r.gnss_fixes},
          {"start_s", r.start_s},
          {"end_s", r.end_s},
          {"static_periods", statics},
          {"filter",
           {{"covariance_epochs", st.covariance_epochs}, {"position_updates", st.position_updates},
            {"velocity_updates", st.velocity_updates}, {"zupt_updates", st.zupt_updates},
            {"split_samples", st.split_samples}, {"rejected", st.rejected},
            {"stored_epochs", st.stored_epochs}, {"spilled_epochs", st.spilled_epochs}}},
          {"gate_recoveries", st.gate_recoveries},
          {"times_s",
           {{"alignment", r.times.alignment_s}, {"filter", r.times.filter_s},
            {"smoother", r.times.smoother_s}, {"products", r.times.products_s}}},
          {"rejected_measurements", rejected},
          {"closure", to_json(r.products.closure)},
          {"lines", to_json(r.products.lines)["lines"]}};
}

void write_process_outputs(const ProcessResult& r, const ProcessingConfig& config, const std::string& dir,
                           const nlohmann::json& report_extra) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create directory: " + ec.message());
  write_gravity_csv(r.products.rows, dir + "/gravity.csv");
  auto write_json = [&](const std::string& name, const nlohmann::json& j) {
    std::ofstream out(dir + "/" + name);
    out << j.dump(2) << "\n";
    if (!out) throw InputError(dir + "/" + name + ": write failed");
  };
  write_json("closure.json", to_json(r.products.closure));
  write_json("lines.json", to_json(r.products.lines));
  nlohmann::json report = process_report(r, config);
  for (const auto& [key, value] : report_extra.items()) report[key] = value;
  write_json("report.json", report);
}

std::string process_summary(const ProcessResult& r, const ProcessingConfig& config) {
  std::ostringstream os;
  os << std::fixed;
  const auto& st = r.statistics;
  os << "processed " << std::setprecision(2) << (r.end_s - r.start_s) / 3600.0 << " h: " << r.imu_samples
     << " IMU samples at " << std::setprecision(0) << r.imu_rate_hz << " Hz, " << r.gnss_fixes
     << " GNSS fixes\n";
  os << "alignment: " << r.alignment << "\n";
  os << "updates: " << st.position_updates << " position, " << st.velocity_updates << " velocity, "
     << st.zupt_updates << " zero-velocity; " << st.rejected << " rejected by the gate\n";
  os << "time: filter " << std::setprecision(1) << r.times.filter_s << " s, smoother " << r.times.smoother_s
     << " s, products " << r.times.products_s << " s\n";
  os << "static periods: " << r.statics.size() << "; lines: " << r.products.lines.size()
     << "; filter length " << std::setprecision(0) << config.filter_length_s << " s\n";
  for (const auto& l : r.products.lines)
    os << "  " << std::left << std::setw(4) << l.id << std::right << std::setprecision(1) << std::setw(7)
       << l.length_km << " km  heading " << std::setw(5) << l.heading_deg << "  h " << std::setw(6)
       << l.mean_h_m << " m  dgd mean " << std::setprecision(2) << std::setw(8) << l.mean_mgal.z()
       << " rms " << std::setw(7) << l.rms_mgal.z() << "  sigma " << std::setw(5) << l.mean_sigma_mgal.z()
       << " mGal\n";
  const Closure& c = r.products.closure;
  if (c.valid)
    os << "closure: " << std::setprecision(2) << c.closure_mgal << " mGal over " << c.duration_h
       << " h, drift " << std::setprecision(3) << c.drift_mgal_per_h << " mGal/h"
       << (c.relative ? " (" + c.note + ")" : std::string()) << "\n";
  else
    os << "closure: not available (" << c.note << ")\n";
  return os.str();
}

}  // namespace strapgrav
