#include "engine/processing/line_classification.hpp"

#include <GeographicLib/LocalCartesian.hpp>
#include <algorithm>
#include <cmath>

#include "engine/core/units.hpp"
#include "engine/processing/line_passes.hpp"

namespace strapgrav {

namespace {

/// |a − b| modulo `period`, in [0, period/2].
double angle_distance(double a_deg, double b_deg, double period_deg) {
  return std::abs(std::remainder(a_deg - b_deg, period_deg));
}

/// A candidate leg with what the classification looks at.
struct Leg {
  DetectedLine line;
  double duration_s = 0.0;
  double axis_deg = 0.0;  ///< track modulo 180
  double h_m = 0.0;       ///< mean height
  bool tie = false;       ///< of the cross axis
  double position_m = 0.0;
};

/// The pattern's orientation modulo 90°: the one that holds the most leg
/// time within the tolerance, refined as the time-weighted circular mean of
/// the legs it holds (angles ×4: period 90°).
double pattern_axis_deg(const std::vector<Leg>& legs, double tol_deg) {
  double best = -1.0, best_axis = 0.0;
  for (const Leg& c : legs) {
    double sum = 0.0;
    for (const Leg& l : legs)
      if (angle_distance(l.axis_deg, c.axis_deg, 90.0) <= tol_deg) sum += l.duration_s;
    if (sum > best) {
      best = sum;
      best_axis = c.axis_deg;
    }
  }
  double sx = 0.0, sy = 0.0;
  for (const Leg& l : legs)
    if (angle_distance(l.axis_deg, best_axis, 90.0) <= tol_deg) {
      sx += l.duration_s * std::cos(4.0 * l.axis_deg * kDeg_rad);
      sy += l.duration_s * std::sin(4.0 * l.axis_deg * kDeg_rad);
    }
  return std::atan2(sy, sx) / kDeg_rad / 4.0;
}

/// Time-weighted median height of the legs.
double median_height_m(const std::vector<Leg>& legs) {
  std::vector<std::pair<double, double>> hw;
  double total = 0.0;
  for (const Leg& l : legs) {
    hw.emplace_back(l.h_m, l.duration_s);
    total += l.duration_s;
  }
  std::sort(hw.begin(), hw.end());
  double acc = 0.0;
  for (const auto& [h, w] : hw) {
    acc += w;
    if (acc >= 0.5 * total) return h;
  }
  return hw.empty() ? 0.0 : hw.back().first;
}

/// Keeps the legs of the pattern's two axes (rule 2), with their class.
std::vector<Leg> aligned_legs(std::vector<Leg> legs, double tol_deg) {
  if (legs.empty()) return legs;
  const double theta = pattern_axis_deg(legs, tol_deg);
  const double axis1 = std::fmod(theta + 180.0, 180.0), axis2 = std::fmod(theta + 270.0, 180.0);
  double sum1 = 0.0, sum2 = 0.0;
  for (const Leg& l : legs) {
    if (angle_distance(l.axis_deg, axis1, 180.0) <= tol_deg) sum1 += l.duration_s;
    if (angle_distance(l.axis_deg, axis2, 180.0) <= tol_deg) sum2 += l.duration_s;
  }
  const double main_axis = sum1 >= sum2 ? axis1 : axis2, cross_axis = sum1 >= sum2 ? axis2 : axis1;
  std::vector<Leg> out;
  for (Leg& l : legs) {
    if (angle_distance(l.axis_deg, main_axis, 180.0) <= tol_deg) {
      l.tie = false;
      out.push_back(l);
    } else if (angle_distance(l.axis_deg, cross_axis, 180.0) <= tol_deg) {
      l.tie = true;
      out.push_back(l);
    }
  }
  return out;
}

/// Drops departure and approach legs (rule 3) and short ones (rule 4).
std::vector<Leg> survey_legs(std::vector<Leg> legs, const LineDetectionConfig& c) {
  if (legs.empty()) return legs;
  const double h_survey = median_height_m(legs);
  auto low = [&](const Leg& l) { return l.h_m < h_survey - c.max_height_drop_m; };
  std::size_t a = 0, b = legs.size();
  while (a < b && low(legs[a])) ++a;
  while (b > a && low(legs[b - 1])) --b;
  legs = std::vector<Leg>(legs.begin() + static_cast<std::ptrdiff_t>(a), legs.begin() + static_cast<std::ptrdiff_t>(b));
  double longest[2] = {0.0, 0.0};
  for (const Leg& l : legs) longest[l.tie] = std::max(longest[l.tie], l.duration_s);
  std::vector<Leg> out;
  for (const Leg& l : legs)
    if (l.duration_s >= c.min_length_fraction * longest[l.tie]) out.push_back(l);
  return out;
}

/// Each leg's position: across the lines for lines, along them for ties, m.
void set_positions(std::vector<Leg>& legs, const std::vector<TrackPosition>& pos) {
  double main_track = 0.0;
  for (const Leg& l : legs)
    if (!l.tie) {
      main_track = l.line.track_deg;
      break;
    }
  const double fwd = forward_axis_deg(main_track) * kDeg_rad;
  const double an = std::cos(fwd), ae = std::sin(fwd);  // forward, (north, east)
  const double rn = -ae, re = an;                       // to its right
  const TrackPosition& o = pos[(legs.front().line.first + legs.front().line.last) / 2];
  const GeographicLib::LocalCartesian frame(o.lat_deg, o.lon_deg, 0.0);
  for (Leg& l : legs) {
    double sn = 0.0, se = 0.0;
    for (std::size_t i = l.line.first; i <= l.line.last; ++i) {
      double x = 0.0, y = 0.0, z = 0.0;
      frame.Forward(pos[i].lat_deg, pos[i].lon_deg, 0.0, x, y, z);
      se += x;
      sn += y;
    }
    const double n = static_cast<double>(l.line.last - l.line.first + 1);
    l.position_m = l.tie ? (sn * an + se * ae) / n : (sn * rn + se * re) / n;
  }
}

/// Ids from the positions: L101… in order across the lines, T1… in order along them.
void set_ids(std::vector<Leg>& legs, bool ties) {
  std::vector<Leg*> cls;
  for (Leg& l : legs)
    if (l.tie == ties) cls.push_back(&l);
  if (cls.empty()) return;
  std::sort(cls.begin(), cls.end(), [](const Leg* a, const Leg* b) { return a->position_m < b->position_m; });
  std::vector<std::vector<Leg*>> groups{{cls.front()}};
  for (std::size_t k = 1; k < cls.size(); ++k) {
    if (cls[k]->position_m - groups.back().back()->position_m > kSameLinePosition_m) groups.emplace_back();
    groups.back().push_back(cls[k]);
  }
  for (std::size_t k = 0; k < groups.size(); ++k) {
    const auto index = static_cast<long>(k);
    const std::string id =
        ties ? std::string("T").append(std::to_string(index + 1)) : std::string("L").append(std::to_string(index + 101));
    for (Leg* l : groups[k]) l->line.id = id;
  }
}

}  // namespace

double forward_axis_deg(double track_deg) {
  double a = std::fmod(track_deg, 180.0);
  if (a < 0.0) a += 180.0;
  return a >= 112.5 ? a - 180.0 : a;
}

double mean_track_deg(const std::vector<TrackSample>& track, std::size_t first, std::size_t last) {
  double sn = 0.0, se = 0.0;
  for (std::size_t i = first; i <= last; ++i) {
    const double v = std::hypot(track[i].vn_mps, track[i].ve_mps);
    if (v > 0.0) {
      sn += track[i].vn_mps / v;
      se += track[i].ve_mps / v;
    }
  }
  double deg = std::atan2(se, sn) / kDeg_rad;
  return deg < 0.0 ? deg + 360.0 : deg;
}

std::vector<DetectedLine> classify_lines(const std::vector<DetectedLine>& candidates,
                                         const std::vector<TrackSample>& track,
                                         const std::vector<TrackPosition>& positions,
                                         const LineDetectionConfig& config) {
  std::vector<Leg> legs;
  for (const DetectedLine& d : candidates) {
    Leg l;
    l.line = d;
    l.duration_s = track[d.last].time_s - track[d.first].time_s;
    l.axis_deg = std::fmod(d.track_deg, 180.0);
    for (std::size_t i = d.first; i <= d.last; ++i) l.h_m += positions[i].h_m;
    l.h_m /= static_cast<double>(d.last - d.first + 1);
    legs.push_back(l);
  }
  legs = survey_legs(aligned_legs(std::move(legs), config.max_axis_dev_deg), config);
  if (legs.empty()) return {};
  set_positions(legs, positions);
  set_ids(legs, false);
  set_ids(legs, true);
  std::vector<DetectedLine> out;
  for (const Leg& l : legs) out.push_back(l.line);
  out = merge_pieces(std::move(out), track, config.max_gap_s);
  number_passes(out);
  return out;
}

}  // namespace strapgrav
