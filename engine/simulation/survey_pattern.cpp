#include "engine/simulation/survey_pattern.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "engine/core/units.hpp"
#include "engine/earth/earth.hpp"
#include "engine/formats/line_plan.hpp"

namespace strapgrav {

namespace {

/// "L3", "T1": the scenario's id of a line or tie line.
std::string line_id(char kind, int n) {
  std::string id(1, kind);
  id += std::to_string(n);
  return id;
}

/// Line 1's heading is the forward direction of the line axis: within
/// [−67.5°, 112.5°) of north (processing/line_classification.hpp
/// forward_axis_deg; the simulator may not include processing).
bool heading_is_forward(double heading_deg) {
  double h = std::fmod(heading_deg, 360.0);
  if (h < 0.0) h += 360.0;
  return h < 112.5 || h >= 292.5;
}

void set_geodetic(PatternLine& l, const PatternFrame& f) {
  l.a_lat_deg = (f.lat0_rad + l.a_n_m / f.rn_m) / kDeg_rad;
  l.a_lon_deg = (f.lon0_rad + l.a_e_m / f.re_m) / kDeg_rad;
  l.b_lat_deg = (f.lat0_rad + l.b_n_m / f.rn_m) / kDeg_rad;
  l.b_lon_deg = (f.lon0_rad + l.b_e_m / f.re_m) / kDeg_rad;
}

}  // namespace

PatternFrame pattern_frame(const Scenario& s) {
  const auto& ap = s.airport;
  PatternFrame f;
  f.lat0_rad = ap.lat_deg * kDeg_rad;
  f.lon0_rad = ap.lon_deg * kDeg_rad;
  const auto r = earth::radii(f.lat0_rad);
  f.rn_m = r.meridian_m + ap.ground_h_m;
  f.re_m = (r.prime_vertical_m + ap.ground_h_m) * std::cos(f.lat0_rad);
  return f;
}

std::vector<PatternLine> survey_pattern(const Scenario& s) {
  const PatternFrame f = pattern_frame(s);
  const auto& p = s.pattern;
  const double lh = p.heading_deg * kDeg_rad;
  const double n1 = (p.start_lat_deg * kDeg_rad - f.lat0_rad) * f.rn_m;
  const double e1 = (p.start_lon_deg * kDeg_rad - f.lon0_rad) * f.re_m;
  const double len = p.length_km * 1000.0;
  const double sp = p.spacing_km * 1000.0;
  const double along_n = std::cos(lh), along_e = std::sin(lh);
  const double right_n = -std::sin(lh), right_e = std::cos(lh);
  const bool forward = heading_is_forward(p.heading_deg);
  std::vector<PatternLine> out;
  for (int i = 1; i <= p.lines; ++i) {
    PatternLine l;
    l.id = line_id('L', i);
    l.plan_name = line_id('L', 100 + (forward ? i : p.lines + 1 - i));
    l.number = i;
    const double off = (i - 1) * sp;
    l.a_n_m = n1 + off * right_n;
    l.a_e_m = e1 + off * right_e;
    l.b_n_m = l.a_n_m + len * along_n;
    l.b_e_m = l.a_e_m + len * along_e;
    if ((i - 1) % 2 != 0) {  // alternating direction
      std::swap(l.a_n_m, l.b_n_m);
      std::swap(l.a_e_m, l.b_e_m);
    }
    l.altitude_m = i - 1 < static_cast<int>(p.line_altitudes_m.size())
                       ? p.line_altitudes_m[static_cast<std::size_t>(i - 1)]
                       : p.altitude_m;
    set_geodetic(l, f);
    out.push_back(l);
  }
  for (int j = 0; j < p.ties; ++j) {
    PatternLine l;
    l.id = line_id('T', j + 1);
    l.plan_name = line_id('T', forward ? j + 1 : p.ties - j);
    l.tie = true;
    l.number = j + 1;
    const double d = 0.5 * len + (j - 0.5 * (p.ties - 1)) * p.tie_spacing_km * 1000.0;
    const double dd = std::clamp(d, 0.0, len);
    const double w = (p.lines - 1) * sp;
    l.a_n_m = n1 + dd * along_n - 1500.0 * right_n;
    l.a_e_m = e1 + dd * along_e - 1500.0 * right_e;
    l.b_n_m = l.a_n_m + (w + 3000.0) * right_n;
    l.b_e_m = l.a_e_m + (w + 3000.0) * right_e;
    if (j % 2 == 1) {
      std::swap(l.a_n_m, l.b_n_m);
      std::swap(l.a_e_m, l.b_e_m);
    }
    l.altitude_m = p.tie_altitude_m;
    set_geodetic(l, f);
    out.push_back(l);
  }
  return out;
}

void write_pattern_plan(const Scenario& s, const std::string& path) {
  std::vector<PlannedLine> plan;
  for (const PatternLine& l : survey_pattern(s)) {
    PlannedLine p;
    p.name = l.plan_name;
    p.lat1_deg = l.a_lat_deg;
    p.lon1_deg = l.a_lon_deg;
    p.lat2_deg = l.b_lat_deg;
    p.lon2_deg = l.b_lon_deg;
    plan.push_back(p);
  }
  write_line_plan_csv(plan, path);
}

}  // namespace strapgrav
