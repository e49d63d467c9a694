#include "engine/formats/series_io.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "engine/core/detail/huge_pages.hpp"
#include "engine/core/units.hpp"
#include "engine/earth/earth.hpp"

namespace strapgrav {

namespace {
const std::vector<std::string> kImuCols{"time_s",   "dvx_mps",  "dvy_mps", "dvz_mps",
                                        "dthx_rad", "dthy_rad", "dthz_rad"};
const std::vector<std::string> kGnssReq{"time_s", "lat_deg", "lon_deg", "h_m"};
const std::vector<std::string> kGnssOpt{"vn_mps", "ve_mps",  "vd_mps",  "sn_m",
                                        "se_m",   "sd_m",    "svn_mps", "sve_mps", "svd_mps"};
const std::vector<std::string> kTruthCols{"time_s",   "lat_deg",   "lon_deg", "h_m",
                                          "vn_mps",   "ve_mps",    "vd_mps",  "roll_deg",
                                          "pitch_deg", "yaw_deg",  "dgn_mgal", "dge_mgal",
                                          "dgd_mgal"};

void check_time(const CsvReader& r, double t, double& last) {
  if (t == last) r.fail("duplicated time stamp " + std::to_string(t));
  if (t < last) r.fail("time goes backwards (" + std::to_string(t) + " after " + std::to_string(last) + ")");
  last = t;
}
}  // namespace

ImuCsvReader::ImuCsvReader(const std::string& path) : r_(path, kImuCols, {"temp_c"}) {}

ImuCsvReader::ImuCsvReader(std::istream& in, const std::string& name)
    : r_(in, name, kImuCols, {"temp_c"}) {}

bool ImuCsvReader::has_temperature() const { return r_.has_column(7); }

bool ImuCsvReader::next(ImuSample& s) {
  if (!r_.next()) return false;
  // The common row (strapgrav's own columns, plain numbers) in one pass; any
  // other through value(), which names what is wrong.
  std::array<double, 8> v{};
  const std::size_t plain = std::min<std::size_t>(v.size(), r_.leading_columns());
  const std::size_t done = r_.plain_leading_values(plain, v.data()) ? plain : 0;
  for (std::size_t i = done; i < v.size(); ++i) v[i] = r_.value(i);
  s.time_s = v[0];
  check_time(r_, s.time_s, last_t_);
  s.dv_mps = {v[1], v[2], v[3]};
  s.dtheta_rad = {v[4], v[5], v[6]};
  s.temp_c = v[7];
  return true;
}

namespace {
/// The file's names of gnss.csv's columns (required first, as kGnssReq, kGnssOpt).
std::vector<std::string> mapped(const std::vector<std::string>& ours, const GnssCsvLayout& layout) {
  std::vector<std::string> theirs;
  for (const std::string& c : ours) theirs.push_back(layout.file_column(c));
  return theirs;
}

/// The separator and, for the mapped columns, the config field that names them.
CsvDialect gnss_dialect(const GnssCsvLayout& layout) {
  CsvDialect d;
  d.delimiter = layout.delimiter;
  for (const auto* list : {&kGnssReq, &kGnssOpt})
    for (const std::string& c : *list) d.origins.push_back(layout.origin(c));
  return d;
}

std::vector<std::string> all_mapped(const GnssCsvLayout& layout) {
  std::vector<std::string> all = mapped(kGnssReq, layout), opt = mapped(kGnssOpt, layout);
  all.insert(all.end(), opt.begin(), opt.end());
  return all;
}
}  // namespace

GnssCsvReader::GnssCsvReader(const std::string& path, const GnssCsvLayout& layout)
    : names_(all_mapped(layout)), r_(path, mapped(kGnssReq, layout), mapped(kGnssOpt, layout), gnss_dialect(layout)) {}

GnssCsvReader::GnssCsvReader(std::istream& in, const std::string& name, const GnssCsvLayout& layout)
    : names_(all_mapped(layout)),
      r_(in, name, mapped(kGnssReq, layout), mapped(kGnssOpt, layout), gnss_dialect(layout)) {}

bool GnssCsvReader::next(GnssFix& f) {
  if (!r_.next()) return false;
  f.time_s = r_.value(0);
  check_time(r_, f.time_s, last_t_);
  const double lat = r_.value(1), lon = r_.value(2);
  if (std::abs(lat) > 90.0) r_.fail("column '" + names_[1] + "': out of range: " + std::to_string(lat));
  if (std::abs(lon) > 360.0) r_.fail("column '" + names_[2] + "': out of range: " + std::to_string(lon));
  f.lat_rad = lat * kDeg_rad;
  f.lon_rad = lon * kDeg_rad;
  f.h_m = r_.value(3);
  f.vel_ned_mps = {r_.value(4), r_.value(5), r_.value(6)};
  f.sigma_pos_ned_m = {r_.value(7), r_.value(8), r_.value(9)};
  f.sigma_vel_ned_mps = {r_.value(10), r_.value(11), r_.value(12)};
  for (int i = 0; i < 3; ++i) {
    if (f.sigma_pos_ned_m[i] <= 0.0) r_.fail("column '" + names_[7 + static_cast<std::size_t>(i)] + "': sigma must be > 0");
    if (f.sigma_vel_ned_mps[i] <= 0.0) r_.fail("column '" + names_[10 + static_cast<std::size_t>(i)] + "': sigma must be > 0");
  }
  return true;
}

namespace {
template <class Reader, class Record>
std::vector<Record> read_all(Reader&& r) {
  std::vector<Record> out;
  Record x;
  if (!r.next(x)) return out;
  // Reserved once from the file's size after the first record: regrowing a
  // vector of millions of samples costs more than parsing them (page faults, copies).
  out.reserve(r.estimated_records());
  detail::advise_huge_pages(out.data(), out.capacity() * sizeof(Record));
  do out.push_back(x);
  while (r.next(x));
  return out;
}
}  // namespace

std::vector<ImuSample> read_imu_csv(const std::string& path) {
  return read_all<ImuCsvReader, ImuSample>(ImuCsvReader(path));
}

std::vector<GnssFix> read_gnss_csv(const std::string& path, const GnssCsvLayout& layout) {
  return read_all<GnssCsvReader, GnssFix>(GnssCsvReader(path, layout));
}

std::vector<ImuSample> read_imu_csv(std::istream& in, const std::string& name) {
  return read_all<ImuCsvReader, ImuSample>(ImuCsvReader(in, name));
}

std::vector<GnssFix> read_gnss_csv(std::istream& in, const std::string& name, const GnssCsvLayout& layout) {
  return read_all<GnssCsvReader, GnssFix>(GnssCsvReader(in, name, layout));
}

std::vector<TruthRecord> read_truth_csv(const std::string& path) {
  CsvReader r(path, kTruthCols);
  std::vector<TruthRecord> out;
  double last = -1e300;
  while (r.next()) {
    TruthRecord t;
    t.nav.time_s = r.value(0);
    check_time(r, t.nav.time_s, last);
    t.nav.lat_rad = r.value(1) * kDeg_rad;
    t.nav.lon_rad = r.value(2) * kDeg_rad;
    t.nav.h_m = r.value(3);
    t.nav.vel_ned_mps = {r.value(4), r.value(5), r.value(6)};
    t.euler_rad = {r.value(7) * kDeg_rad, r.value(8) * kDeg_rad, r.value(9) * kDeg_rad};
    t.nav.q_nb = earth::euler_to_quaternion(t.euler_rad.x(), t.euler_rad.y(), t.euler_rad.z());
    t.dg_ned_mgal = {r.value(10), r.value(11), r.value(12)};
    out.push_back(t);
  }
  return out;
}

ImuCsvWriter::ImuCsvWriter(const std::string& path, bool with_temperature)
    : w_(path, with_temperature
                   ? std::vector<std::string>{"time_s", "dvx_mps", "dvy_mps", "dvz_mps", "dthx_rad",
                                              "dthy_rad", "dthz_rad", "temp_c"}
                   : kImuCols),
      temp_(with_temperature) {}

void ImuCsvWriter::write(const ImuSample& s) {
  w_.num(s.time_s);
  for (int i = 0; i < 3; ++i) w_.num(s.dv_mps[i]);
  for (int i = 0; i < 3; ++i) w_.num(s.dtheta_rad[i]);
  if (temp_) w_.fixed(s.temp_c, 4);
  w_.end_row();
}

GnssCsvWriter::GnssCsvWriter(const std::string& path)
    : w_(path, {"time_s", "lat_deg", "lon_deg", "h_m", "vn_mps", "ve_mps", "vd_mps", "sn_m", "se_m",
                "sd_m", "svn_mps", "sve_mps", "svd_mps"}) {}

void GnssCsvWriter::write(const GnssFix& f) {
  w_.num(f.time_s);
  w_.fixed(f.lat_rad / kDeg_rad, 11);
  w_.fixed(f.lon_rad / kDeg_rad, 11);
  w_.fixed(f.h_m, 5);
  for (int i = 0; i < 3; ++i) w_.fixed(f.vel_ned_mps[i], 6);
  for (int i = 0; i < 3; ++i) w_.fixed(f.sigma_pos_ned_m[i], 5);
  for (int i = 0; i < 3; ++i) w_.fixed(f.sigma_vel_ned_mps[i], 6);
  w_.end_row();
}

TruthCsvWriter::TruthCsvWriter(const std::string& path) : w_(path, kTruthCols) {}

void TruthCsvWriter::write(const NavState& nav, const Eigen::Vector3d& euler,
                           const Eigen::Vector3d& dg) {
  w_.num(nav.time_s);
  w_.num(nav.lat_rad / kDeg_rad);
  w_.num(nav.lon_rad / kDeg_rad);
  w_.num(nav.h_m);
  for (int i = 0; i < 3; ++i) w_.num(nav.vel_ned_mps[i]);
  for (int i = 0; i < 3; ++i) w_.num(euler[i] / kDeg_rad);
  for (int i = 0; i < 3; ++i) w_.num(dg[i] / kMgal_mps2);
  w_.end_row();
}

}  // namespace strapgrav
