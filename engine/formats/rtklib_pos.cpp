// RTKLIB position solutions (see rtklib_pos.hpp).
#include "engine/formats/rtklib_pos.hpp"

#include <GeographicLib/Geocentric.hpp>
#include <Eigen/Core>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/core/units.hpp"
#include "engine/formats/gps_time.hpp"

namespace strapgrav {

namespace {

/// Japan Standard Time − UTC, s.
constexpr double kJstMinusUtc_s = 9.0 * 3600.0;

std::vector<std::string_view> tokens_of(std::string_view line) {
  std::vector<std::string_view> t;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t j = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > j) t.push_back(line.substr(j, i - j));
  }
  return t;
}

/// The column layout named by the header line.
struct Layout {
  std::string time_system;             ///< GPST, UTC, JST
  std::map<std::string, int> column;   ///< column name → index of its first data token after the time
  bool dms = false;                    ///< angles as d m s (three tokens)
  bool ecef = false;                   ///< x/y/z-ecef
  int tokens = 0;                      ///< data tokens after the time
};

/// Column names without their unit suffix: "sdn(m)" → "sdn".
std::string base_name(std::string_view t) {
  const std::size_t p = t.find('(');
  return std::string(p == std::string_view::npos ? t : t.substr(0, p));
}

Layout layout_of(std::string_view header, const std::string& where) {
  const auto t = tokens_of(header.substr(1));
  if (t.empty()) throw InputError(where + ": the .pos column header is empty");
  Layout l;
  l.time_system = std::string(t[0]);
  if (l.time_system != "GPST" && l.time_system != "UTC" && l.time_system != "JST")
    throw InputError(where + ": .pos time system '" + l.time_system + "' (expected GPST, UTC or JST)");
  for (std::size_t i = 1; i < t.size(); ++i) {
    const std::string name = base_name(t[i]);
    const bool angle_dms = (name == "latitude" || name == "longitude") && t[i].find("(d'") != std::string_view::npos;
    l.dms = l.dms || angle_dms;
    l.column[name] = l.tokens;
    l.tokens += angle_dms ? 3 : 1;
  }
  l.ecef = l.column.count("x-ecef") != 0;
  const char* need_llh[] = {"latitude", "longitude", "height", "Q"};
  const char* need_xyz[] = {"x-ecef", "y-ecef", "z-ecef", "Q"};
  for (const char* n : l.ecef ? need_xyz : need_llh)
    if (!l.column.count(n))
      throw InputError(where + ": the .pos column header has no '" + std::string(n) + "' column");
  return l;
}

double number(std::string_view t, const std::string& where, const char* what) {
  double v = 0.0;
  const char* b = t.data();
  if (!t.empty() && t[0] == '+') ++b;
  const auto [p, ec] = std::from_chars(b, t.data() + t.size(), v);
  if (ec != std::errc() || p != t.data() + t.size())
    throw InputError(where + ": " + what + ": not a number: '" + std::string(t) + "'");
  // from_chars reads "inf" and "nan": no column of a solution may be either
  // (as in the CSV readers; an infinite velocity read as "no velocity").
  if (!std::isfinite(v)) throw InputError(where + ": " + what + ": not finite: '" + std::string(t) + "'");
  return v;
}

/**
 * The σ of three diagonal columns (`names`, NaN when a column is absent).
 * RTKLIB writes 0 for a σ it did not estimate (velocity σ without dynamics),
 * and so does write_rtklib_pos for a fix without σ: 0 reads as absent
 * (NaN: the processing config's default σ applies). A negative σ is refused
 * (only the off-diagonal columns are signed). Before this, 0 and negative σ
 * reached the filter, which refused them mid-run with a std::invalid_argument
 * after the upload had been accepted (found by tests/fuzz/fuzz_rtklib_pos).
 */
Eigen::Vector3d diagonal_sigmas(const double sd[3], const char* const names[3], const std::string& where) {
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    if (sd[i] < 0)
      throw InputError(where + ": " + names[i] + ": a sigma must be >= 0 (0: not given), got " + std::to_string(sd[i]));
    out[i] = sd[i] > 0 ? sd[i] : kNaN;
  }
  return out;
}

/// The time of a solution line (two tokens) as GPS seconds.
double time_of(std::string_view a, std::string_view b, const std::string& system, const std::string& where) {
  double t = 0.0;
  if (a.find('/') != std::string_view::npos) {
    int y = 0, mo = 0, d = 0, h = 0, mi = 0;
    double s = 0.0;
    if (std::sscanf(std::string(a).c_str(), "%d/%d/%d", &y, &mo, &d) != 3 ||
        std::sscanf(std::string(b).c_str(), "%d:%d:%lf", &h, &mi, &s) != 3 || mo < 1 || mo > 12 || d < 1 ||
        d > 31 || h < 0 || h > 23 || mi < 0 || mi > 59 || s < 0.0 || s >= 61.0)
      throw InputError(where + ": time: '" + std::string(a) + " " + std::string(b) +
                       "' is not yyyy/mm/dd hh:mm:ss.sss");
    t = gps_seconds_of_calendar(y, static_cast<unsigned>(mo), static_cast<unsigned>(d), static_cast<unsigned>(h),
                                static_cast<unsigned>(mi), s);
  } else {
    const double week = number(a, where, "GPS week");
    const double sow = number(b, where, "seconds of week");
    if (week < 0 || week != std::floor(week) || sow < 0 || sow >= kGpsWeek_s)
      throw InputError(where + ": time: '" + std::string(a) + " " + std::string(b) + "' is not a GPS week and seconds");
    t = gps_seconds_of_week(static_cast<long>(week), sow);
  }
  if (system == "JST") t -= kJstMinusUtc_s;
  if (system != "GPST") t += gps_minus_utc_s(t);
  return t;
}

/// Covariance from RTKLIB's σ: diagonal σ², off-diagonal sign(c)·c².
Eigen::Matrix3d covariance(const double sd[3], const double off[3]) {
  auto c = [](double v) { return std::copysign(v * v, v); };
  Eigen::Matrix3d p;
  p << sd[0] * sd[0], c(off[0]), c(off[2]), c(off[0]), sd[1] * sd[1], c(off[1]), c(off[2]), c(off[1]), sd[2] * sd[2];
  return p;
}

/// NED σ of an ECEF σ triple and its signed off-diagonals rotated by `r`:
/// absent when any σ is (a partial covariance cannot be rotated); InputError
/// when the covariance is not one (a rotated variance that is not positive).
Eigen::Vector3d rotated_sigmas(const Eigen::Matrix3d& r, const double sd[3], const double off[3],
                               const char* const names[3], const std::string& where) {
  const Eigen::Vector3d given = diagonal_sigmas(sd, names, where);
  if (!given.allFinite()) return Eigen::Vector3d::Constant(kNaN);
  const double diag[3] = {given[0], given[1], given[2]};
  const Eigen::Vector3d var = (r * covariance(diag, off) * r.transpose()).diagonal();
  if (!(var.minCoeff() > 0) || !var.allFinite())
    throw InputError(where + ": " + names[0] + " ... : the sigmas and their signed off-diagonals are not a covariance");
  return var.cwiseSqrt();
}

/// ECEF → NED rotation at a geodetic position.
Eigen::Matrix3d ecef_to_ned(double lat_rad, double lon_rad) {
  const double sl = std::sin(lat_rad), cl = std::cos(lat_rad), so = std::sin(lon_rad), co = std::cos(lon_rad);
  Eigen::Matrix3d r;
  r << -sl * co, -sl * so, cl, -so, co, 0.0, -cl * co, -cl * so, -sl;
  return r;
}

class PosParser {
 public:
  PosParser(std::string name, PosReadOptions o) : name_(std::move(name)), o_(std::move(o)) {}

  void line(std::string_view s) {
    ++line_;
    if (!s.empty() && s.back() == '\r') s.remove_suffix(1);
    if (s.empty()) return;
    if (s[0] == '%') {
      const std::string low = lower(s);
      if (low.find("height") != std::string::npos &&
          (low.find("geodetic") != std::string::npos || low.find("geoid") != std::string::npos) &&
          low.find(':') != std::string::npos)
        throw InputError(where() + ": the heights are geodetic (above the geoid); strapgrav needs WGS84 "
                                   "ellipsoidal heights (RTKLIB option out-height=ellipsoidal)");
      const auto t = tokens_of(s.substr(1));
      if (!t.empty() && (t[0] == "GPST" || t[0] == "UTC" || t[0] == "JST")) layout_ = layout_of(s, where()), has_layout_ = true;
      return;
    }
    if (!has_layout_)
      throw InputError(where() + ": a solution before the column header ('%  GPST  latitude(deg) …')");
    solution(tokens_of(s));
  }

  PosFile done() {
    if (!has_layout_) throw InputError(name_ + ": no RTKLIB .pos column header ('%  GPST  latitude(deg) …')");
    if (out_.fixes.empty())
      throw InputError(name_ + ": no solution kept (" + std::to_string(out_.rejected_q) +
                       " left out for their quality flag Q)");
    out_.ecef = layout_.ecef;
    out_.time_system = layout_.time_system;
    out_.has_velocity = layout_.column.count(layout_.ecef ? "vx-ecef" : "vn") != 0;
    return std::move(out_);
  }

 private:
  static std::string lower(std::string_view s) {
    std::string r(s);
    for (char& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return r;
  }
  [[nodiscard]] std::string where() const { return name_ + ":" + std::to_string(line_); }

  void solution(const std::vector<std::string_view>& t) {
    const std::string w = where();
    if (static_cast<int>(t.size()) < 2 + layout_.tokens)
      throw InputError(w + ": " + std::to_string(t.size()) + " fields, the header names " +
                       std::to_string(2 + layout_.tokens));
    auto col = [&](const char* n) -> int {
      auto it = layout_.column.find(n);
      return it == layout_.column.end() ? -1 : it->second + 2;
    };
    auto val = [&](const char* n, double def = kNaN) {
      const int i = col(n);
      return i < 0 ? def : number(t[static_cast<std::size_t>(i)], w, n);
    };
    // Q is a small integer (1 … 6); the conversion of anything else to int
    // was undefined behaviour (found by tests/fuzz/fuzz_rtklib_pos).
    const double q_value = val("Q");
    if (!(q_value >= 0 && q_value <= 255 && q_value == std::floor(q_value)))
      throw InputError(w + ": Q: the quality flag must be an integer 0-255, got '" +
                       std::string(t[static_cast<std::size_t>(col("Q"))]) + "'");
    const int q = static_cast<int>(q_value);
    if (!o_.accept_q.count(q)) {
      ++out_.rejected_q;
      return;
    }
    GnssFix f;
    f.time_s = time_of(t[0], t[1], layout_.time_system, w);
    if (!out_.fixes.empty() && !(f.time_s > out_.fixes.back().time_s))
      throw InputError(w + ": time does not increase");
    if (layout_.ecef) {
      double lat = 0, lon = 0, h = 0;
      GeographicLib::Geocentric::WGS84().Reverse(val("x-ecef"), val("y-ecef"), val("z-ecef"), lat, lon, h);
      f.lat_rad = lat * kDeg_rad;
      f.lon_rad = lon * kDeg_rad;
      f.h_m = h;
      const Eigen::Matrix3d r = ecef_to_ned(f.lat_rad, f.lon_rad);
      const double sd[3] = {val("sdx"), val("sdy"), val("sdz")}, off[3] = {val("sdxy", 0), val("sdyz", 0), val("sdzx", 0)};
      static const char* const kPos[3] = {"sdx", "sdy", "sdz"};
      f.sigma_pos_ned_m = rotated_sigmas(r, sd, off, kPos, w);
      if (col("vx-ecef") >= 0) {
        f.vel_ned_mps = r * Eigen::Vector3d(val("vx-ecef"), val("vy-ecef"), val("vz-ecef"));
        const double sv[3] = {val("sdvx"), val("sdvy"), val("sdvz")};
        const double ov[3] = {val("sdvxy", 0), val("sdvyz", 0), val("sdvzx", 0)};
        static const char* const kVel[3] = {"sdvx", "sdvy", "sdvz"};
        f.sigma_vel_ned_mps = rotated_sigmas(r, sv, ov, kVel, w);
      }
    } else {
      f.lat_rad = angle(t, col("latitude"), w, "latitude") * kDeg_rad;
      f.lon_rad = angle(t, col("longitude"), w, "longitude") * kDeg_rad;
      f.h_m = val("height");
      const double sd[3] = {val("sdn"), val("sde"), val("sdu")};
      static const char* const kPos[3] = {"sdn", "sde", "sdu"};
      f.sigma_pos_ned_m = diagonal_sigmas(sd, kPos, w);
      if (col("vn") >= 0) {
        f.vel_ned_mps = {val("vn"), val("ve"), -val("vu")};
        const double sv[3] = {val("sdvn"), val("sdve"), val("sdvu")};
        static const char* const kVel[3] = {"sdvn", "sdve", "sdvu"};
        f.sigma_vel_ned_mps = diagonal_sigmas(sv, kVel, w);
      }
    }
    if (!(std::abs(f.lat_rad) <= M_PI / 2) || !std::isfinite(f.lon_rad) || !std::isfinite(f.h_m))
      throw InputError(w + ": position out of range");
    out_.fixes.push_back(f);
  }

  double angle(const std::vector<std::string_view>& t, int i, const std::string& w, const char* what) const {
    const auto k = static_cast<std::size_t>(i);
    if (!layout_.dms) return number(t[k], w, what);
    const double d = number(t[k], w, what), m = number(t[k + 1], w, what), s = number(t[k + 2], w, what);
    const double sign = (d < 0 || t[k][0] == '-') ? -1.0 : 1.0;
    return sign * (std::abs(d) + m / 60.0 + s / 3600.0);
  }

  std::string name_;
  PosReadOptions o_;
  long line_ = 0;
  Layout layout_;
  bool has_layout_ = false;
  PosFile out_;
};

PosFile parse(std::istream& in, const std::string& name, const PosReadOptions& o) {
  PosParser p(name, o);
  for (std::string s; std::getline(in, s);) p.line(s);
  return p.done();
}

}  // namespace

bool looks_like_rtklib_pos(const std::string& head) {
  if (head.empty() || head[0] != '%') return false;
  return head.find("RTKLIB") != std::string::npos || head.find("rtkpost") != std::string::npos ||
         head.find("rnx2rtkp") != std::string::npos || head.find("latitude(") != std::string::npos ||
         head.find("x-ecef(") != std::string::npos;
}

PosFile read_rtklib_pos(const std::string& path, const PosReadOptions& options) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  return parse(in, path, options);
}

PosFile read_rtklib_pos(std::istream& in, const std::string& name, const PosReadOptions& options) {
  return parse(in, name, options);
}

PosFile read_rtklib_pos_text(const std::string& text, const std::string& name, const PosReadOptions& options) {
  std::istringstream in(text);
  return parse(in, name, options);
}

void write_rtklib_pos(const std::vector<GnssFix>& fixes, bool with_velocity, const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw InputError(path + ": cannot create");
  std::fprintf(f, "%% program   : strapgrav (RTKLIB .pos layout)\n%% height    : ellipsoidal\n");
  std::fprintf(f, "%%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   "
                  "sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio%s\n",
               with_velocity ? "    vn(m/s)    ve(m/s)    vu(m/s)      sdvn     sdve     sdvu    sdvne    sdveu    sdvun"
                             : "");
  auto z = [](double v) { return std::isfinite(v) ? v : 0.0; };
  for (const GnssFix& x : fixes) {
    const double days = std::floor(x.time_s / 86400.0);
    const double sod = x.time_s - days * 86400.0;
    const CivilDate c = civil_from_days(static_cast<long>(days) + days_from_civil(1980, 1, 6));
    const long y = c.year;
    const unsigned mo = c.month, d = c.day;
    const auto hh = static_cast<unsigned>(sod / 3600.0);
    const auto mm = static_cast<unsigned>((sod - hh * 3600.0) / 60.0);
    const double ss = sod - hh * 3600.0 - mm * 60.0;
    std::fprintf(f, "%04ld/%02u/%02u %02u:%02u:%09.6f %16.11f %16.11f %12.5f %3d %3d %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %6.2f %6.1f",
                 y, mo, d, hh, mm, ss, x.lat_rad / kDeg_rad, x.lon_rad / kDeg_rad, x.h_m, 1, 10,
                 z(x.sigma_pos_ned_m.x()), z(x.sigma_pos_ned_m.y()), z(x.sigma_pos_ned_m.z()), 0.0, 0.0, 0.0, 0.0,
                 999.9);
    if (with_velocity)
      std::fprintf(f, " %10.5f %10.5f %10.5f %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f", z(x.vel_ned_mps.x()),
                   z(x.vel_ned_mps.y()), -z(x.vel_ned_mps.z()), z(x.sigma_vel_ned_mps.x()),
                   z(x.sigma_vel_ned_mps.y()), z(x.sigma_vel_ned_mps.z()), 0.0, 0.0, 0.0);
    std::fputc('\n', f);
  }
  if (std::fclose(f) != 0) throw InputError(path + ": write error");
}

}  // namespace strapgrav
