#include "engine/simulation/flight_path.hpp"
#include "engine/core/units.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "engine/earth/earth.hpp"
#include "engine/formats/json_reader.hpp"
#include "engine/simulation/survey_pattern.hpp"

namespace strapgrav {

namespace {

/// Wraps an angle to (−π, π].
double wrap_pi(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a < 0) a += 2.0 * M_PI;
  return a - M_PI;
}

/// A point in a local flat frame (north, east metres) around the airport,
/// used only for guidance (the flown path itself is integrated on the
/// ellipsoid).
struct Local {
  double n;
  double e;
};

/// The autopilot's state.
struct Aircraft {
  double lat = 0, lon = 0, h = 0;  // position
  double v = 0;                    // ground speed
  double chi = 0;                  // track angle (unwrapped)
  double chi_dot = 0;              // turn rate (lagged)
  double vd = 0;                   // down velocity (lagged)
  double air = 0;                  // 0 on the ground … 1 airborne (lagged)
  bool airborne = false;
};

/// What a guidance leg commands at one step.
struct Command {
  double v_mps;     // ground speed
  double chi_rad;   // track (absolute; compared through wrap)
  double h_m;       // height (air only)
  bool hold_track;  // keep the current track (stopped)
};

class Autopilot {
 public:
  explicit Autopilot(const Scenario& s) : s_(s) {
    const auto& ap = s.airport;
    const PatternFrame f = pattern_frame(s);
    lat0_ = f.lat0_rad;
    lon0_ = f.lon0_rad;
    rn_ = f.rn_m;
    re_ = f.re_m;
    ground_ = ap.ground_h_m + ap.imu_height_m;
    a_.lat = lat0_;
    a_.lon = lon0_;
    a_.h = ground_;
    a_.chi = ap.parking_heading_deg * kDeg_rad;
    path_.dt_s = kFlightPathStep_s;
    path_.lat0_rad = lat0_;
    path_.lon0_rad = lon0_;
  }

  FlightPath fly() {
    const auto& ap = s_.airport;
    const auto& ac = s_.aircraft;
    const double dt = kFlightPathStep_s;

    // Pre-flight static period.
    path_.static_pre = {0.0, ap.static_pre_s};
    hold(ap.static_pre_s);

    // Taxi out along the parking heading, then turn onto the runway.
    const double ph = ap.parking_heading_deg * kDeg_rad;
    const Local taxi_end{ap.taxi_m * std::cos(ph), ap.taxi_m * std::sin(ph)};
    ground_to(taxi_end, ap.taxi_speed_mps, false);
    const double rh = ap.runway_heading_deg * kDeg_rad;
    turn_on_ground(rh, ap.taxi_speed_mps);
    const Local threshold = here();
    stop_on_ground();
    hold(30.0);

    // Take-off roll, rotation, climb out on the runway heading.
    run([&](Command& c) {
      c = {ac.rotation_speed_mps + 5.0, rh, first_altitude(), false};
      if (!a_.airborne && a_.v >= ac.rotation_speed_mps) a_.airborne = true;
      return a_.airborne && a_.h > ground_ + 150.0;
    }, 600.0, "take-off");

    // Lines (alternating direction), then tie lines (survey_pattern.hpp).
    const auto& p = s_.pattern;
    const int last = p.last_line > 0 ? std::min(p.last_line, p.lines) : p.lines;
    bool first = true;
    for (const PatternLine& l : survey_pattern(s_)) {
      if (l.tie ? !p.fly_ties : (!p.fly_lines || l.number < p.first_line || l.number > last)) continue;
      fly_line(l, {l.a_n_m, l.a_e_m}, {l.b_n_m, l.b_e_m}, ac.speed_mps, first || l.tie);
      first = false;
    }

    // Return: final-approach fix 12 km before the threshold, 3° glide path,
    // flare, touch-down, roll-out, taxi back to the parking position.
    const double faf_dist = 12000.0;
    const Local rdir{std::cos(rh), std::sin(rh)};
    const Local faf{threshold.n - faf_dist * rdir.n, threshold.e - faf_dist * rdir.e};
    const double faf_alt = ground_ + 600.0;
    direct_to(faf, faf_alt, ac.transit_speed_mps, 3000.0, "return");
    const double land_speed = std::max(ac.rotation_speed_mps + 5.0, 0.55 * ac.speed_mps);
    run([&](Command& c) {
      const double at = along_track(threshold, rdir);
      const double xt = cross_track(threshold, rdir);
      const double glide = ground_ + std::max(0.0, -at) * std::tan(3.0 * kDeg_rad);
      const double h_cmd = at < -400.0 ? glide : ground_ - 2.0;  // flare below the ground
      c = {land_speed, rh - std::atan(xt / 800.0), h_cmd, false};
      return !a_.airborne;
    }, 1200.0, "landing");
    run([&](Command& c) {
      c = {0.0, rh, ground_, false};
      return a_.v <= ap.taxi_speed_mps;
    }, 300.0, "roll-out");
    ground_to({0.0, 0.0}, ap.taxi_speed_mps, true);
    stop_on_ground();

    path_.static_post = {t_, t_ + ap.static_post_s};
    hold(ap.static_post_s);
    (void)dt;
    path_.duration_s = t_;
    add_turbulence();
    return std::move(path_);
  }

 private:
  const Scenario& s_;
  Aircraft a_;
  FlightPath path_;
  double t_ = 0.0;
  double lat0_ = 0, lon0_ = 0, rn_ = 1, re_ = 1, ground_ = 0;
  std::vector<double> air_;  // airborne fraction per sample, for turbulence

  double first_altitude() const {
    const auto& p = s_.pattern;
    if (!p.fly_lines) return p.tie_altitude_m;
    if (p.first_line - 1 < static_cast<int>(p.line_altitudes_m.size()) && p.first_line >= 1)
      return p.line_altitudes_m[static_cast<std::size_t>(p.first_line - 1)];
    return p.altitude_m;
  }

  Local to_local(double lat, double lon) const { return {(lat - lat0_) * rn_, (lon - lon0_) * re_}; }
  Local here() const { return to_local(a_.lat, a_.lon); }
  double along_track(const Local& o, const Local& dir) const {
    const Local p = here();
    return (p.n - o.n) * dir.n + (p.e - o.e) * dir.e;
  }
  double cross_track(const Local& o, const Local& dir) const {
    const Local p = here();
    return -(p.n - o.n) * dir.e + (p.e - o.e) * dir.n;  // positive right of dir
  }

  /// Records the current state as one sample.
  void record() {
    const auto& ac = s_.aircraft;
    path_.dlat_rad.push_back(a_.lat - lat0_);
    path_.dlon_rad.push_back(a_.lon - lon0_);
    path_.h_m.push_back(a_.h);
    const double roll = a_.air * std::atan(a_.v * a_.chi_dot / kG0_mps2);
    const double gamma = a_.v > 1.0 ? std::atan2(-a_.vd, a_.v) : 0.0;
    path_.roll_rad.push_back(roll);
    path_.pitch_rad.push_back(a_.air * (gamma + ac.angle_of_attack_deg * kDeg_rad));
    path_.yaw_rad.push_back(a_.chi + a_.air * ac.crab_deg * kDeg_rad);
    air_.push_back(a_.air);
  }

  /// One autopilot step towards the command.
  void step(const Command& c) {
    const auto& ac = s_.aircraft;
    const double dt = kFlightPathStep_s;
    // Speed: first-order approach with an acceleration limit.
    const double amax = a_.airborne ? ac.accel_mps2 : std::max(ac.takeoff_accel_mps2, 1.0);
    const double vdot = std::clamp((c.v_mps - a_.v) / 4.0, -amax, amax);
    const double v_new = std::max(0.0, a_.v + vdot * dt);
    // Turn rate: proportional to the track error, limited by the bank angle
    // in the air and by a taxi radius on the ground; lagged like a roll.
    double rate_cmd = 0.0;
    if (!c.hold_track && a_.v > 0.3) {
      const double rmax = a_.airborne ? kG0_mps2 * std::tan(ac.bank_deg * kDeg_rad) / std::max(a_.v, 1.0)
                                      : std::min(0.25, a_.v / 25.0);
      rate_cmd = std::clamp(0.25 * wrap_pi(c.chi_rad - a_.chi), -rmax, rmax);
    }
    a_.chi_dot += (rate_cmd - a_.chi_dot) * (dt / ac.roll_time_s);
    // Vertical: climb-rate limited height hold, lagged.
    double vd_cmd = 0.0;
    if (a_.airborne) vd_cmd = -std::clamp((c.h_m - a_.h) / 15.0, -ac.climb_rate_mps, ac.climb_rate_mps);
    a_.vd += (vd_cmd - a_.vd) * (dt / ac.vertical_time_s);
    a_.air += ((a_.airborne ? 1.0 : 0.0) - a_.air) * (dt / 2.0);
    // Integrate the position on the ellipsoid (midpoint rule).
    const double vm = 0.5 * (a_.v + v_new);
    const double chi_m = a_.chi + 0.5 * a_.chi_dot * dt;
    const auto r = earth::radii(a_.lat);
    a_.lat += vm * std::cos(chi_m) * dt / (r.meridian_m + a_.h);
    a_.lon += vm * std::sin(chi_m) * dt / ((r.prime_vertical_m + a_.h) * std::cos(a_.lat));
    a_.h -= a_.vd * dt;
    a_.chi += a_.chi_dot * dt;
    a_.v = v_new;
    if (a_.airborne && a_.h <= ground_ && a_.vd >= 0.0) {  // touch-down
      a_.airborne = false;
      a_.h = ground_;
      a_.vd = 0.0;
    }
    if (!a_.airborne) {
      a_.h = ground_;
      a_.vd = 0.0;
    }
    t_ += dt;
    record();
  }

  /// Runs steps until `f` (which fills the command) says the leg is done.
  template <class F>
  void run(F&& f, double max_s, const char* what) {
    if (path_.h_m.empty()) record();
    const double t_end = t_ + max_s;
    Command c{};
    while (!f(c)) {
      if (t_ > t_end)
        throw InputError(std::string("scenario: the autopilot could not complete the ") + what +
                         " leg within " + std::to_string(static_cast<int>(max_s)) +
                         " s; check the pattern geometry, speeds and bank angle");
      step(c);
    }
  }

  void hold(double duration_s) {
    const double t_end = t_ + duration_s;
    run([&](Command& c) {
      c = {0.0, a_.chi, a_.h, true};
      return t_ >= t_end - 1e-9;
    }, duration_s + 1.0, "static");
  }

  void stop_on_ground() {
    run([&](Command& c) {
      c = {0.0, a_.chi, a_.h, true};
      if (a_.v < 0.02 && std::abs(a_.chi_dot) < 1e-4) {
        a_.v = 0.0;
        a_.chi_dot = 0.0;
        return true;
      }
      return false;
    }, 120.0, "stop");
  }

  void ground_to(const Local& target, double speed, bool stop) {
    run([&](Command& c) {
      const Local p = here();
      const double dn = target.n - p.n, de = target.e - p.e;
      const double dist = std::hypot(dn, de);
      const double brg = dist > 8.0 ? std::atan2(de, dn) : a_.chi;
      const double chi_cmd = a_.chi + wrap_pi(brg - a_.chi);
      const double v = stop ? std::min(speed, std::sqrt(2.0 * 0.4 * dist)) : speed;
      c = {v, chi_cmd, ground_, dist <= 8.0};
      return stop ? (dist < 1.0 || (dist < 8.0 && a_.v < 0.3)) : dist < 10.0;
    }, 3600.0, "taxi");
  }

  void turn_on_ground(double heading, double speed) {
    run([&](Command& c) {
      c = {speed, heading, ground_, false};
      return std::abs(wrap_pi(heading - a_.chi)) < 0.2 * kDeg_rad && std::abs(a_.chi_dot) < 1e-3;
    }, 600.0, "taxi turn");
  }

  void direct_to(const Local& target, double alt, double speed, double capture_m, const char* what) {
    run([&](Command& c) {
      const Local p = here();
      const double dn = target.n - p.n, de = target.e - p.e;
      c = {speed, std::atan2(de, dn), alt, false};
      return std::hypot(dn, de) < capture_m;
    }, 4.0 * 3600.0, what);
  }

  /// Flies one line from a to b with a run-in and a run-out, recording the
  /// times the aircraft passes a and b.
  void fly_line(const PatternLine& line, const Local& a, const Local& b, double speed, bool first) {
    const double alt = line.altitude_m;
    const double len = std::hypot(b.n - a.n, b.e - a.e);
    const Local dir{(b.n - a.n) / len, (b.e - a.e) / len};
    const double chi_line = std::atan2(dir.e, dir.n);
    const double run_in = s_.pattern.run_in_km * 1000.0;
    const double radius = speed * speed / (kG0_mps2 * std::tan(s_.aircraft.bank_deg * kDeg_rad));
    const double look = std::max(1500.0, 1.2 * radius);
    if (first) {
      const double back = run_in + 3.0 * radius;
      direct_to({a.n - back * dir.n, a.e - back * dir.e}, alt, s_.aircraft.transit_speed_mps,
                600.0, "transit");
    }
    double t_start = -1.0;
    double t_end = -1.0;
    run([&](Command& c) {
      const double at = along_track(a, dir);
      const double xt = cross_track(a, dir);
      c = {speed, chi_line - std::atan(xt / look), alt, false};
      if (t_start < 0 && at >= 0.0) t_start = t_;
      if (t_start >= 0 && t_end < 0 && at >= len) t_end = t_;
      return at >= len + run_in;
    }, 4.0 * 3600.0, "survey line");
    path_.lines.push_back({line.id, t_start, t_end, alt, line.plan_name});
  }

  /// Band-limited turbulence as sums of sinusoids with random phases and
  /// log-uniform frequencies, scaled by the airborne fraction and by height
  /// above ground (none on the ground, full from 300 m).
  void add_turbulence() {
    const auto& tu = s_.turbulence;
    std::mt19937_64 rng(static_cast<std::uint64_t>(s_.seed) * 7919ULL + 17ULL);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    const int nc = std::max(tu.components, 1);
    auto make = [&](double rms, int order) {
      // order 2: rms is of the second derivative (vertical acceleration).
      std::vector<std::array<double, 3>> comps;  // amplitude, omega, phase
      for (int k = 0; k < nc; ++k) {
        const double f = tu.band_lo_hz * std::pow(tu.band_hi_hz / tu.band_lo_hz, uni(rng));
        const double w = 2.0 * M_PI * f;
        const double amp = rms * std::sqrt(2.0 / nc) / std::pow(w, order);
        comps.push_back({amp, w, 2.0 * M_PI * uni(rng)});
      }
      return comps;
    };
    const auto ch = make(tu.vertical_accel_rms_mps2, 2);
    const auto cr = make(tu.roll_rms_deg * kDeg_rad, 0);
    const auto cp = make(tu.pitch_rms_deg * kDeg_rad, 0);
    const auto cy = make(tu.yaw_rms_deg * kDeg_rad, 0);
    auto sum = [](const std::vector<std::array<double, 3>>& cs, double t) {
      double s = 0.0;
      for (const auto& c : cs) s += c[0] * std::sin(c[1] * t + c[2]);
      return s;
    };
    for (std::size_t i = 0; i < path_.h_m.size(); ++i) {
      const double t = static_cast<double>(i) * kFlightPathStep_s;
      const double agl = path_.h_m[i] - ground_;
      const double x = std::clamp(agl / 300.0, 0.0, 1.0);
      const double env = air_[i] * x * x * (3.0 - 2.0 * x);
      if (env <= 0.0) continue;
      path_.h_m[i] += env * sum(ch, t);
      path_.roll_rad[i] += env * sum(cr, t);
      path_.pitch_rad[i] += env * sum(cp, t);
      path_.yaw_rad[i] += env * sum(cy, t);
    }
  }
};

}  // namespace

FlightPath generate_flight_path(const Scenario& s) { return Autopilot(s).fly(); }

}  // namespace strapgrav
