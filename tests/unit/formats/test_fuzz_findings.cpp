// The inputs the fuzz targets of tests/fuzz found in the format readers,
// each reproduced (README "Fuzzing and sanitizers"): every one must end in
// the reader's InputError naming the file and the record, the same from the
// upload check (check_imu_stream) and from the processing's reader.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "engine/core/error.hpp"
#include "engine/formats/imr.hpp"
#include "engine/formats/rtklib_pos.hpp"
#include "engine/formats/series_check.hpp"
#include "engine/formats/series_files.hpp"
#include "engine/formats/sgb.hpp"
#include "tests/unit/test_support.hpp"

using namespace strapgrav;
using strapgrav::test::error_of;
using strapgrav::test::file_bytes;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("strapgrav-fuzz-findings-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

std::vector<ImuSample> samples(int n) {
  std::vector<ImuSample> out;
  for (int k = 1; k <= n; ++k) {
    ImuSample s;
    s.time_s = 1000.0 + 0.01 * k;
    s.dv_mps = {1e-4, -2e-4, -0.0981};
    s.dtheta_rad = {1e-7, 2e-7, 3e-7};
    out.push_back(s);
  }
  return out;
}

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

/// The upload check's message for `bytes` (its InputError, "no error" when accepted).
std::string check_message(const std::string& bytes) {
  return error_of([&] {
    std::istringstream in(bytes);
    (void)check_imu_stream(in, "upload");
  });
}

}  // namespace

// fuzz_sgb: a 64-byte SGB header claiming 2^40 records made read_sgb reserve
// them (std::length_error / bad_alloc, or an ASan allocation-size-too-big)
// before reading a byte; the file is now read and refused at its end.
TEST(FuzzFindings, SgbRecordCountBeyondTheFileIsAnInputErrorNotAnAllocation) {
  const fs::path d = temp_dir();
  write_sgb(SgbHeader{}, samples(2), (d / "a.sgb").string());
  std::string bytes = file_bytes(d / "a.sgb");
  const std::uint64_t claimed = std::uint64_t{1} << 40;
  std::memcpy(bytes.data() + 24, &claimed, sizeof claimed);
  write_bytes(d / "claims.sgb", bytes);
  const std::string m = error_of([&] { (void)read_sgb((d / "claims.sgb").string()); });
  EXPECT_NE(m.find("SGB file ends after 2 records, its header says 1099511627776"), std::string::npos) << m;
  EXPECT_NE(error_of([&] { (void)read_imu_file((d / "claims.sgb").string()); }).find("header says"), std::string::npos);
  EXPECT_NE(check_message(bytes).find("header says"), std::string::npos);
  // A count the file holds is still read (and reserved) as before.
  EXPECT_EQ(read_sgb((d / "a.sgb").string()).size(), 2u);
  fs::remove_all(d);
}

// fuzz_imr: an IMR file of rates whose first time tag is -1e308 s gave a
// sample whose increments (rate × interval) were infinite, accepted by the
// upload check and handed to the mechanization; a huge scale factor does the
// same with increments. Both are now refused at the record.
TEST(FuzzFindings, ImrIncrementsThatOverflowAreRefusedAtTheRecord) {
  const fs::path d = temp_dir();
  ImrHeader h;
  h.rate_hz = 100.0;
  h.gyro_increments = h.accel_increments = false;
  h.gyro_scale = std::ldexp(1.0, -20);
  h.accel_scale = std::ldexp(1.0, -16);
  write_imr(h, samples(3), (d / "rates.imr").string());
  std::string rates = file_bytes(d / "rates.imr");
  ASSERT_EQ(check_message(rates), "no error");
  const double far_past_s = -1.0e308;  // × the 9.81 m/s² of z: beyond double range
  std::memcpy(rates.data() + kImrHeaderBytes, &far_past_s, sizeof far_past_s);
  const std::string m = error_of([&] { (void)read_imr_bytes(rates, "rates.imr"); });
  EXPECT_NE(m.find("rates.imr: IMR record 2: an increment is not a finite number"), std::string::npos) << m;
  EXPECT_NE(check_message(rates).find("upload: IMR record 2: an increment is not a finite number"), std::string::npos)
      << check_message(rates);

  h.gyro_increments = h.accel_increments = true;
  write_imr(h, samples(3), (d / "inc.imr").string());
  std::string inc = file_bytes(d / "inc.imr");
  const double huge_scale = 1e305;  // positive and finite: the header check passes
  std::memcpy(inc.data() + 41, &huge_scale, sizeof huge_scale);
  EXPECT_NE(error_of([&] { (void)read_imr_bytes(inc, "inc.imr"); }).find("IMR record 1: an increment is not a finite"),
            std::string::npos);
  fs::remove_all(d);
}

namespace {

/// A .pos text of one llh solution with velocities: `sigmas` are the six
/// columns sdn … sdun, `vsigmas` the six sdvn … sdvun, `q` the quality flag.
std::string pos_line(const std::string& q, const std::string& sigmas, const std::string& vel,
                     const std::string& vsigmas) {
  return "%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  "
         "sdne(m)  sdeu(m)  sdun(m) age(s)  ratio    vn(m/s)    ve(m/s)    vu(m/s)      sdvn     sdve     sdvu    "
         "sdvne    sdveu    sdvun\n"
         "2011/09/14 01:46:40.000000   52.38 9.71 1200.0 " + q + " 10 " + sigmas + " 0.00 999.9 " + vel + " " +
         vsigmas + "\n";
}

}  // namespace

// fuzz_rtklib_pos: RTKLIB (and write_rtklib_pos) write 0 for a σ not
// estimated; the reader handed 0 (and negative σ) to the filter, which
// refused the fix mid-run with std::invalid_argument after the upload had
// been accepted. 0 now reads as absent (the config's default σ applies), a
// negative σ is refused at the line, by the reader and by the upload check.
TEST(FuzzFindings, PosSigmaZeroIsAbsentAndNegativeIsRefused) {
  const std::string given = "0.02 0.02 0.04 0 0 0", vel = "60.0 1.5 0.2";
  const PosFile p = read_rtklib_pos_text(pos_line("1", given, vel, "0.0100 0.0000 0.00 0 0 0"), "a.pos");
  ASSERT_EQ(p.fixes.size(), 1u);
  EXPECT_DOUBLE_EQ(p.fixes[0].sigma_vel_ned_mps.x(), 0.01);
  EXPECT_TRUE(std::isnan(p.fixes[0].sigma_vel_ned_mps.y()));
  EXPECT_TRUE(std::isnan(p.fixes[0].sigma_vel_ned_mps.z()));
  EXPECT_DOUBLE_EQ(p.fixes[0].sigma_pos_ned_m.z(), 0.04);

  const std::string negative = pos_line("1", "0.02 -0.02 0.04 0 0 0", vel, "0.01 0.01 0.02 0 0 0");
  EXPECT_NE(error_of([&] { (void)read_rtklib_pos_text(negative, "b.pos"); }).find("b.pos:2: sde: a sigma must be >= 0"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              std::istringstream in(negative);
              (void)check_gnss_stream(in, "upload");
            }).find("upload:2: sde: a sigma must be >= 0"),
            std::string::npos);
}

// fuzz_rtklib_pos (UBSan): a quality flag of 8.9e54 was converted to int
// (undefined behaviour); Q must be an integer 0-255. from_chars also read
// "inf" and "nan": an infinite velocity became "no velocity" without a word.
TEST(FuzzFindings, PosQualityFlagAndNonFiniteNumbersAreRefusedAtTheLine) {
  const std::string sig = "0.02 0.02 0.04 0 0 0", vel = "60.0 1.5 0.2", vsig = "0.01 0.01 0.02 0 0 0";
  EXPECT_NE(error_of([&] { (void)read_rtklib_pos_text(pos_line("8.9e54", sig, vel, vsig), "q.pos"); })
                .find("q.pos:2: Q: the quality flag must be an integer 0-255, got '8.9e54'"),
            std::string::npos);
  EXPECT_NE(error_of([&] { (void)read_rtklib_pos_text(pos_line("1.5", sig, vel, vsig), "q.pos"); })
                .find("quality flag must be an integer"),
            std::string::npos);
  EXPECT_NE(error_of([&] { (void)read_rtklib_pos_text(pos_line("1", sig, "inf 1.5 0.2", vsig), "v.pos"); })
                .find("v.pos:2: vn: not finite: 'inf'"),
            std::string::npos);
}
