/**
 * @file series_io.hpp
 * @brief Readers and writers of the IMU, GNSS and truth CSV formats of
 *        DESIGN.md. Readers stream (one record at a time) and check what the
 *        numerical core relies on: finite values, strictly increasing time.
 *        Errors name the file and line.
 *
 * Column order is fixed by the header names, never by position:
 *  - imu.csv:   time_s,dvx_mps,dvy_mps,dvz_mps,dthx_rad,dthy_rad,dthz_rad[,temp_c]
 *    increments over the interval that ENDS at time_s (body FRD);
 *  - gnss.csv:  time_s,lat_deg,lon_deg,h_m,vn_mps,ve_mps,vd_mps,sn_m,se_m,sd_m,svn_mps,sve_mps,svd_mps
 *    (velocities and sigmas optional, empty = missing);
 *  - truth.csv: time_s,lat_deg,lon_deg,h_m,vn_mps,ve_mps,vd_mps,roll_deg,pitch_deg,yaw_deg,dgn_mgal,dge_mgal,dgd_mgal
 */
#pragma once

#include <istream>
#include <memory>
#include <string>
#include <vector>

#include "engine/formats/csv.hpp"
#include "engine/formats/gnss_columns.hpp"
#include "engine/core/types.hpp"

namespace strapgrav {

/// One row of truth.csv (angles in radians inside the code).
struct TruthRecord {
  NavState nav;                ///< position, velocity, attitude
  Eigen::Vector3d euler_rad;   ///< roll, pitch, yaw as written
  Eigen::Vector3d dg_ned_mgal; ///< gravity disturbance, mGal
};

/// Streaming reader of imu.csv.
class ImuCsvReader {
 public:
  /// @throws InputError naming the file (missing columns, cannot open)
  explicit ImuCsvReader(const std::string& path);
  /// Reads a stream (borrowed); errors name `name` in place of a path.
  /// @throws InputError naming `name` (missing columns, empty, read error)
  ImuCsvReader(std::istream& in, const std::string& name);
  /// Next sample; false at the end. @throws InputError "file:line: …"
  bool next(ImuSample& s);
  /// True if the file has a temp_c column.
  [[nodiscard]] bool has_temperature() const;
  /// Line of the last sample read.
  [[nodiscard]] long line() const { return r_.line(); }
  /// Records the file holds, estimated (CsvReader::estimated_rows).
  [[nodiscard]] std::size_t estimated_records() const { return r_.estimated_rows(); }

 private:
  CsvReader r_;
  double last_t_ = -1e300;
};

/// Streaming reader of gnss.csv, or of a CSV export with other column
/// names and separator (`layout`, from the config's gnss.columns).
class GnssCsvReader {
 public:
  /// @throws InputError naming the file (and the config field of a mapped column it lacks)
  explicit GnssCsvReader(const std::string& path, const GnssCsvLayout& layout = {});
  /// Reads a stream (borrowed); errors name `name` in place of a path.
  /// @throws InputError naming `name`
  GnssCsvReader(std::istream& in, const std::string& name, const GnssCsvLayout& layout = {});
  /// Next fix; false at the end. @throws InputError "file:line: …" naming the file's column
  bool next(GnssFix& f);
  /// Line of the last fix read.
  [[nodiscard]] long line() const { return r_.line(); }
  /// Records the file holds, estimated (CsvReader::estimated_rows).
  [[nodiscard]] std::size_t estimated_records() const { return r_.estimated_rows(); }

 private:
  std::vector<std::string> names_;  // the file's names of gnss.csv's columns, in its order
  CsvReader r_;
  double last_t_ = -1e300;
};

/// Reads a whole imu.csv.
[[nodiscard]] std::vector<ImuSample> read_imu_csv(const std::string& path);
/// Reads a whole gnss.csv (or an export of that `layout`).
[[nodiscard]] std::vector<GnssFix> read_gnss_csv(const std::string& path, const GnssCsvLayout& layout = {});
/// Reads a whole imu.csv from a stream; errors name `name`.
[[nodiscard]] std::vector<ImuSample> read_imu_csv(std::istream& in, const std::string& name);
/// Reads a whole gnss.csv (or an export of that `layout`) from a stream; errors name `name`.
[[nodiscard]] std::vector<GnssFix> read_gnss_csv(std::istream& in, const std::string& name,
                                                 const GnssCsvLayout& layout = {});
/// Reads a whole truth.csv.
[[nodiscard]] std::vector<TruthRecord> read_truth_csv(const std::string& path);

/// Writer of imu.csv (full precision).
class ImuCsvWriter {
 public:
  /// @param with_temperature write the temp_c column
  ImuCsvWriter(const std::string& path, bool with_temperature);
  /// Appends one sample.
  void write(const ImuSample& s);
  /// Flushes and closes (throws on write errors).
  void close() { w_.close(); }

 private:
  CsvWriter w_;
  bool temp_;
};

/// Writer of gnss.csv.
class GnssCsvWriter {
 public:
  explicit GnssCsvWriter(const std::string& path);
  /// Appends one fix (NaN fields written empty).
  void write(const GnssFix& f);
  /// Flushes and closes.
  void close() { w_.close(); }

 private:
  CsvWriter w_;
};

/// Writer of truth.csv (full precision: shortest round-trip doubles).
class TruthCsvWriter {
 public:
  explicit TruthCsvWriter(const std::string& path);
  /// Appends one record; euler in radians, dg in m/s².
  void write(const NavState& nav, const Eigen::Vector3d& euler_rad, const Eigen::Vector3d& dg_ned_mps2);
  /// Flushes and closes.
  void close() { w_.close(); }

 private:
  CsvWriter w_;
};

}  // namespace strapgrav
