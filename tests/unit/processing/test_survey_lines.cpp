// Survey lines (issue 14): along the crew's plan every planned line is found
// with its name and the plan's extents; without a plan only the legs of the
// survey pattern are lines (no departure, approach or transit legs), ties
// included, with ids that small threshold changes do not move.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "engine/core/units.hpp"
#include "engine/processing/line_classification.hpp"
#include "engine/processing/line_passes.hpp"
#include "engine/processing/line_plan_matching.hpp"
#include "engine/simulation/simulator.hpp"
#include "engine/simulation/survey_pattern.hpp"
#include "tests/unit/test_support.hpp"

using namespace strapgrav;

namespace {

/// The truth of a simulated flight at 1 Hz (time relative to its start).
struct Track {
  std::vector<TrackSample> v;
  std::vector<TrackPosition> p;
};

Track track_of(const Simulation& sim) {
  Track t;
  for (double s = 0; s <= sim.path().duration_s; s += 1.0) {
    const TruthPoint x = sim.trajectory().at_rel(s);
    t.v.push_back({s, x.nav.vel_ned_mps.x(), x.nav.vel_ned_mps.y(), x.nav.vel_ned_mps.z()});
    t.p.push_back({x.nav.lat_rad / kDeg_rad, x.nav.lon_rad / kDeg_rad, x.nav.h_m});
  }
  return t;
}

/// The scenario's pattern as the crew's plan (what simulate writes as lines_plan.csv).
LinePlanConfig plan_of(const Scenario& s) {
  LinePlanConfig c;
  c.path = "pattern";
  for (const PatternLine& l : survey_pattern(s)) {
    PlannedLine p;
    p.name = l.plan_name;
    p.lat1_deg = l.a_lat_deg;
    p.lon1_deg = l.a_lon_deg;
    p.lat2_deg = l.b_lat_deg;
    p.lon2_deg = l.b_lon_deg;
    p.vertices_deg = {{p.lat1_deg, p.lon1_deg}, {p.lat2_deg, p.lon2_deg}};
    c.plan.lines.push_back(p);
  }
  return c;
}

/// A short flight at 1500 m on which every line, the first too, is flown level.
Scenario short_flight() {
  Scenario s;
  s.airport.static_pre_s = 60;
  s.airport.static_post_s = 60;
  s.pattern.lines = 3;
  s.pattern.length_km = 20;
  s.pattern.spacing_km = 4;
  s.pattern.ties = 1;
  s.pattern.start_lat_deg = 50.02;
  s.pattern.start_lon_deg = 10.02;
  s.pattern.altitude_m = 1500;
  s.pattern.tie_altitude_m = 1800;  // ties flown higher, as the default scenario does
  s.gravity.enabled = false;
  return make_ideal(s);
}

Scenario data_scenario(const char* name) {
  Scenario s = read_scenario_file(std::string(STRAPGRAV_SOURCE_DIR) + "/tests/data/" + name);
  s.gravity.enabled = false;
  return make_ideal(s);
}

/// Is the truth at the line's height over the whole flown line (not still
/// climbing)? Turbulence moves the height by a few tens of metres.
bool flown_level(const Track& t, const FlownLine& l) {
  for (std::size_t i = 0; i < t.v.size(); ++i)
    if (t.v[i].time_s >= l.t_start_s && t.v[i].time_s <= l.t_end_s && std::abs(t.p[i].h_m - l.altitude_m) > 60.0)
      return false;
  return true;
}

const DetectedLine* find(const std::vector<DetectedLine>& lines, const std::string& id) {
  for (const DetectedLine& l : lines)
    if (l.id == id) return &l;
  return nullptr;
}

/// Along the plan: every flown line by its plan name, nothing else; where
/// the truth is level over the whole line its extents are the plan's to
/// within 2 s (one 1-Hz sample, ≈ 180 m at 90 m/s).
void expect_plan_found(const Scenario& s) {
  const Simulation sim(s);
  const Track t = track_of(sim);
  const PlanMatch m = match_line_plan(plan_of(s), t.v, t.p, LineDetectionConfig{});
  EXPECT_TRUE(m.not_flown.empty()) << s.name << ": " << m.not_flown.size() << " not flown";
  EXPECT_EQ(m.lines.size(), sim.path().lines.size()) << s.name;
  for (const FlownLine& fl : sim.path().lines) {
    const DetectedLine* d = find(m.lines, fl.plan_name);
    ASSERT_NE(d, nullptr) << s.name << ": " << fl.plan_name;
    EXPECT_NEAR(t.v[d->last].time_s, fl.t_end_s, 2.0) << fl.plan_name;
    if (flown_level(t, fl)) {
      EXPECT_NEAR(t.v[d->first].time_s, fl.t_start_s, 2.0) << fl.plan_name;
      EXPECT_GT(d->coverage, 0.98) << fl.plan_name;
    } else {  // the first line of a short transit is flown while still climbing
      EXPECT_GE(t.v[d->first].time_s, fl.t_start_s - 2.0) << fl.plan_name;
    }
    for (std::size_t i = d->first; i <= d->last; ++i)
      ASSERT_NEAR(t.p[i].h_m, fl.altitude_m, 100.0) << fl.plan_name << " at " << t.v[i].time_s;
  }
}

/// Without a plan: every line flown level found, with the plan's name,
/// spanning the line (plus at most its run-in and run-out); no other lines.
void expect_detected(const Scenario& s, const LineDetectionConfig& c = {}) {
  const Simulation sim(s);
  const Track t = track_of(sim);
  const std::vector<DetectedLine> lines = classify_lines(detect_lines(t.v, c), t.v, t.p, c);
  const double run_s = s.pattern.run_in_km * 1000.0 / s.aircraft.speed_mps + 10.0;
  std::size_t level = 0;
  for (const FlownLine& fl : sim.path().lines) {
    if (!flown_level(t, fl)) continue;
    ++level;
    const DetectedLine* d = find(lines, fl.plan_name);
    ASSERT_NE(d, nullptr) << s.name << ": " << fl.plan_name;
    EXPECT_LT(t.v[d->first].time_s, fl.t_start_s + 30.0) << fl.plan_name;
    EXPECT_GT(t.v[d->first].time_s, fl.t_start_s - run_s) << fl.plan_name;
    EXPECT_GT(t.v[d->last].time_s, fl.t_end_s - 30.0) << fl.plan_name;
    EXPECT_LT(t.v[d->last].time_s, fl.t_end_s + run_s) << fl.plan_name;
  }
  EXPECT_GE(level, sim.path().lines.size() - 1) << s.name;
  // Every line is one of the flown ones (no departure, approach or transit
  // leg), with its name: the first line, partly climbing, may be found too.
  for (const DetectedLine& d : lines) {
    bool flown = false;
    for (const FlownLine& fl : sim.path().lines)
      flown = flown || (fl.plan_name == d.id && t.v[d.first].time_s > fl.t_start_s - run_s &&
                        t.v[d.last].time_s < fl.t_end_s + run_s);
    EXPECT_TRUE(flown) << s.name << ": " << d.id << " at " << t.v[d.first].time_s << "-" << t.v[d.last].time_s
                       << " s, h " << t.p[d.first].h_m << " m is no flown line";
  }
}

/// One leg of a synthetic flight: track, duration, height at its start and
/// end; `turn` is the side of the turn onto it (+1 right, −1 left) at 3°/s.
struct SyntheticLeg {
  double track_deg, duration_s, h0_m, h1_m;
  int turn;
};

/// A synthetic flight at 90 m/s, 1 Hz, from (50°, 10°).
Track synthetic_flight(const std::vector<SyntheticLeg>& legs) {
  Track t;
  double lat = 50.0, lon = 10.0, chi = legs.front().track_deg, h = legs.front().h0_m, time = 0.0;
  auto step = [&](double vd) {
    const double vn = 90.0 * std::cos(chi * kDeg_rad), ve = 90.0 * std::sin(chi * kDeg_rad);
    t.v.push_back({time, vn, ve, vd});
    t.p.push_back({lat, lon, h});
    lat += vn / 111195.0;
    lon += ve / (111195.0 * std::cos(lat * kDeg_rad));
    h -= vd;
    time += 1.0;
  };
  for (const SyntheticLeg& l : legs) {
    while (std::abs(std::remainder(l.track_deg - chi, 360.0)) > 1.5) {
      chi += 3.0 * l.turn;
      step(0.0);
    }
    chi = l.track_deg;
    for (int i = 0; i < static_cast<int>(l.duration_s); ++i) step((l.h0_m - l.h1_m) / l.duration_s);
  }
  return t;
}

}  // namespace

// The case: a straight, level 900-m leg parallel to the lines after
// the last descent (the approach) and one before the first climb (the
// departure) are not lines; the lines and the tie flown between them, the
// tie 300 m higher, are.
TEST(SurveyLines, ParallelApproachAndDepartureLegsAreNotLines) {
  const Track t = synthetic_flight({{0, 300, 900, 900, 1},       // departure leg, level at 900 m
                                    {0, 420, 900, 3000, 1},      // climb
                                    {90, 150, 3000, 3000, 1},    // short transit (too short for the detector)
                                    {0, 600, 3000, 3000, -1},    // line
                                    {180, 600, 3000, 3000, 1},   // line
                                    {0, 600, 3000, 3000, -1},    // line
                                    {90, 300, 3300, 3300, 1},    // tie, flown higher
                                    {180, 420, 3300, 900, 1},    // descent
                                    {180, 400, 900, 900, 1}});   // approach leg, level at 900 m
  const LineDetectionConfig c;
  const std::vector<DetectedLine> legs = detect_lines(t.v, c);
  ASSERT_GE(legs.size(), 6u);  // the detector alone takes the departure and approach legs too
  const std::vector<DetectedLine> lines = classify_lines(legs, t.v, t.p, c);
  std::vector<std::string> ids;
  for (const DetectedLine& l : lines) {
    ids.push_back(l.id);
    EXPECT_GT(t.p[l.first].h_m, 2900.0) << l.id;
  }
  // Lines west to east: the first (north), the second 3.4 km east (south), the third.
  EXPECT_EQ(ids, (std::vector<std::string>{"L101", "L102", "L103", "T1"}));
  LineDetectionConfig loose;
  loose.max_height_drop_m = 5000.0;  // the departure/approach rule off: the 900-m legs come back
  EXPECT_GT(classify_lines(legs, t.v, t.p, loose).size(), lines.size());
}

TEST(SurveyLines, PlanNamesEveryLineOfTheSimulatedFlights) {
  expect_plan_found(short_flight());
  expect_plan_found(data_scenario("short_survey.json"));  // its first line partly climbing
  expect_plan_found(data_scenario("survey_6h.json"));     // 12 lines, 3 ties, a 900-m approach leg
}

TEST(SurveyLines, WithoutAPlanOnlyTheSurveyLegsAreLines) {
  expect_detected(short_flight());
  expect_detected(data_scenario("short_survey.json"));
  // The 6-h flight: a straight, level 900-m approach leg and transits between
  // the ties 8° off the lines; the 10-h one: a transit 4 km beside the first
  // tie, 4° off its direction.
  expect_detected(data_scenario("survey_6h.json"));
  expect_detected(data_scenario("survey_10h.json"));
}

TEST(SurveyLines, IdsAreStableUnderSmallThresholdChanges) {
  const Scenario s = data_scenario("survey_6h.json");
  const Simulation sim(s);
  const Track t = track_of(sim);
  auto ids = [&](const LineDetectionConfig& c) {
    std::map<std::string, double> mid;  // id → mid time
    for (const DetectedLine& l : classify_lines(detect_lines(t.v, c), t.v, t.p, c))
      mid[l.id] = 0.5 * (t.v[l.first].time_s + t.v[l.last].time_s);
    return mid;
  };
  const auto base = ids(LineDetectionConfig{});
  ASSERT_EQ(base.size(), 15u);
  std::vector<LineDetectionConfig> variants(8);
  variants[0].min_duration_s = 90;
  variants[1].min_duration_s = 200;
  variants[2].trim_s = 25;
  variants[3].max_track_rate_deg_s = 0.2;
  variants[4].window_s = 60;
  variants[5].max_axis_dev_deg = 2;
  variants[6].max_height_drop_m = 200;
  variants[7].min_length_fraction = 0.2;
  for (std::size_t k = 0; k < variants.size(); ++k) {
    const auto v = ids(variants[k]);
    ASSERT_EQ(v.size(), base.size()) << "variant " << k;
    for (const auto& [id, t_mid] : base) {
      ASSERT_EQ(v.count(id), 1u) << "variant " << k << ": " << id;
      EXPECT_NEAR(v.at(id), t_mid, 120.0) << "variant " << k << ": " << id;
    }
  }
}

TEST(SurveyLines, TimeWindowsAndLinesNotFlown) {
  const Scenario s = short_flight();
  const Simulation sim(s);
  const Track t = track_of(sim);
  LinePlanConfig c;
  c.plan.form = LinePlanForm::kTimeWindows;
  for (const FlownLine& fl : sim.path().lines) {
    PlannedLine p;
    p.name = "W" + fl.id;
    p.start_s = fl.t_start_s;
    p.end_s = fl.t_end_s;
    c.plan.lines.push_back(p);
  }
  PlannedLine later;  // after the flight
  later.name = "late";
  later.start_s = sim.path().duration_s + 100.0;
  later.end_s = later.start_s + 300.0;
  c.plan.lines.push_back(later);
  const PlanMatch m = match_line_plan(c, t.v, t.p, LineDetectionConfig{});
  ASSERT_EQ(m.lines.size(), sim.path().lines.size());
  for (std::size_t k = 0; k < m.lines.size(); ++k) {
    EXPECT_EQ(m.lines[k].id, c.plan.lines[k].name);
    EXPECT_NEAR(t.v[m.lines[k].first].time_s, c.plan.lines[k].start_s, 1.0);
    EXPECT_NEAR(t.v[m.lines[k].last].time_s, c.plan.lines[k].end_s, 1.0);
  }
  EXPECT_EQ(m.not_flown, std::vector<std::string>{"late"});

  // An end-point plan with a line elsewhere: reported, the others found.
  LinePlanConfig e = plan_of(s);
  PlannedLine away = e.plan.lines.front();
  away.name = "away";
  away.lat1_deg += 1.0;
  away.lat2_deg += 1.0;
  e.plan.lines.push_back(away);
  const PlanMatch me = match_line_plan(e, t.v, t.p, LineDetectionConfig{});
  EXPECT_EQ(me.lines.size(), sim.path().lines.size());
  EXPECT_EQ(me.not_flown, std::vector<std::string>{"away"});
  // A line planned across the flown ones (90° off) is not flown along them.
  e.plan.lines.back().lat1_deg = e.plan.lines.front().lat1_deg + 0.05;
  e.plan.lines.back().lat2_deg = e.plan.lines.back().lat1_deg;
  e.plan.lines.back().lon1_deg = 9.9;
  e.plan.lines.back().lon2_deg = 10.3;
  EXPECT_EQ(match_line_plan(e, t.v, t.p, LineDetectionConfig{}).not_flown, std::vector<std::string>{"away"});
}

TEST(SurveyLines, PiecesOfAPassMergeAndLaterPassesAreNumbered) {
  std::vector<TrackSample> tr;
  for (int i = 0; i < 400; ++i) tr.push_back({static_cast<double>(i), 90.0, 0.0, 0.0});
  std::vector<DetectedLine> pieces{{"A", 0, 50, 0.0}, {"A", 80, 120, 2.0}, {"A", 130, 160, 180.0},
                                   {"B", 170, 200, 90.0}, {"A", 300, 350, 0.0}};
  std::vector<DetectedLine> p = merge_pieces(pieces, tr, 60.0);
  ASSERT_EQ(p.size(), 4u);  // the first two merge; the reverse one does not
  EXPECT_EQ(p[0].first, 0u);
  EXPECT_EQ(p[0].last, 120u);
  number_passes(p);
  EXPECT_EQ(p[0].id, "A");
  EXPECT_EQ(p[1].id, "A.2");
  EXPECT_EQ(p[2].id, "B");
  EXPECT_EQ(p[3].id, "A.3");
  EXPECT_EQ(merge_pieces(pieces, tr, 10.0).size(), 5u);  // a 30-s break is two pieces at 10 s
}

TEST(SurveyLines, ACrookedPlannedLineIsRefused) {
  LinePlan p;
  p.path = "plan.json";
  PlannedLine l;
  l.name = "P1";
  l.where = "plan.json: features[0]";
  l.vertices_deg = {{50.0, 10.0}, {50.1, 10.01}, {50.2, 10.0}};  // 700 m off in the middle
  l.lat1_deg = 50.0;
  l.lon1_deg = 10.0;
  l.lat2_deg = 50.2;
  l.lon2_deg = 10.0;
  p.lines.push_back(l);
  const std::string e = test::error_of([&] { check_line_plan_geometry(p, 200.0); });
  EXPECT_NE(e.find("plan.json: features[0].geometry.coordinates[1]: 7"), std::string::npos) << e;
  EXPECT_NO_THROW(check_line_plan_geometry(p, 1000.0));
}
