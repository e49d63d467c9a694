#include "engine/sensors/gnss_error_model.hpp"

#include <cmath>
#include <string>

#include "engine/earth/earth.hpp"

namespace strapgrav {

namespace {

/// Upper limit of rate_hz.
constexpr double kMaxRate_hz = 100.0;

/// Salt of the GNSS generator's random streams (detail::stream_seed).
constexpr std::uint64_t kGnssStreamSalt = 0x6a55ULL;

/// A vector key: one number for all axes or [n, e, d] (≥ min).
Eigen::Vector3d vec3_or(JsonObject& o, const std::string& key, const Eigen::Vector3d& def,
                        double min) {
  const std::array<double, 3> v = o.triple_or(key, {def.x(), def.y(), def.z()}, min, "n, e, d");
  return {v[0], v[1], v[2]};
}

nlohmann::json vec3_json(const Eigen::Vector3d& v) {
  return nlohmann::json::array({v.x(), v.y(), v.z()});
}

}  // namespace

GnssErrorSpec gnss_error_spec_from_json(JsonObject& o) {
  GnssErrorSpec s;
  s.rate_hz = o.number_or("rate_hz", s.rate_hz, 1e-3, kMaxRate_hz);
  s.white_pos_m = vec3_or(o, "white_pos_m", s.white_pos_m, 0.0);
  s.white_vel_mps = vec3_or(o, "white_vel_mps", s.white_vel_mps, 0.0);
  s.corr_pos_m = vec3_or(o, "corr_pos_m", s.corr_pos_m, 0.0);
  s.corr_time_s = o.number_or("corr_time_s", s.corr_time_s, 1e-3, 1e9);
  if (o.has("outages")) {
    for (auto& e : o.objects("outages")) {
      GnssOutage g{};
      g.start_s = e.number("start_s");
      g.duration_s = e.number("duration_s", 0.0);
      if (!(g.duration_s > 0.0)) e.fail("duration_s", "must be > 0");
      e.finish();
      s.outages.push_back(g);
    }
  }
  s.ideal = o.boolean_or("ideal", s.ideal);
  s.outlier_prob = o.number_or("outlier_prob", s.outlier_prob, 0.0, 1.0);
  s.outlier_m = o.number_or("outlier_m", s.outlier_m, 0.0, 1e5);
  o.finish();
  return s;
}

nlohmann::json to_json(const GnssErrorSpec& s) {
  nlohmann::json outages = nlohmann::json::array();
  for (const auto& g : s.outages) outages.push_back({{"start_s", g.start_s}, {"duration_s", g.duration_s}});
  return {{"rate_hz", s.rate_hz},           {"white_pos_m", vec3_json(s.white_pos_m)},
          {"white_vel_mps", vec3_json(s.white_vel_mps)},
          {"corr_pos_m", vec3_json(s.corr_pos_m)},
          {"corr_time_s", s.corr_time_s},   {"outages", outages},
          {"ideal", s.ideal},               {"outlier_prob", s.outlier_prob},
          {"outlier_m", s.outlier_m}};
}

GnssErrorGenerator::GnssErrorGenerator(const GnssErrorSpec& s, std::uint64_t seed) : spec_(s) {
  if (!(spec_.rate_hz > 0.0)) throw InputError("gnss.rate_hz: must be > 0");
  if (!(spec_.corr_time_s > 0.0)) throw InputError("gnss.corr_time_s: must be > 0");
  if (spec_.white_pos_m.minCoeff() < 0.0 || spec_.white_vel_mps.minCoeff() < 0.0 ||
      spec_.corr_pos_m.minCoeff() < 0.0)
    throw InputError("gnss: noise sigmas must be >= 0");
  if (!(spec_.outlier_prob >= 0.0 && spec_.outlier_prob <= 1.0))
    throw InputError("gnss.outlier_prob: must be in [0, 1]");
  for (std::size_t i = 0; i < spec_.outages.size(); ++i)
    if (!(spec_.outages[i].duration_s > 0.0))
      throw InputError("gnss.outages[" + std::to_string(i) + "].duration_s: must be > 0");
  white_pos_rng_.eng.seed(detail::stream_seed(seed, 0, kGnssStreamSalt));
  corr_rng_.eng.seed(detail::stream_seed(seed, 1, kGnssStreamSalt));
  vel_rng_.eng.seed(detail::stream_seed(seed, 2, kGnssStreamSalt));
  outlier_rng_.eng.seed(detail::stream_seed(seed, 3, kGnssStreamSalt));
}

bool GnssErrorGenerator::in_outage(double t_rel_s) const {
  for (const auto& g : spec_.outages)
    if (t_rel_s >= g.start_s && t_rel_s < g.start_s + g.duration_s) return true;
  return false;
}

GnssFix GnssErrorGenerator::apply(const GnssFix& truth) {
  GnssFix out = truth;
  last_outlier_ = false;
  last_error_.setZero();
  if (spec_.ideal) {
    out.sigma_pos_ned_m.setConstant(kIdealGnssSigmaPos_m);
    out.sigma_vel_ned_mps.setConstant(truth.has_velocity() ? kIdealGnssSigmaVel_mps : kNaN);
    return out;
  }
  // First-order Gauss–Markov, exact over any spacing Δt:
  // x ← φx + σ√(1 − φ²)·n, φ = e^{−Δt/τ}; stationary start.
  if (!started_) {
    for (int k = 0; k < 3; ++k) corr_[k] = spec_.corr_pos_m[k] * corr_rng_.next();
    started_ = true;
  } else {
    const double dt_s = std::abs(truth.time_s - last_time_s_);
    const double phi = std::exp(-dt_s / spec_.corr_time_s);
    const double drive = std::sqrt(-std::expm1(-2.0 * dt_s / spec_.corr_time_s));
    for (int k = 0; k < 3; ++k)
      corr_[k] = phi * corr_[k] + spec_.corr_pos_m[k] * drive * corr_rng_.next();
  }
  last_time_s_ = truth.time_s;

  Eigen::Vector3d e = corr_;
  for (int k = 0; k < 3; ++k) e[k] += spec_.white_pos_m[k] * white_pos_rng_.next();

  // Outlier: always draw (probability and a uniform direction on the sphere).
  const double u = outlier_rng_.uniform();
  Eigen::Vector3d dir(outlier_rng_.next(), outlier_rng_.next(), outlier_rng_.next());
  if (u < spec_.outlier_prob && spec_.outlier_m > 0.0) {
    const double n = dir.norm();
    if (n > 0.0) {
      e += dir * (spec_.outlier_m / n);
      last_outlier_ = true;
    }
  }
  last_error_ = e;

  const earth::Radii r = earth::radii(truth.lat_rad);
  out.lat_rad = truth.lat_rad + e.x() / (r.meridian_m + truth.h_m);
  out.lon_rad = truth.lon_rad + e.y() / ((r.prime_vertical_m + truth.h_m) * std::cos(truth.lat_rad));
  out.h_m = truth.h_m - e.z();

  Eigen::Vector3d ev;
  for (int k = 0; k < 3; ++k) ev[k] = spec_.white_vel_mps[k] * vel_rng_.next();
  // Sigmas, floored at the ideal values so that a noise-free spec still
  // gives a regular measurement covariance.
  out.sigma_pos_ned_m = (spec_.white_pos_m.cwiseAbs2() + spec_.corr_pos_m.cwiseAbs2())
                            .cwiseSqrt()
                            .cwiseMax(kIdealGnssSigmaPos_m);
  if (truth.has_velocity()) {
    out.vel_ned_mps = truth.vel_ned_mps + ev;
    out.sigma_vel_ned_mps = spec_.white_vel_mps.cwiseMax(kIdealGnssSigmaVel_mps);
  } else {
    out.sigma_vel_ned_mps.setConstant(kNaN);
  }
  return out;
}

}  // namespace strapgrav
