#include "engine/processing/line_passes.hpp"

#include <cmath>
#include <map>
#include <string>

namespace strapgrav {

std::vector<DetectedLine> merge_pieces(std::vector<DetectedLine> pieces, const std::vector<TrackSample>& track,
                                       double max_gap_s) {
  std::vector<DetectedLine> out;
  for (DetectedLine& p : pieces) {
    if (!out.empty()) {
      DetectedLine& q = out.back();
      const bool same_direction = std::abs(std::remainder(p.track_deg - q.track_deg, 360.0)) < 90.0;
      if (q.id == p.id && same_direction && track[p.first].time_s - track[q.last].time_s <= max_gap_s) {
        if (p.last - p.first > q.last - q.first) q.track_deg = p.track_deg;
        q.last = p.last;
        continue;
      }
    }
    out.push_back(std::move(p));
  }
  return out;
}

void number_passes(std::vector<DetectedLine>& lines) {
  std::map<std::string, int> passes;
  for (DetectedLine& l : lines) {
    const int n = ++passes[l.id];
    if (n > 1) l.id.append(".").append(std::to_string(n));
  }
}

}  // namespace strapgrav
