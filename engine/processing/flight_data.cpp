#include "engine/processing/flight_data.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iterator>
#include <sstream>
#include <utility>

#include "engine/earth/earth.hpp"
#include "engine/formats/json_reader.hpp"
#include "engine/formats/gps_time.hpp"
#include "engine/formats/series_files.hpp"
#include "engine/formats/series_io.hpp"
#include "engine/core/detail/huge_pages.hpp"
#include "engine/processing/imu_units.hpp"

namespace strapgrav {

std::vector<GnssFix> with_track_velocity(const std::vector<GnssFix>& gnss) {
  std::vector<GnssFix> out = gnss;
  const std::size_t n = gnss.size();
  for (std::size_t k = 0; k < n; ++k) {
    if (gnss[k].has_velocity()) continue;
    // The baseline: back and forward to ~half-span, never across a gap.
    std::size_t a = k, b = k;
    while (a > 0 && gnss[a].time_s - gnss[a - 1].time_s <= kTrackVelocityMaxGap_s &&
           gnss[k].time_s - gnss[a - 1].time_s <= kTrackVelocityHalfSpan_s)
      --a;
    while (b + 1 < n && gnss[b + 1].time_s - gnss[b].time_s <= kTrackVelocityMaxGap_s &&
           gnss[b + 1].time_s - gnss[k].time_s <= kTrackVelocityHalfSpan_s)
      ++b;
    if (a == b) continue;
    const GnssFix& p = gnss[a];
    const GnssFix& q = gnss[b];
    const double dt = q.time_s - p.time_s;
    const earth::Radii r = earth::radii(gnss[k].lat_rad);
    const double h = gnss[k].h_m;
    out[k].vel_ned_mps = Eigen::Vector3d((r.meridian_m + h) * (q.lat_rad - p.lat_rad) / dt,
                                         (r.prime_vertical_m + h) * std::cos(gnss[k].lat_rad) * (q.lon_rad - p.lon_rad) / dt,
                                         -(q.h_m - p.h_m) / dt);
  }
  return out;
}

void reduce_to_imu_week(std::vector<GnssFix>& gnss, double imu_t0_s) {
  // IMU times in seconds of week (IMR always; a CSV below one week) and
  // GNSS in full GPS seconds: the GNSS goes to the week the IMU starts in,
  // which is the GNSS week or, for a flight that the week boundary cuts
  // between the two first epochs, its neighbour.
  if (gnss.empty() || !(imu_t0_s < kGpsWeek_s) || gnss.front().time_s < kGpsWeek_s) return;
  double week_start_s = std::floor(gnss.front().time_s / kGpsWeek_s) * kGpsWeek_s;
  const double d = gnss.front().time_s - week_start_s - imu_t0_s;
  if (d > 0.5 * kGpsWeek_s) week_start_s += kGpsWeek_s;
  if (d < -0.5 * kGpsWeek_s) week_start_s -= kGpsWeek_s;
  for (GnssFix& f : gnss) f.time_s -= week_start_s;
}

FlightData load_flight_data(const std::string& imu_path, const std::string& gnss_path,
                            const FlightDataLimits& limits) {
  return load_flight_data(imu_path, gnss_path, GnssInputOptions{}, limits);
}

FlightData load_flight_data(const std::string& imu_path, const std::string& gnss_path,
                            const GnssInputOptions& gnss_in, const FlightDataLimits& limits) {
  FlightData d;
  d.gnss_time_offset_s = gnss_in.time_offset_s;
  // Where a sample is, for messages: the CSV line, or the binary record.
  // A CSV line is the sample's index plus an offset that changes only at
  // blank lines, so only the changes are kept (not a number per sample).
  std::vector<std::pair<std::size_t, long>> line_offsets;  // (first sample, line − index)
  const ImuFormat imu_format = imu_format_of_file(imu_path);
  if (imu_format == ImuFormat::kCsv) {
    ImuCsvReader r(imu_path);
    d.has_temperature = r.has_temperature();
    ImuSample s;
    while (r.next(s)) {
      if (d.imu.empty()) {
        // Reserved once from the file's size: regrowing millions of samples
        // costs more than parsing them (copies, page faults).
        d.imu.reserve(r.estimated_records());
        detail::advise_huge_pages(d.imu.data(), d.imu.capacity() * sizeof(ImuSample));
      }
      const long offset = r.line() - static_cast<long>(d.imu.size());
      if (line_offsets.empty() || line_offsets.back().second != offset) line_offsets.emplace_back(d.imu.size(), offset);
      d.imu.push_back(s);
    }
  } else {
    d.imu = read_imu_file(imu_path);
    d.has_temperature = std::any_of(d.imu.begin(), d.imu.end(), [](const ImuSample& x) { return std::isfinite(x.temp_c); });
    line_offsets.emplace_back(0, 1);  // records count from 1
  }
  auto where = [&](std::size_t i) {
    const auto at = std::upper_bound(line_offsets.begin(), line_offsets.end(), i,
                                     [](std::size_t k, const auto& o) { return k < o.first; });
    const long line = static_cast<long>(i) + (at == line_offsets.begin() ? 1 : std::prev(at)->second);
    return imu_path + (imu_format == ImuFormat::kCsv ? ":" : ": record ") + std::to_string(line);
  };
  if (d.imu.size() < 100) throw InputError(imu_path + ": too few IMU samples (" + std::to_string(d.imu.size()) + ")");
  // Nominal interval: the median of a sample of intervals.
  std::vector<double> dts;
  const std::size_t stride = std::max<std::size_t>(1, d.imu.size() / 10000);
  for (std::size_t i = 1; i < d.imu.size(); i += stride) dts.push_back(d.imu[i].time_s - d.imu[i - 1].time_s);
  std::nth_element(dts.begin(), dts.begin() + static_cast<long>(dts.size() / 2), dts.end());
  d.imu_dt_s = dts[dts.size() / 2];
  const double rate = 1.0 / d.imu_dt_s;
  if (rate < 20.0 || rate > 2000.0) {
    std::ostringstream os;
    os << imu_path << ": IMU rate " << rate << " Hz is outside 20 … 2000 Hz (time_s must be seconds)";
    throw InputError(os.str());
  }
  for (std::size_t i = 1; i < d.imu.size(); ++i) {
    const double dt = d.imu[i].time_s - d.imu[i - 1].time_s;
    if (dt > limits.max_gap_factor * d.imu_dt_s) {
      std::ostringstream os;
      os << where(i) << ": gap of " << dt << " s in the IMU data (nominal "
         << d.imu_dt_s << " s) after t = " << std::setprecision(15) << d.imu[i - 1].time_s;
      throw InputError(os.str());
    }
  }
  check_imu_units(d.imu, imu_path);
  const double t0 = d.imu.front().time_s, t1 = d.imu.back().time_s;
  auto keep = [&](const GnssFix& f) {
    if (f.time_s < t0 || f.time_s > t1) {
      ++d.gnss_outside;
      return;
    }
    d.gnss.push_back(f);
  };
  std::vector<GnssFix> fixes = read_gnss_file(gnss_path, {}, nullptr, gnss_in.csv);
  // A known offset (gnss.time_offset_s) goes onto the times as read.
  if (gnss_in.time_offset_s != 0.0)
    for (GnssFix& f : fixes) f.time_s += gnss_in.time_offset_s;
  reduce_to_imu_week(fixes, t0);
  for (const GnssFix& f : fixes) keep(f);
  const double overlap = d.gnss.empty() ? 0.0 : d.gnss.back().time_s - d.gnss.front().time_s;
  if (overlap < limits.min_overlap_s) {
    std::ostringstream os;
    os << gnss_path << ": the GNSS fixes overlap the IMU span (" << std::setprecision(15)
       << d.imu.front().time_s << " … " << d.imu.back().time_s << ") by only " << overlap
       << " s; the two files must cover the same flight in the same time system (GPS seconds)";
    throw InputError(os.str());
  }
  return d;
}

}  // namespace strapgrav
