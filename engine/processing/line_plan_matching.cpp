#include "engine/processing/line_plan_matching.hpp"

#include <GeographicLib/Geodesic.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/error.hpp"
#include "engine/core/units.hpp"
#include "engine/processing/line_passes.hpp"

namespace strapgrav {

namespace {

/// Metres per degree of latitude, for the coarse distance pre-filter only.
constexpr double kMetresPerDegree = 111195.0;
/// Margin of the coarse pre-filter over the line's reach (its error is < 1 %).
constexpr double kPrefilterMargin_m = 2000.0;

/// A planned line in its tangent plane (x east, y north, m).
struct LineFrame {
  GeographicLib::LocalCartesian frame;
  double mid_lat_deg = 0.0, mid_lon_deg = 0.0, cos_mid = 1.0;
  double x1 = 0.0, y1 = 0.0;  ///< first end
  double ux = 0.0, uy = 0.0;  ///< unit vector first → second end
  double length_m = 0.0;
  double reach_m = 0.0;       ///< pre-filter radius around the middle

  LineFrame(const PlannedLine& l, double max_cross_track_m) {
    const GeographicLib::Geodesic& g = GeographicLib::Geodesic::WGS84();
    double s12 = 0.0, azi1 = 0.0, azi2 = 0.0;
    g.Inverse(l.lat1_deg, l.lon1_deg, l.lat2_deg, l.lon2_deg, s12, azi1, azi2);
    g.Direct(l.lat1_deg, l.lon1_deg, azi1, 0.5 * s12, mid_lat_deg, mid_lon_deg);
    frame = GeographicLib::LocalCartesian(mid_lat_deg, mid_lon_deg, 0.0);
    cos_mid = std::cos(mid_lat_deg * kDeg_rad);
    double x2 = 0.0, y2 = 0.0, z = 0.0;
    frame.Forward(l.lat1_deg, l.lon1_deg, 0.0, x1, y1, z);
    frame.Forward(l.lat2_deg, l.lon2_deg, 0.0, x2, y2, z);
    length_m = std::hypot(x2 - x1, y2 - y1);
    ux = (x2 - x1) / length_m;
    uy = (y2 - y1) / length_m;
    reach_m = 0.5 * length_m + max_cross_track_m + kPrefilterMargin_m;
  }

  /// Cheap test: could the point be on the line at all?
  [[nodiscard]] bool near(double lat_deg, double lon_deg) const {
    const double dn = (lat_deg - mid_lat_deg) * kMetresPerDegree;
    const double de = std::remainder(lon_deg - mid_lon_deg, 360.0) * kMetresPerDegree * cos_mid;
    return dn * dn + de * de <= reach_m * reach_m;
  }
};

/// Which planned line a sample is on: index, along-track position, direction.
struct Assignment {
  int line = -1;
  double along_m = 0.0;  ///< from the first end (time from start_s for windows)
  double cross_m = std::numeric_limits<double>::infinity();
};

/// The on-line test of one sample against one planned line.
bool on_line(const LineFrame& f, const TrackPosition& p, const TrackSample& v, const LinePlanConfig& c,
             double& along_m, double& cross_m) {
  if (!f.near(p.lat_deg, p.lon_deg)) return false;
  double x = 0.0, y = 0.0, z = 0.0;
  std::vector<double> m(9);
  f.frame.Forward(p.lat_deg, p.lon_deg, 0.0, x, y, z, m);
  along_m = (x - f.x1) * f.ux + (y - f.y1) * f.uy;
  cross_m = -(x - f.x1) * f.uy + (y - f.y1) * f.ux;
  if (along_m < 0.0 || along_m > f.length_m || std::abs(cross_m) > c.max_cross_track_m) return false;
  // The velocity in the tangent plane: M rotates the sample's local
  // east-north-up into the frame's (GeographicLib LocalCartesian::Forward).
  const double ve = m[0] * v.ve_mps + m[1] * v.vn_mps - m[2] * v.vd_mps;
  const double vn = m[3] * v.ve_mps + m[4] * v.vn_mps - m[5] * v.vd_mps;
  const double speed = std::hypot(ve, vn);
  if (!(speed > 0.0)) return false;
  const double cos_dev = std::min(1.0, std::abs(ve * f.ux + vn * f.uy) / speed);
  return std::acos(cos_dev) <= c.max_heading_dev_deg * kDeg_rad;
}

std::vector<Assignment> assign_end_points(const LinePlanConfig& c, const std::vector<TrackSample>& track,
                                          const std::vector<TrackPosition>& pos, const LineDetectionConfig& d,
                                          std::vector<double>& lengths) {
  std::vector<LineFrame> frames;
  for (const PlannedLine& l : c.plan.lines) {
    frames.emplace_back(l, c.max_cross_track_m);
    lengths.push_back(frames.back().length_m);
  }
  const std::vector<char> level = straight_level_samples(track, d);
  std::vector<Assignment> a(track.size());
  for (std::size_t i = 0; i < track.size(); ++i) {
    if (!level[i]) continue;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      double along = 0.0, cross = 0.0;
      if (on_line(frames[k], pos[i], track[i], c, along, cross) && std::abs(cross) < std::abs(a[i].cross_m))
        a[i] = {static_cast<int>(k), along, cross};
    }
  }
  return a;
}

std::vector<Assignment> assign_windows(const LinePlanConfig& c, const std::vector<TrackSample>& track,
                                       std::vector<double>& lengths) {
  std::vector<Assignment> a(track.size());
  for (std::size_t k = 0; k < c.plan.lines.size(); ++k) {
    const PlannedLine& l = c.plan.lines[k];
    lengths.push_back(l.end_s - l.start_s);
    for (std::size_t i = 0; i < track.size(); ++i)
      if (track[i].time_s >= l.start_s && track[i].time_s <= l.end_s) a[i] = {static_cast<int>(k), track[i].time_s - l.start_s, 0.0};
  }
  return a;
}

/// Runs of consecutive samples on one planned line, in one direction.
std::vector<DetectedLine> pieces_of(const std::vector<Assignment>& a, const std::vector<TrackSample>& track,
                                    const LinePlan& plan) {
  std::vector<DetectedLine> pieces;
  std::size_t i = 0;
  while (i < a.size()) {
    if (a[i].line < 0) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < a.size() && a[j + 1].line == a[i].line) ++j;
    DetectedLine p;
    p.id = plan.lines[static_cast<std::size_t>(a[i].line)].name;
    p.first = i;
    p.last = j;
    p.track_deg = mean_track_deg(track, i, j);
    pieces.push_back(p);
    i = j + 1;
  }
  return pieces;
}

}  // namespace

PlanMatch match_line_plan(const LinePlanConfig& c, const std::vector<TrackSample>& track,
                          const std::vector<TrackPosition>& pos, const LineDetectionConfig& d) {
  PlanMatch out;
  std::vector<double> lengths;
  const std::vector<Assignment> a =
      c.plan.has_time_windows() ? assign_windows(c, track, lengths) : assign_end_points(c, track, pos, d, lengths);
  // A merged pass keeps its samples' assignment: its coverage is the span
  // of the along-track positions of the samples on its line.
  std::vector<DetectedLine> passes = merge_pieces(pieces_of(a, track, c.plan), track, d.max_gap_s);
  std::vector<char> flown(c.plan.lines.size(), 0);
  for (DetectedLine& p : passes) {
    const int k = a[p.first].line;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t i = p.first; i <= p.last; ++i)
      if (a[i].line == k) {
        lo = std::min(lo, a[i].along_m);
        hi = std::max(hi, a[i].along_m);
      }
    const auto ku = static_cast<std::size_t>(k);
    p.coverage = std::clamp((hi - lo) / lengths[ku], 0.0, 1.0);
    if (p.coverage < c.min_coverage) continue;
    flown[ku] = 1;
    out.lines.push_back(p);
  }
  number_passes(out.lines);
  for (std::size_t k = 0; k < c.plan.lines.size(); ++k)
    if (!flown[k]) out.not_flown.push_back(c.plan.lines[k].name);
  return out;
}

void check_line_plan_geometry(const LinePlan& plan, double max_cross_track_m) {
  if (plan.has_time_windows()) return;
  for (const PlannedLine& l : plan.lines) {
    if (l.vertices_deg.size() <= 2) continue;
    const LineFrame f(l, max_cross_track_m);
    for (std::size_t k = 1; k + 1 < l.vertices_deg.size(); ++k) {
      double x = 0.0, y = 0.0, z = 0.0;
      f.frame.Forward(l.vertices_deg[k][0], l.vertices_deg[k][1], 0.0, x, y, z);
      const double cross = std::abs(-(x - f.x1) * f.uy + (y - f.y1) * f.ux);
      if (cross > max_cross_track_m)
        throw InputError(l.where + ".geometry.coordinates[" + std::to_string(k) + "]: " + std::to_string(cross) +
                         " m off the straight line between the ends of '" + l.name +
                         "' (a planned line is straight; lines.plan_max_cross_track_m is " +
                         std::to_string(max_cross_track_m) + " m)");
    }
  }
}

}  // namespace strapgrav
