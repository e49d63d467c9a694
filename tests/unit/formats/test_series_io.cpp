// The IMU/GNSS CSV readers on streams (the service validates uploads with
// them): same records as the file readers, errors name the source and line.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <streambuf>
#include <string>
#include <utility>
#include <vector>

#include "engine/formats/series_io.hpp"
#include "tests/unit/test_support.hpp"

using strapgrav::test::error_of;

using namespace strapgrav;

namespace {

const char* kImu =
    "time_s,dvx_mps,dvy_mps,dvz_mps,dthx_rad,dthy_rad,dthz_rad,temp_c,extra\n"
    "100.0,0.001,-0.002,-0.0981,1e-6,2e-6,3e-6,25.5,x\n"
    "\n"
    "100.01,0.0011,-0.0021,-0.0982,1.1e-6,2.1e-6,3.1e-6,,y\n";

const char* kGnss =
    "time_s,lat_deg,lon_deg,h_m,vn_mps,ve_mps,vd_mps\n"
    "100,45.5,7.25,512.5,1,2,3\n"
    "101,45.5001,7.2501,512.6,,,\n";


/// A stream buffer that fails after some bytes (like a lost database connection).
class FailingBuf : public std::streambuf {
 public:
  explicit FailingBuf(std::string head) : head_(std::move(head)) {
    setg(head_.data(), head_.data(), head_.data() + head_.size());
  }

 protected:
  int_type underflow() override { throw std::runtime_error("connection lost"); }

 private:
  std::string head_;
};

}  // namespace

TEST(SeriesIoStream, ImuStreamGivesTheSameRecordsAsTheFile) {
  const auto path = std::filesystem::temp_directory_path() / "sg_series_io_imu.csv";
  std::ofstream(path) << kImu;
  const auto from_file = read_imu_csv(path.string());
  std::istringstream in(kImu);
  const auto from_stream = read_imu_csv(in, "upload 7 (imu)");
  std::filesystem::remove(path);
  ASSERT_EQ(from_file.size(), 2u);
  ASSERT_EQ(from_stream.size(), from_file.size());
  for (std::size_t i = 0; i < from_file.size(); ++i) {
    EXPECT_EQ(from_stream[i].time_s, from_file[i].time_s);
    EXPECT_EQ(from_stream[i].dv_mps, from_file[i].dv_mps);
    EXPECT_EQ(from_stream[i].dtheta_rad, from_file[i].dtheta_rad);
  }
  EXPECT_DOUBLE_EQ(from_stream[0].temp_c, 25.5);
  EXPECT_TRUE(std::isnan(from_stream[1].temp_c));
  EXPECT_DOUBLE_EQ(from_stream[1].dv_mps.z(), -0.0982);
}

TEST(SeriesIoStream, GnssStreamReadsOptionalColumns) {
  std::istringstream in(kGnss);
  const auto fixes = read_gnss_csv(in, "gnss upload");
  ASSERT_EQ(fixes.size(), 2u);
  EXPECT_NEAR(fixes[0].lat_rad, 45.5 * M_PI / 180.0, 1e-15);
  EXPECT_DOUBLE_EQ(fixes[0].vel_ned_mps.y(), 2.0);
  EXPECT_TRUE(std::isnan(fixes[1].vel_ned_mps.x()));
}

TEST(SeriesIoStream, ErrorsNameTheSourceLineAndColumn) {
  std::istringstream bad_number(
      "time_s,dvx_mps,dvy_mps,dvz_mps,dthx_rad,dthy_rad,dthz_rad\n"
      "1,0,0,0,0,0,0\n"
      "2,0,0,abc,0,0,0\n");
  EXPECT_EQ(error_of([&] { (void)read_imu_csv(bad_number, "upload 3 (imu)"); }),
            "upload 3 (imu):3: column 'dvz_mps': not a number: 'abc'");

  std::istringstream missing_column("time_s,lat_deg,h_m\n1,2,3\n");
  EXPECT_EQ(error_of([&] { (void)read_gnss_csv(missing_column, "g.csv"); }),
            "g.csv:1: header: missing required column 'lon_deg' (found columns: time_s, lat_deg, h_m)");

  std::istringstream backwards(
      "time_s,lat_deg,lon_deg,h_m\n"
      "5,1,2,3\n"
      "4,1,2,3\n");
  EXPECT_NE(error_of([&] { (void)read_gnss_csv(backwards, "g.csv"); }).find("g.csv:3: time goes backwards"),
            std::string::npos);

  std::istringstream empty("");
  EXPECT_EQ(error_of([&] { (void)read_imu_csv(empty, "upload 9 (imu)"); }),
            "upload 9 (imu): empty file (expected a header line)");
}

// Lines longer than the 4-KiB read buffer are joined (a header with many
// extra columns, a last line without a line break); a "line" of more than
// 1 MiB (binary data sent as CSV) is refused instead of being read whole.
TEST(SeriesIoStream, LongLinesAreJoinedAndEndlessOnesRefused) {
  std::string header = "time_s,dvx_mps,dvy_mps,dvz_mps,dthx_rad,dthy_rad,dthz_rad";
  for (int i = 0; i < 900; ++i) header += ",extra_column_" + std::to_string(i);
  ASSERT_GT(header.size(), 3u * 4096u);
  const std::string body = "1,0.1,0,0,0,0,0\n2,0.2,0,0,0,0,0";  // no final line break
  for (const std::string& text : {header + "\n" + body, header + "\r\n" + body + "\n"}) {
    std::istringstream in(text);
    const auto s = read_imu_csv(in, "wide");
    ASSERT_EQ(s.size(), 2u);
    EXPECT_DOUBLE_EQ(s[1].dv_mps.x(), 0.2);
    const auto path = std::filesystem::temp_directory_path() / "sg_series_io_wide.csv";
    std::ofstream(path, std::ios::binary) << text;
    EXPECT_EQ(read_imu_csv(path.string()).size(), 2u);
    std::filesystem::remove(path);
  }
  const std::string endless = header + "\n" + std::string(3u << 20, '7');
  std::istringstream in(endless);
  EXPECT_EQ(error_of([&] { (void)read_imu_csv(in, "upload 5 (imu)"); }),
            "upload 5 (imu):2: line longer than 1048576 bytes (not a text file of this format?)");
  const auto path = std::filesystem::temp_directory_path() / "sg_series_io_endless.csv";
  std::ofstream(path, std::ios::binary) << endless;
  EXPECT_NE(error_of([&] { (void)read_imu_csv(path.string()); }).find(":2: line longer than 1048576 bytes"),
            std::string::npos);
  std::filesystem::remove(path);
}

TEST(SeriesIoStream, AFailingStreamIsAnErrorNotAShortFile) {
  FailingBuf buf(
      "time_s,dvx_mps,dvy_mps,dvz_mps,dthx_rad,dthy_rad,dthz_rad\n"
      "1,0,0,0,0,0,0\n");
  std::istream in(&buf);
  ImuCsvReader r(in, "upload 4 (imu)");
  ImuSample s;
  EXPECT_TRUE(r.next(s));
  EXPECT_EQ(error_of([&] { (void)r.next(s); }), "upload 4 (imu):3: read error");
}

// The one-pass parse of plain rows (CsvReader::plain_leading_values) and the
// field-by-field path must agree on every row form: the plain path takes
// only what it can, anything else falls back to value() and its checks.
TEST(SeriesIoStream, PlainAndFieldByFieldRowsGiveTheSameValues) {
  const std::string header = "time_s,dvx_mps,dvy_mps,dvz_mps,dthx_rad,dthy_rad,dthz_rad,temp_c\n";
  const std::vector<std::string> rows = {
      "100,1e-3,-2.5e-3,-0.0981,1e-6,2e-6,3e-6,25.5",            // plain
      "100.01, 1e-3,-2.5e-3,-0.0981,1e-6,2e-6,3e-6,25.5",        // a blank before a field
      "100.02,+1e-3,-2.5e-3,-0.0981,1e-6,2e-6,3e-6,25.5",        // a '+'
      "100.03,1e-3,-2.5e-3,-0.0981,1e-6,2e-6,3e-6,nan",          // temperature nan
      "100.04,1e-3,-2.5e-3,-0.0981,1e-6,2e-6,3e-6,",             // temperature empty
      "100.05,1e-3,-2.5e-3,-0.0981,1e-6,2e-6,3e-6,25.5,extra",   // a trailing column
      "100.06,1e-3,-2.5e-3,-0.0981,1e-6,2e-6,3e-6,25.5 \r",      // a blank and CR at the end
  };
  std::string text = header;
  for (const auto& r : rows) text += r + "\n";
  std::istringstream in(text);
  const auto got = read_imu_csv(in, "rows");
  ASSERT_EQ(got.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    SCOPED_TRACE(rows[i]);
    EXPECT_DOUBLE_EQ(got[i].time_s, 100.0 + 0.01 * static_cast<double>(i));
    EXPECT_EQ(got[i].dv_mps.x(), 1e-3);
    EXPECT_EQ(got[i].dv_mps.y(), -2.5e-3);
    EXPECT_EQ(got[i].dtheta_rad.z(), 3e-6);
    if (i == 3 || i == 4)
      EXPECT_TRUE(std::isnan(got[i].temp_c));
    else
      EXPECT_EQ(got[i].temp_c, 25.5);
  }
  // Malformed values are still refused naming the column, on either path.
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"100,1e-3,x,-0.0981,1e-6,2e-6,3e-6,25", "column 'dvy_mps': not a number"},
      {"100,1e-3,inf,-0.0981,1e-6,2e-6,3e-6,25", "column 'dvy_mps': not finite"},
      {"100,1e-3,,-0.0981,1e-6,2e-6,3e-6,25", "column 'dvy_mps': missing value"},
      {"100,1e-3,-2.5e-3", "column 'dvz_mps': missing"}};
  for (const auto& [row, message] : bad) {
    std::istringstream b(header + row + "\n");
    EXPECT_NE(error_of([&] { (void)read_imu_csv(b, "bad"); }).find(message), std::string::npos) << row;
  }
}
