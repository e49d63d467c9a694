#include "engine/processing/line_detection.hpp"
#include "engine/core/units.hpp"

#include <cmath>
#include <complex>
#include <stdexcept>

namespace strapgrav {

namespace {

double wrap_pi(double a) {
  a = std::remainder(a, 2.0 * M_PI);
  return a;
}
}  // namespace

std::vector<double> unwrapped_track_rad(const std::vector<TrackSample>& s) {
  std::vector<double> track(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) track[i] = std::atan2(s[i].ve_mps, s[i].vn_mps);
  // Unwrap so that rates over the window are differences.
  for (std::size_t i = 1; i < s.size(); ++i) track[i] = track[i - 1] + wrap_pi(track[i] - track[i - 1]);
  return track;
}

std::vector<char> straight_level_samples(const std::vector<TrackSample>& s, const LineDetectionConfig& c) {
  const std::size_t n = s.size();
  std::vector<char> ok(n, 0);
  if (n < 3) return ok;
  const double dt = (s.back().time_s - s.front().time_s) / static_cast<double>(n - 1);
  if (!(dt > 0.0)) throw std::invalid_argument("detect_lines: time must increase");
  const auto half = static_cast<std::size_t>(std::max(1.0, std::round(0.5 * c.window_s / dt)));
  const std::vector<double> track = unwrapped_track_rad(s);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i >= half ? i - half : 0, b = std::min(n - 1, i + half);
    const double span = s[b].time_s - s[a].time_s;
    const double speed = std::hypot(s[i].vn_mps, s[i].ve_mps);
    double vd = 0.0;
    for (std::size_t j = a; j <= b; ++j) vd += s[j].vd_mps;
    vd /= static_cast<double>(b - a + 1);
    const double rate = span > 0 ? std::abs(track[b] - track[a]) / span : 0.0;
    ok[i] = speed >= c.min_speed_mps && rate <= c.max_track_rate_deg_s * kDeg_rad &&
            std::abs(vd) <= c.max_vertical_speed_mps;
  }
  return ok;
}

std::vector<DetectedLine> detect_lines(const std::vector<TrackSample>& s,
                                       const LineDetectionConfig& c) {
  std::vector<DetectedLine> out;
  const std::size_t n = s.size();
  if (n < 3) return out;
  const double dt = (s.back().time_s - s.front().time_s) / static_cast<double>(n - 1);
  const std::vector<char> ok = straight_level_samples(s, c);
  const std::vector<double> track = unwrapped_track_rad(s);

  std::size_t i = 0;
  int count = 0;
  while (i < n) {
    if (!ok[i]) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < n && ok[j + 1]) ++j;
    const auto trim = static_cast<std::size_t>(std::round(c.trim_s / dt));
    if (j - i > 2 * trim) {
      std::size_t a = i + trim, b = j - trim;
      // Mean track of the central half (robust to the capture at the ends),
      // then shrink the run while its ends deviate from it.
      const std::size_t qa = a + (b - a) / 4, qb = b - (b - a) / 4;
      std::complex<double> m(0.0, 0.0);
      for (std::size_t k = qa; k <= qb; ++k) m += std::polar(1.0, track[k]);
      const double mean = std::arg(m);
      const double dev = c.max_track_dev_deg * kDeg_rad;
      while (a < b && std::abs(wrap_pi(track[a] - mean)) > dev) ++a;
      while (b > a && std::abs(wrap_pi(track[b] - mean)) > dev) --b;
      bool straight = true;
      for (std::size_t k = a; k <= b && straight; ++k) straight = std::abs(wrap_pi(track[k] - mean)) <= dev;
      if (straight && s[b].time_s - s[a].time_s >= c.min_duration_s) {
        double deg = mean / kDeg_rad;
        if (deg < 0) deg += 360.0;
        std::string id("L");
        id += std::to_string(++count);
        out.push_back({id, a, b, deg});
      }
    }
    i = j + 1;
  }
  return out;
}

}  // namespace strapgrav
