// Checking IMU and GNSS streams once, in every format, as the upload
// validation does (engine/formats/series_check).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <cstring>
#include <functional>
#include <sstream>
#include <unistd.h>

#include "engine/core/error.hpp"
#include "engine/formats/rtklib_pos.hpp"
#include "engine/formats/series_check.hpp"
#include "engine/formats/series_files.hpp"
#include "tests/unit/test_support.hpp"

using strapgrav::test::error_of;
using strapgrav::test::file_bytes;

using namespace strapgrav;
namespace fs = std::filesystem;

namespace {

/// A stream buffer that hands out at most 1000 bytes per read, as a network
/// upload does: the readers must not rely on getting what they ask for.
class TricklingBuf : public std::streambuf {
 public:
  explicit TricklingBuf(std::string bytes) : bytes_(std::move(bytes)) {}

 protected:
  int_type underflow() override {
    if (at_ >= bytes_.size()) return traits_type::eof();
    const std::size_t n = std::min<std::size_t>(1000, bytes_.size() - at_);
    setg(bytes_.data() + at_, bytes_.data() + at_, bytes_.data() + at_ + n);
    at_ += n;
    return traits_type::to_int_type(*gptr());
  }

 private:
  std::string bytes_;
  std::size_t at_ = 0;
};

std::vector<ImuSample> samples(std::size_t n) {
  std::vector<ImuSample> s(n);
  for (std::size_t k = 0; k < n; ++k) {
    s[k].time_s = 345600.0 + 0.005 * static_cast<double>(k + 1);
    s[k].dv_mps = {1e-3 * static_cast<double>(k % 7), -2e-3, -0.049};
    s[k].dtheta_rad = {1e-6, -2e-6 * static_cast<double>(k % 5), 7e-7};
    s[k].temp_c = 30.0;
  }
  return s;
}

std::vector<GnssFix> fixes(std::size_t n) {
  std::vector<GnssFix> f(n);
  for (std::size_t k = 0; k < n; ++k) {
    f[k].time_s = 1.4e9 + static_cast<double>(k);
    f[k].lat_rad = 0.8 + 1e-6 * static_cast<double>(k);
    f[k].lon_rad = 0.2;
    f[k].h_m = 500.0;
    f[k].vel_ned_mps = {70.0, 0.0, 0.0};
    f[k].sigma_pos_ned_m = {0.02, 0.02, 0.04};
    f[k].sigma_vel_ned_mps = {0.01, 0.01, 0.02};
  }
  return f;
}



struct TempDir {
  fs::path p = fs::temp_directory_path() / ("strapgrav-check-" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(p); }
  ~TempDir() { fs::remove_all(p); }
};

}  // namespace

// Every IMU format streams through the check with its samples counted and
// its time span, whatever the pieces the stream hands out.
TEST(SeriesCheck, EveryImuFormatIsReadWholeFromATricklingStream) {
  TempDir d;
  const auto in = samples(70'000);  // IMR and SGB blocks grow to 4-8 MiB: this crosses several pieces, not a block
  for (ImuFormat f : {ImuFormat::kCsv, ImuFormat::kSgb, ImuFormat::kImr}) {
    const fs::path path = d.p / "upload";
    write_imu_file(path.string(), f, in);
    TricklingBuf buf(file_bytes(path));
    std::istream s(&buf);
    const SeriesCheck c = check_imu_stream(s, "imu upload");
    EXPECT_EQ(c.format, to_string(f));
    // Rates (none here) would lose the first record; increments keep every one.
    EXPECT_EQ(c.records, in.size()) << to_string(f);
    EXPECT_NEAR(c.last_time_s - c.first_time_s, in.back().time_s - in.front().time_s, 1e-6) << to_string(f);
  }
}

TEST(SeriesCheck, EveryGnssFormatIsReadWhole) {
  TempDir d;
  const auto in = fixes(3600);
  write_rtklib_pos(in, true, (d.p / "a.pos").string());
  TricklingBuf pos(file_bytes(d.p / "a.pos"));
  std::istream s(&pos);
  const SeriesCheck c = check_gnss_stream(s, "gnss upload");
  EXPECT_EQ(c.format, "pos");
  EXPECT_EQ(c.records, in.size());
  std::istringstream csv("time_s,lat_deg,lon_deg,h_m\n1,50,10,100\n2,50,10,101\n");
  EXPECT_EQ(check_gnss_stream(csv, "gnss upload").records, 2u);
}

// Damaged binary files are refused naming the record; garbage names what it holds.
TEST(SeriesCheck, BadFilesAreRefusedNamingWhatIsWrong) {
  TempDir d;
  const fs::path path = d.p / "upload";
  write_imu_file(path.string(), ImuFormat::kSgb, samples(100));
  std::string sgb = file_bytes(path);
  std::istringstream cut(sgb.substr(0, sgb.size() - 10));
  EXPECT_NE(error_of([&] { (void)check_imu_stream(cut, "u"); }).find("u: SGB record 100: truncated"),
            std::string::npos);
  // A time tag that goes backwards in record 51 (64-byte header, 64-byte records, time first).
  const double back = 1.0;
  std::memcpy(sgb.data() + 64 + 50 * 64, &back, sizeof back);
  std::istringstream bad(sgb);
  EXPECT_NE(error_of([&] { (void)check_imu_stream(bad, "u"); }).find("SGB record 51: time_s"), std::string::npos);
  write_imu_file(path.string(), ImuFormat::kImr, samples(100));
  const std::string imr = file_bytes(path);
  std::istringstream imr_cut(imr.substr(0, imr.size() - 5));
  EXPECT_NE(error_of([&] { (void)check_imu_stream(imr_cut, "u"); }).find("IMR record 100: truncated"),
            std::string::npos);
  std::istringstream garbage(std::string("\x01\x02garbage\x00\x07", 11));
  const std::string g = error_of([&] { (void)check_imu_stream(garbage, "u"); });
  EXPECT_NE(g.find("not an IMU file of a known format"), std::string::npos) << g;
  EXPECT_NE(g.find("binary"), std::string::npos) << g;
  std::istringstream header_only("time_s,dvx_mps,dvy_mps,dvz_mps,dthx_rad,dthy_rad,dthz_rad\n");
  EXPECT_NE(error_of([&] { (void)check_imu_stream(header_only, "u"); }).find("no data rows"), std::string::npos);
  // An IMU file where the GNSS file belongs is named as such.
  write_imu_file(path.string(), ImuFormat::kImr, samples(10));
  std::istringstream imu_as_gnss(file_bytes(path));
  const std::string w = error_of([&] { (void)check_gnss_stream(imu_as_gnss, "gnss upload"); });
  EXPECT_NE(w.find("IMR"), std::string::npos) << w;
}
