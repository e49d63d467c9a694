// IMU and GNSS files in every supported format (see series_files.hpp).
#include "engine/formats/series_files.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/core/units.hpp"
#include "engine/formats/gps_time.hpp"
#include "engine/formats/imr.hpp"
#include "engine/formats/series_io.hpp"
#include "engine/formats/sgb.hpp"

namespace strapgrav {

namespace {

constexpr std::string_view kBom = "\xEF\xBB\xBF";

std::string_view first_line(std::string_view head) {
  if (head.substr(0, kBom.size()) == kBom) head.remove_prefix(kBom.size());
  const std::size_t n = head.find('\n');
  std::string_view l = head.substr(0, n);
  if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
  return l;
}

bool is_text(std::string_view head) {
  return std::none_of(head.begin(), head.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u == 0 || (u < 0x20 && c != '\n' && c != '\r' && c != '\t');
  });
}

/// The header's column names (separated by `sep`; ' ': runs of blanks).
std::vector<std::string> columns_of(std::string_view line, char sep = ',') {
  std::vector<std::string> c;
  if (sep == ' ') {
    std::size_t i = 0;
    while ((i = line.find_first_not_of(" \t", i)) != std::string_view::npos) {
      const std::size_t j = std::min(line.find_first_of(" \t", i), line.size());
      c.emplace_back(line.substr(i, j - i));
      i = j;
    }
    return c;
  }
  std::size_t i = 0;
  while (i <= line.size()) {
    const std::size_t j = std::min(line.find(sep, i), line.size());
    std::string v(line.substr(i, j - i));
    v.erase(0, v.find_first_not_of(" \t"));
    v.erase(v.find_last_not_of(" \t") + 1);
    c.push_back(v);
    i = j + 1;
  }
  return c;
}

bool has_column(std::string_view line, const std::string& name, char sep = ',') {
  const auto c = columns_of(line, sep);
  return std::find(c.begin(), c.end(), name) != c.end();
}

std::string file_head(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open");
  std::string h(kDetectBytes, '\0');
  in.read(h.data(), static_cast<std::streamsize>(h.size()));
  h.resize(static_cast<std::size_t>(in.gcount()));
  return h;
}

bool looks_like_gnss_csv(std::string_view line, const GnssCsvLayout& layout = {}) {
  return has_column(line, layout.file_column("lat_deg"), layout.delimiter) &&
         has_column(line, layout.file_column("time_s"), layout.delimiter);
}
bool looks_like_imu_csv(std::string_view line) { return has_column(line, "dvx_mps") && has_column(line, "time_s"); }

}  // namespace

std::string to_string(ImuFormat f) {
  switch (f) {
    case ImuFormat::kCsv: return "csv";
    case ImuFormat::kImr: return "imr";
    case ImuFormat::kSgb: return "sgb";
  }
  return "?";
}

std::string to_string(GnssFormat f) { return f == GnssFormat::kCsv ? "csv" : "pos"; }

ImuFormat imu_format_from_string(const std::string& name, const std::string& field) {
  if (name == "csv") return ImuFormat::kCsv;
  if (name == "imr") return ImuFormat::kImr;
  if (name == "sgb") return ImuFormat::kSgb;
  throw InputError(field, "'" + name + "' is not an IMU format: csv | imr | sgb");
}

std::string describe_content(std::string_view head) {
  if (head.empty()) return "the file is empty";
  if (looks_like_imr(head.data(), head.size())) return "binary, 512-byte header `$IMURAW` (Waypoint IMR)";
  if (looks_like_sgb(head.data(), head.size())) return "binary, header `STRAPSGB` (SGB)";
  if (!is_text(head.substr(0, 512))) {
    std::ostringstream s;
    s << "binary, first bytes";
    for (std::size_t i = 0; i < std::min<std::size_t>(8, head.size()); ++i) {
      static const char* hex = "0123456789abcdef";
      const auto u = static_cast<unsigned char>(head[i]);
      s << ' ' << hex[u >> 4] << hex[u & 15];
    }
    return s.str();
  }
  std::string_view line = first_line(head);
  std::string where = "text";
  if (line.find(',') == std::string_view::npos) {
    if (line.find('\t') != std::string_view::npos) where = "tab-separated text (strapgrav reads comma-separated CSV)";
    else if (line.find(';') != std::string_view::npos)
      where = "';'-separated text (strapgrav reads comma-separated CSV with '.' decimals)";
  }
  std::string shown(line.substr(0, 160));
  return where + ", first line: '" + shown + (line.size() > 160 ? "…'" : "'");
}

ImuFormat detect_imu_format(std::string_view head, const std::string& name) {
  if (looks_like_imr(head.data(), head.size())) return ImuFormat::kImr;
  if (looks_like_sgb(head.data(), head.size())) return ImuFormat::kSgb;
  const std::string_view line = first_line(head);
  if (is_text(head.substr(0, 512)) && looks_like_imu_csv(line)) return ImuFormat::kCsv;
  if (is_text(head.substr(0, 512)) && (looks_like_gnss_csv(line) || looks_like_rtklib_pos(std::string(head))))
    throw InputError(name + ": this is a GNSS file (" + describe_content(head) +
                     "), given where the IMU file belongs: are the IMU and GNSS files swapped?");
  throw InputError(name + ": not an IMU file of a known format (tried imu.csv with columns time_s,dvx_mps,…; "
                          "Waypoint IMR; SGB): " + describe_content(head));
}

GnssFormat detect_gnss_format(std::string_view head, const std::string& name, const GnssCsvLayout& layout) {
  const std::string_view line = first_line(head);
  if (is_text(head.substr(0, 512))) {
    if (looks_like_gnss_csv(line, layout)) return GnssFormat::kCsv;
    if (looks_like_rtklib_pos(std::string(head))) return GnssFormat::kRtklibPos;
  }
  if (looks_like_imr(head.data(), head.size()) || looks_like_sgb(head.data(), head.size()) ||
      (is_text(head.substr(0, 512)) && looks_like_imu_csv(line)))
    throw InputError(name + ": this is an IMU file (" + describe_content(head) +
                     "), given where the GNSS file belongs: are the IMU and GNSS files swapped?");
  // A configured export: its reader names the mapped column that is missing.
  if (!layout.is_default() && is_text(head.substr(0, 512))) return GnssFormat::kCsv;
  throw InputError(name + ": not a GNSS file of a known format (tried gnss.csv with columns time_s,lat_deg,…; "
                          "RTKLIB .pos): " + describe_content(head));
}

ImuFormat imu_format_of_file(const std::string& path) { return detect_imu_format(file_head(path), path); }

GnssFormat gnss_format_of_file(const std::string& path, const GnssCsvLayout& layout) {
  return detect_gnss_format(file_head(path), path, layout);
}

std::vector<ImuSample> read_imu_file(const std::string& path, ImuFormat* format) {
  const ImuFormat f = detect_imu_format(file_head(path), path);
  if (format) *format = f;
  switch (f) {
    case ImuFormat::kImr: return read_imr(path).samples;
    case ImuFormat::kSgb: return read_sgb(path);
    case ImuFormat::kCsv: break;
  }
  return read_imu_csv(path);
}

std::vector<ImuSample> read_imu_bytes(const std::string& bytes, const std::string& name, ImuFormat* format) {
  const ImuFormat f = detect_imu_format(std::string_view(bytes).substr(0, kDetectBytes), name);
  if (format) *format = f;
  switch (f) {
    case ImuFormat::kImr: return read_imr_bytes(bytes, name).samples;
    case ImuFormat::kSgb: return read_sgb_bytes(bytes, name);
    case ImuFormat::kCsv: break;
  }
  std::istringstream in(bytes);
  return read_imu_csv(in, name);
}

std::vector<GnssFix> read_gnss_file(const std::string& path, const PosReadOptions& pos, GnssFormat* format,
                                    const GnssCsvLayout& layout) {
  const GnssFormat f = detect_gnss_format(file_head(path), path, layout);
  if (format) *format = f;
  if (f == GnssFormat::kRtklibPos) return read_rtklib_pos(path, pos).fixes;
  return read_gnss_csv(path, layout);
}

std::vector<GnssFix> read_gnss_bytes(const std::string& bytes, const std::string& name, const PosReadOptions& pos,
                                     GnssFormat* format, const GnssCsvLayout& layout) {
  const GnssFormat f = detect_gnss_format(std::string_view(bytes).substr(0, kDetectBytes), name, layout);
  if (format) *format = f;
  if (f == GnssFormat::kRtklibPos) return read_rtklib_pos_text(bytes, name, pos).fixes;
  std::istringstream in(bytes);
  return read_gnss_csv(in, name, layout);
}

void write_imu_file(const std::string& path, ImuFormat format, const std::vector<ImuSample>& samples) {
  const bool temp = std::any_of(samples.begin(), samples.end(), [](const ImuSample& s) { return std::isfinite(s.temp_c); });
  double rate_hz = 0.0;
  if (samples.size() > 1)
    rate_hz = static_cast<double>(samples.size() - 1) / (samples.back().time_s - samples.front().time_s);
  switch (format) {
    case ImuFormat::kCsv: {
      ImuCsvWriter w(path, temp);
      for (const ImuSample& s : samples) w.write(s);
      w.close();
      return;
    }
    case ImuFormat::kSgb: {
      SgbHeader h;
      h.has_temperature = temp;
      h.rate_hz = rate_hz;
      write_sgb(h, samples, path);
      return;
    }
    case ImuFormat::kImr: {
      // IMR time tags are GPS seconds of the week (of the first sample).
      const double week_start_s =
          samples.empty() ? 0.0 : std::floor(samples.front().time_s / kGpsWeek_s) * kGpsWeek_s;
      std::vector<ImuSample> sow = samples;
      for (ImuSample& s : sow) s.time_s -= week_start_s;
      ImrHeader h;
      h.rate_hz = rate_hz > 0.0 ? rate_hz : 1.0;
      h.gyro_scale = std::ldexp(1.0, -33) / kDeg_rad;
      h.accel_scale = std::ldexp(1.0, -27);
      h.program_name = "strapgrav convert";
      write_imr(h, sow, path);
      return;
    }
  }
}

}  // namespace strapgrav
