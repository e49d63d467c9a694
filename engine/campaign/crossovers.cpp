// Crossovers of survey lines (see crossovers.hpp).
#include "engine/campaign/crossovers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include "engine/core/units.hpp"

namespace strapgrav {

namespace {

/// Segment parameters within this of [0, 1] still count as on the segment;
/// the duplicates this makes at a shared vertex are merged afterwards (an
/// intersection exactly at a vertex must not fall between two segments by
/// rounding, which is how x2sys misses them).
constexpr double kParamTolerance = 1e-9;
/// Two crossovers of one pair of lines closer than this in both lines'
/// sample index (segment + parameter) are one crossover (the vertex case).
constexpr double kDuplicateIndex = 1e-6;
/// Cross products below this fraction of |r||s| are parallel segments.
constexpr double kParallelSine = 1e-12;
/// Grid cell size in median segment lengths.
constexpr double kCellPerSegment = 4.0;

/// One straight segment between samples k and k+1 of a line, in the
/// (longitude, latitude) plane, longitude unwrapped around the campaign.
struct Segment {
  double x0, y0, x1, y1;  ///< end points, deg
  std::uint32_t line;     ///< index of the line
  std::uint32_t k;        ///< index of the first sample
  bool last;              ///< the piece's last segment (closed at its end)
};

/// Longitude relative to a reference, in [−180, 180).
double unwrap_lon(double lon_deg, double ref_deg) {
  double d = std::fmod(lon_deg - ref_deg + 180.0, 360.0);
  if (d < 0.0) d += 360.0;
  return ref_deg + d - 180.0;
}

std::vector<Segment> segments_of(const std::vector<SurveyLine>& lines) {
  std::vector<Segment> segs;
  double ref = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t l = 0; l < lines.size(); ++l) {
    const auto& p = lines[l].points;
    for (std::size_t k = 0; k + 1 < p.size(); ++k) {
      const TrackPoint& a = p[k];
      const TrackPoint& b = p[k + 1];
      if (!std::isfinite(a.lat_deg) || !std::isfinite(a.lon_deg) || !std::isfinite(b.lat_deg) ||
          !std::isfinite(b.lon_deg) || !std::isfinite(a.dgd_mgal) || !std::isfinite(b.dgd_mgal))
        continue;
      if (std::isnan(ref)) ref = a.lon_deg;
      segs.push_back({unwrap_lon(a.lon_deg, ref), a.lat_deg, unwrap_lon(b.lon_deg, ref), b.lat_deg,
                      static_cast<std::uint32_t>(l), static_cast<std::uint32_t>(k), k + 2 == p.size()});
    }
  }
  return segs;
}

/// Cell size: a few median segment lengths, so that a segment touches one
/// to four cells and a cell holds a few segments of each line through it.
double cell_size_of(const std::vector<Segment>& segs) {
  std::vector<double> len;
  len.reserve(segs.size());
  double x_min = std::numeric_limits<double>::infinity(), x_max = -x_min;
  double y_min = x_min, y_max = -x_min;
  for (const Segment& s : segs) {
    len.push_back(std::hypot(s.x1 - s.x0, s.y1 - s.y0));
    x_min = std::min({x_min, s.x0, s.x1});
    x_max = std::max({x_max, s.x0, s.x1});
    y_min = std::min({y_min, s.y0, s.y1});
    y_max = std::max({y_max, s.y0, s.y1});
  }
  std::nth_element(len.begin(), len.begin() + static_cast<std::ptrdiff_t>(len.size() / 2), len.end());
  const double extent = std::max(x_max - x_min, y_max - y_min);
  // At most ~2^20 cells a side, whatever the segments.
  return std::max({kCellPerSegment * len[len.size() / 2], extent * 1e-6, 1e-9});
}

/// Sine of the angle at which two segments cross, on the ground (east
/// scaled by the cosine of the latitude).
double crossing_sine(const Segment& a, const Segment& b) {
  const double c = std::cos(0.25 * (a.y0 + a.y1 + b.y0 + b.y1) * kDeg_rad);
  const double rx = (a.x1 - a.x0) * c, ry = a.y1 - a.y0;
  const double sx = (b.x1 - b.x0) * c, sy = b.y1 - b.y0;
  return std::abs(rx * sy - ry * sx) / (std::hypot(rx, ry) * std::hypot(sx, sy));
}

/// Where two segments intersect: parameters t (on a) and u (on b), or false.
bool intersect(const Segment& a, const Segment& b, double& t, double& u) {
  const double rx = a.x1 - a.x0, ry = a.y1 - a.y0;
  const double sx = b.x1 - b.x0, sy = b.y1 - b.y0;
  const double den = rx * sy - ry * sx;
  if (std::abs(den) <= kParallelSine * std::hypot(rx, ry) * std::hypot(sx, sy)) return false;
  const double qx = b.x0 - a.x0, qy = b.y0 - a.y0;
  t = (qx * sy - qy * sx) / den;
  u = (qx * ry - qy * rx) / den;
  auto on = [](double p, bool closed_end) {
    return p >= -kParamTolerance && (closed_end ? p <= 1.0 + kParamTolerance : p < 1.0 + kParamTolerance);
  };
  if (!on(t, a.last) || !on(u, b.last)) return false;
  t = std::clamp(t, 0.0, 1.0);
  u = std::clamp(u, 0.0, 1.0);
  return true;
}

/// The line's sample interpolated at parameter t of segment k.
TrackPoint interpolate(const SurveyLine& line, std::uint32_t k, double t) {
  const TrackPoint& a = line.points[k];
  const TrackPoint& b = line.points[k + 1];
  auto lerp = [t](double x, double y) { return x + t * (y - x); };
  TrackPoint p;
  p.time_s = lerp(a.time_s, b.time_s);
  p.lat_deg = lerp(a.lat_deg, b.lat_deg);
  p.lon_deg = a.lon_deg + t * (unwrap_lon(b.lon_deg, a.lon_deg) - a.lon_deg);
  p.h_m = lerp(a.h_m, b.h_m);
  p.dgd_mgal = lerp(a.dgd_mgal, b.dgd_mgal);
  p.sdgd_mgal = lerp(a.sdgd_mgal, b.sdgd_mgal);
  return p;
}

/// A crossover found, with the sample index of each line for de-duplication.
struct Found {
  Crossover x;
  double index_a, index_b;  ///< segment + parameter on each line
};

Found make_crossover(const std::vector<SurveyLine>& lines, const Segment& sa, double t,
                     const Segment& sb, double u) {
  // line_a < line_b: the first line of the pair is "a".
  const bool swap = sb.line < sa.line;
  const Segment& a = swap ? sb : sa;
  const Segment& b = swap ? sa : sb;
  const double ta = swap ? u : t, tb = swap ? t : u;
  const TrackPoint pa = interpolate(lines[a.line], a.k, ta);
  const TrackPoint pb = interpolate(lines[b.line], b.k, tb);
  Found f;
  f.x.line_a = a.line;
  f.x.line_b = b.line;
  f.x.lat_deg = pa.lat_deg;
  f.x.lon_deg = pa.lon_deg;
  f.x.a = pa;
  f.x.b = pb;
  f.index_a = a.k + ta;
  f.index_b = b.k + tb;
  return f;
}

/// Sorted by pair and position; the vertex duplicates merged.
std::vector<Crossover> sorted_unique(std::vector<Found> found) {
  std::sort(found.begin(), found.end(), [](const Found& p, const Found& q) {
    if (p.x.line_a != q.x.line_a) return p.x.line_a < q.x.line_a;
    if (p.x.line_b != q.x.line_b) return p.x.line_b < q.x.line_b;
    return p.index_a < q.index_a;
  });
  std::vector<Crossover> out;
  out.reserve(found.size());
  const Found* prev = nullptr;
  for (const Found& f : found) {
    const bool duplicate = prev && prev->x.line_a == f.x.line_a && prev->x.line_b == f.x.line_b &&
                           std::abs(prev->index_a - f.index_a) < kDuplicateIndex &&
                           std::abs(prev->index_b - f.index_b) < kDuplicateIndex;
    if (!duplicate) out.push_back(f.x);
    prev = &f;
  }
  return out;
}

}  // namespace

std::vector<Crossover> find_crossovers(const std::vector<SurveyLine>& lines, const CrossoverOptions& options) {
  const std::vector<Segment> segs = segments_of(lines);
  if (segs.empty()) return {};
  const double cell = cell_size_of(segs);
  auto cell_of = [cell](double v) { return static_cast<std::int64_t>(std::floor(v / cell)); };
  auto key_of = [](std::int64_t ix, std::int64_t iy) {
    return (static_cast<std::uint64_t>(ix + (1 << 30)) << 32) | static_cast<std::uint64_t>(iy + (1 << 30));
  };
  // (cell, segment) for every cell that a segment's bounding box touches.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> cells;
  cells.reserve(segs.size() * 2);
  for (std::uint32_t i = 0; i < segs.size(); ++i) {
    const Segment& s = segs[i];
    for (std::int64_t ix = cell_of(std::min(s.x0, s.x1)); ix <= cell_of(std::max(s.x0, s.x1)); ++ix)
      for (std::int64_t iy = cell_of(std::min(s.y0, s.y1)); iy <= cell_of(std::max(s.y0, s.y1)); ++iy)
        cells.emplace_back(key_of(ix, iy), i);
  }
  std::sort(cells.begin(), cells.end());

  const double min_sine = std::sin(std::clamp(options.min_angle_deg, 0.0, 90.0) * kDeg_rad);
  std::vector<Found> found;
  for (std::size_t g0 = 0; g0 < cells.size();) {
    std::size_t g1 = g0;
    while (g1 < cells.size() && cells[g1].first == cells[g0].first) ++g1;
    for (std::size_t i = g0; i < g1; ++i) {
      const Segment& a = segs[cells[i].second];
      for (std::size_t j = i + 1; j < g1; ++j) {
        const Segment& b = segs[cells[j].second];
        if (a.line == b.line) continue;
        const SurveyLine& la = lines[a.line];
        const SurveyLine& lb = lines[b.line];
        if (!options.same_line && la.flight == lb.flight && la.line == lb.line) continue;
        double t = 0.0, u = 0.0;
        if (!intersect(a, b, t, u)) continue;
        // Report the pair only in the cell that holds the intersection, so a
        // pair of segments sharing several cells is tested but kept once.
        const double x = a.x0 + t * (a.x1 - a.x0), y = a.y0 + t * (a.y1 - a.y0);
        if (key_of(cell_of(x), cell_of(y)) != cells[g0].first) continue;
        if (crossing_sine(a, b) < min_sine) continue;
        Found f = make_crossover(lines, a, t, b, u);
        if (std::abs(f.x.a.time_s - f.x.b.time_s) < options.min_time_separation_s) continue;
        found.push_back(f);
      }
    }
    g0 = g1;
  }
  return sorted_unique(std::move(found));
}

std::vector<SurveyLine> split_into_lines(const std::string& flight, const std::vector<ProductRow>& rows,
                                         double max_gap_s) {
  std::vector<SurveyLine> out;
  SurveyLine cur;
  auto flush = [&]() {
    if (cur.points.size() >= 2) out.push_back(std::move(cur));
    cur = SurveyLine{};
  };
  for (const ProductRow& r : rows) {
    const bool usable = !r.line.empty() && std::isfinite(r.lat_deg) && std::isfinite(r.lon_deg) &&
                        std::isfinite(r.dg_mgal.z());
    if (!usable) {
      flush();
      continue;
    }
    if (!cur.points.empty() && (r.line != cur.line || !(r.time_s - cur.points.back().time_s <= max_gap_s)))
      flush();
    if (cur.points.empty()) {
      cur.flight = flight;
      cur.line = r.line;
    }
    cur.points.push_back({r.time_s, r.lat_deg, r.lon_deg, r.h_m, r.dg_mgal.z(), r.sdg_mgal.z()});
  }
  flush();
  return out;
}

}  // namespace strapgrav
