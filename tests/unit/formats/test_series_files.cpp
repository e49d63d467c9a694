// IMU and GNSS files recognised by their content (engine/formats/series_files).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <unistd.h>

#include "engine/core/error.hpp"
#include "engine/formats/series_files.hpp"
#include "engine/formats/series_io.hpp"
#include "tests/unit/test_support.hpp"

using strapgrav::test::error_of;

using namespace strapgrav;
namespace fs = std::filesystem;

namespace {

std::vector<ImuSample> samples(std::size_t n) {
  std::vector<ImuSample> s(n);
  for (std::size_t k = 0; k < n; ++k) {
    s[k].time_s = 345600.0 + 0.01 * static_cast<double>(k + 1);
    s[k].dv_mps = {1e-3 * static_cast<double>(k % 7), -2e-3, -0.0981};
    s[k].dtheta_rad = {1e-6, -2e-6 * static_cast<double>(k % 5), 7e-7};
    s[k].temp_c = 30.0 + 0.01 * static_cast<double>(k);
  }
  return s;
}


}  // namespace

TEST(SeriesFiles, EveryImuFormatIsFoundByContentWhateverTheName) {
  const fs::path d = fs::temp_directory_path() / ("strapgrav-sf-" + std::to_string(::getpid()));
  fs::create_directories(d);
  const auto in = samples(500);
  for (ImuFormat f : {ImuFormat::kCsv, ImuFormat::kSgb, ImuFormat::kImr}) {
    const std::string path = (d / "flight.dat").string();  // the name says nothing
    write_imu_file(path, f, in);
    ImuFormat found = ImuFormat::kCsv;
    const auto out = read_imu_file(path, &found);
    EXPECT_EQ(found, f);
    ASSERT_EQ(out.size(), in.size()) << to_string(f);
    EXPECT_EQ(out.back().time_s, in.back().time_s) << to_string(f);
    EXPECT_NEAR(out.back().dv_mps.z(), in.back().dv_mps.z(), 1e-8) << to_string(f);
    std::ifstream bin(path, std::ios::binary);
    const std::string bytes(std::istreambuf_iterator<char>(bin), {});
    EXPECT_EQ(read_imu_bytes(bytes, "upload 3 (imu)").size(), in.size()) << to_string(f);
  }
  fs::remove_all(d);
}

TEST(SeriesFiles, MessagesSayWhatWasFound) {
  const std::string tab = "time_s\tdvx_mps\tdvy_mps\n1\t2\t3\n";
  EXPECT_NE(error_of([&] { (void)read_imu_bytes(tab, "imu.csv"); }).find("tab-separated"), std::string::npos);
  const std::string semi = "time_s;dvx_mps;dvy_mps\n1;2;3\n";
  EXPECT_NE(error_of([&] { (void)read_imu_bytes(semi, "imu.csv"); }).find("';'-separated"), std::string::npos);
  const std::string gnss = "time_s,lat_deg,lon_deg,h_m\n1,50,10,100\n";
  const std::string swapped = error_of([&] { (void)read_imu_bytes(gnss, "gnss.csv"); });
  EXPECT_NE(swapped.find("GNSS file"), std::string::npos) << swapped;
  EXPECT_NE(swapped.find("swapped"), std::string::npos) << swapped;
  const std::string imu = "time_s,dvx_mps,dvy_mps,dvz_mps,dthx_rad,dthy_rad,dthz_rad\n1,0,0,0,0,0,0\n";
  EXPECT_NE(error_of([&] { (void)read_gnss_bytes(imu, "imu.csv"); }).find("swapped"), std::string::npos);
  const std::string junk("\x01\x02\x03\x04garbage", 11);
  const std::string m = error_of([&] { (void)read_imu_bytes(junk, "x.bin"); });
  EXPECT_NE(m.find("tried imu.csv"), std::string::npos) << m;
  EXPECT_NE(m.find("binary, first bytes 01 02 03 04"), std::string::npos) << m;
  EXPECT_NE(error_of([&] { (void)read_imu_bytes("", "empty"); }).find("empty"), std::string::npos);
}

TEST(SeriesFiles, ByteOrderMarkIsAcceptedAndMissingColumnsSayWhatWasFound) {
  const std::string imu = "time_s,dvx_mps,dvy_mps,dvz_mps,dthx_rad,dthy_rad,dthz_rad\n1,0,0,0,0,0,0\n2,0,0,0,0,0,0\n";
  EXPECT_EQ(read_imu_bytes("\xEF\xBB\xBF" + imu, "bom.csv").size(), 2u);
  const std::string tab = "time\tdvx\n1\t2\n";
  std::istringstream in(tab);
  const std::string m = error_of([&] { (void)read_imu_csv(in, "imu.txt"); });
  EXPECT_NE(m.find("missing required column 'time_s' (found columns: time\tdvx; the header is tab-separated"),
            std::string::npos)
      << m;
  std::istringstream in2("t,a,b\n1,2,3\n");
  EXPECT_NE(error_of([&] { (void)read_imu_csv(in2, "imu.csv"); }).find("found columns: t, a, b"), std::string::npos);
}
