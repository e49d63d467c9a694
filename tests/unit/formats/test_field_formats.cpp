// Field formats: Waypoint IMR, strapgrav's SGB, RTKLIB .pos, GPS time.
#include <gtest/gtest.h>

#include <GeographicLib/Geocentric.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <unistd.h>

#include "engine/core/error.hpp"
#include "engine/core/units.hpp"
#include "engine/formats/gps_time.hpp"
#include "engine/formats/imr.hpp"
#include "engine/formats/rtklib_pos.hpp"
#include "engine/formats/sgb.hpp"

using namespace strapgrav;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("strapgrav-formats-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// 200 Hz samples of a vehicle in level flight with some motion, from GPS second of week 345600.
std::vector<ImuSample> flight_samples(std::size_t n, bool temperature) {
  std::mt19937 rng(2);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<ImuSample> s(n);
  for (std::size_t k = 0; k < n; ++k) {
    s[k].time_s = 345600.0 + static_cast<double>(k + 1) * 0.005;
    s[k].dv_mps = Eigen::Vector3d(0.01 * n01(rng), 0.01 * n01(rng), -9.81 * 0.005 + 0.01 * n01(rng));
    s[k].dtheta_rad = Eigen::Vector3d(1e-4 * n01(rng), 1e-4 * n01(rng), 7.3e-5 * 0.005 + 1e-5 * n01(rng));
    s[k].temp_c = temperature ? 35.0 + 1e-3 * static_cast<double>(k) : kNaN;
  }
  return s;
}

/// Realistic IMR scale factors: 2^-33 rad and 2^-27 m/s per count (LN-200-like).
ImrHeader imr_header() {
  ImrHeader h;
  h.rate_hz = 200.0;
  h.gyro_scale = std::ldexp(1.0, -33) / kDeg_rad;  // deg per count
  h.accel_scale = std::ldexp(1.0, -27);            // m/s per count
  h.imu_name = "LN200-TEST";
  h.program_name = "strapgrav test";
  return h;
}

}  // namespace

TEST(GpsTime, CalendarWeeksAndLeapSeconds) {
  EXPECT_EQ(days_from_civil(1980, 1, 6), 3657);
  EXPECT_EQ(gps_seconds_of_calendar(1980, 1, 6, 0, 0, 0.0), 0.0);
  EXPECT_EQ(gps_seconds_of_calendar(2017, 1, 1, 0, 0, 0.0), 1167264000.0);
  EXPECT_EQ(gps_seconds_of_week(1930, 0.0), 1930 * 604800.0);
  EXPECT_EQ(gps_minus_utc_s(gps_seconds_of_calendar(2016, 12, 31, 23, 59, 0.0)), 17.0);
  EXPECT_EQ(gps_minus_utc_s(gps_seconds_of_calendar(2017, 1, 1, 0, 0, 18.0)), 18.0);
  EXPECT_EQ(gps_minus_utc_s(gps_seconds_of_calendar(1980, 6, 1, 0, 0, 0.0)), 0.0);
}

TEST(Imr, IncrementsRoundTripThroughCounts) {
  const fs::path d = temp_dir();
  const auto in = flight_samples(1000, false);
  const ImrHeader h = imr_header();
  write_imr(h, in, (d / "a.imr").string());
  EXPECT_EQ(fs::file_size(d / "a.imr"), kImrHeaderBytes + 1000 * kImrRecordBytes);
  const ImrFile f = read_imr((d / "a.imr").string());
  ASSERT_EQ(f.samples.size(), in.size());
  EXPECT_EQ(f.header.imu_name, "LN200-TEST");
  EXPECT_TRUE(f.header.gyro_increments);
  const double gs = h.gyro_scale * kDeg_rad;
  for (std::size_t k = 0; k < in.size(); ++k) {
    EXPECT_EQ(f.samples[k].time_s, in[k].time_s);
    EXPECT_LE((f.samples[k].dv_mps - in[k].dv_mps).cwiseAbs().maxCoeff(), 0.5 * h.accel_scale * (1 + 1e-9));
    EXPECT_LE((f.samples[k].dtheta_rad - in[k].dtheta_rad).cwiseAbs().maxCoeff(), 0.5 * gs * (1 + 1e-9));
    EXPECT_TRUE(std::isnan(f.samples[k].temp_c));
  }
  // The writer's output reads back bit-exactly: written again, the same bytes.
  write_imr(f.header, f.samples, (d / "b.imr").string());
  EXPECT_EQ(bytes_of(d / "a.imr"), bytes_of(d / "b.imr"));
  EXPECT_EQ(read_imr_bytes(bytes_of(d / "a.imr"), "upload").samples.back().dv_mps, f.samples.back().dv_mps);
  fs::remove_all(d);
}

TEST(Imr, RatesCoverTheIntervalFromTheirTimeTag) {
  const fs::path d = temp_dir();
  const auto in = flight_samples(400, false);
  ImrHeader h = imr_header();
  h.gyro_increments = h.accel_increments = false;
  h.gyro_scale = 1e-6;     // deg/s per count
  h.accel_scale = 1e-5;    // m/s² per count
  write_imr(h, in, (d / "r.imr").string());
  const ImrFile f = read_imr((d / "r.imr").string());
  ASSERT_EQ(f.samples.size(), in.size());
  for (std::size_t k = 0; k < in.size(); ++k) {
    EXPECT_EQ(f.samples[k].time_s, in[k].time_s);
    EXPECT_NEAR(f.samples[k].dv_mps.z(), in[k].dv_mps.z(), 0.5 * h.accel_scale * 0.005 * (1 + 1e-6));
  }
  write_imr(f.header, f.samples, (d / "r2.imr").string());
  EXPECT_EQ(bytes_of(d / "r.imr"), bytes_of(d / "r2.imr"));
  fs::remove_all(d);
}

TEST(Imr, AxesAreRightForwardUpAndBecomeFrd) {
  const fs::path d = temp_dir();
  ImrHeader h = imr_header();
  h.gyro_scale = 1.0 / kDeg_rad;  // 1 rad per count
  h.accel_scale = 1.0;
  // One record: gyro (1, 2, 3) and accelerometer (4, 5, 6) counts in x right, y forward, z up.
  std::string bytes(kImrHeaderBytes + kImrRecordBytes, '\0');
  write_imr(h, {}, (d / "h.imr").string());
  const std::string hdr = bytes_of(d / "h.imr");
  std::memcpy(bytes.data(), hdr.data(), kImrHeaderBytes);
  const double t = 1000.0;
  const std::int32_t c[6] = {1, 2, 3, 4, 5, 6};
  std::memcpy(bytes.data() + kImrHeaderBytes, &t, 8);
  std::memcpy(bytes.data() + kImrHeaderBytes + 8, c, sizeof c);
  const ImrFile f = read_imr_bytes(bytes, "rfu");
  ASSERT_EQ(f.samples.size(), 1u);
  EXPECT_EQ(f.samples[0].dtheta_rad, Eigen::Vector3d(2, 1, -3));
  EXPECT_EQ(f.samples[0].dv_mps, Eigen::Vector3d(5, 4, -6));
  fs::remove_all(d);
}

TEST(Imr, MotorolaLegacyAndUtcVariants) {
  const fs::path d = temp_dir();
  const auto in = flight_samples(50, false);
  const ImrHeader h = imr_header();
  write_imr(h, in, (d / "le.imr").string());
  const std::string le = bytes_of(d / "le.imr");
  const ImrFile ref = read_imr_bytes(le, "le");

  // Big endian: every field and record swapped, the byte-order flag 1.
  std::string be = le;
  auto swap = [&](std::size_t at, std::size_t n) { std::reverse(be.begin() + static_cast<long>(at), be.begin() + static_cast<long>(at + n)); };
  be[8] = 1;
  for (std::size_t at : {9, 25, 33, 41, 57}) swap(at, 8);
  for (std::size_t at : {17, 21, 49, 53, 146, 150, 154}) swap(at, 4);
  for (std::size_t r = 0; r < in.size(); ++r) {
    const std::size_t base = kImrHeaderBytes + r * kImrRecordBytes;
    swap(base, 8);
    for (std::size_t i = 0; i < 6; ++i) swap(base + 8 + 4 * i, 4);
  }
  const ImrFile fb = read_imr_bytes(be, "be");
  ASSERT_EQ(fb.samples.size(), ref.samples.size());
  EXPECT_TRUE(fb.header.big_endian);
  for (std::size_t k = 0; k < ref.samples.size(); ++k) {
    EXPECT_EQ(fb.samples[k].time_s, ref.samples[k].time_s);
    EXPECT_EQ(fb.samples[k].dv_mps, ref.samples[k].dv_mps);
    EXPECT_EQ(fb.samples[k].dtheta_rad, ref.samples[k].dtheta_rad);
  }

  // Legacy (version 7): the fields from offset 49 are undefined (here junk).
  std::string legacy = le;
  const double v7 = 7.0;
  std::memcpy(legacy.data() + 9, &v7, 8);
  for (std::size_t i = 49; i < 158; ++i) legacy[i] = static_cast<char>(0xA5);
  const ImrFile fl = read_imr_bytes(legacy, "legacy");
  EXPECT_TRUE(fl.header.legacy());
  EXPECT_EQ(fl.samples.front().time_s, ref.samples.front().time_s);

  // UTC time tags: GPS time is 18 s later.
  std::string utc = le;
  const std::int32_t one = 1;
  std::memcpy(utc.data() + 49, &one, 4);
  EXPECT_EQ(read_imr_bytes(utc, "utc").samples.front().time_s, ref.samples.front().time_s + 18.0);
  fs::remove_all(d);
}

TEST(Imr, BadFilesAreRefusedNamingWhatIsWrong) {
  const fs::path d = temp_dir();
  write_imr(imr_header(), flight_samples(10, false), (d / "a.imr").string());
  const std::string good = bytes_of(d / "a.imr");
  auto message = [](const std::string& bytes) {
    try {
      (void)read_imr_bytes(bytes, "up.imr");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(good.substr(0, good.size() - 5)).find("up.imr: IMR record 10: truncated"), std::string::npos);
  EXPECT_NE(message("time_s,dvx_mps\n1,2\n").find("not an IMR file"), std::string::npos);
  std::string zero = good;
  std::memset(zero.data() + 33, 0, 8);
  EXPECT_NE(message(zero).find("gyro scale factor"), std::string::npos);
  std::string back = good;
  std::memcpy(back.data() + kImrHeaderBytes + 3 * kImrRecordBytes, good.data() + kImrHeaderBytes, 8);
  EXPECT_NE(message(back).find("IMR record 4: time tag"), std::string::npos);
  fs::remove_all(d);
}

TEST(Sgb, RoundTripIsBitExact) {
  const fs::path d = temp_dir();
  for (bool temp : {false, true}) {
    const auto in = flight_samples(300000, temp);  // 4.8 blocks of the reader
    SgbHeader h;
    h.has_temperature = temp;
    h.rate_hz = 200.0;
    h.imu = "SIM-0001";
    write_sgb(h, in, (d / "a.sgb").string());
    EXPECT_EQ(fs::file_size(d / "a.sgb"), kSgbHeaderBytes + in.size() * kSgbRecordBytes);
    SgbHeader got;
    const auto out = read_sgb((d / "a.sgb").string(), &got);
    ASSERT_EQ(out.size(), in.size());
    EXPECT_EQ(got.imu, "SIM-0001");
    EXPECT_EQ(got.records, in.size());
    EXPECT_EQ(got.has_temperature, temp);
    for (std::size_t k = 0; k < in.size(); ++k) {
      ASSERT_EQ(std::memcmp(&out[k].time_s, &in[k].time_s, 8), 0);
      ASSERT_EQ(out[k].dv_mps, in[k].dv_mps);
      ASSERT_EQ(out[k].dtheta_rad, in[k].dtheta_rad);
      ASSERT_EQ(std::isnan(out[k].temp_c), !temp);
      if (temp) {
        ASSERT_EQ(out[k].temp_c, in[k].temp_c);
      }
    }
    write_sgb(got, out, (d / "b.sgb").string());
    EXPECT_EQ(bytes_of(d / "a.sgb"), bytes_of(d / "b.sgb"));
    EXPECT_EQ(read_sgb_bytes(bytes_of(d / "a.sgb"), "upload").size(), in.size());
  }
  fs::remove_all(d);
}

TEST(Sgb, BadFilesAreRefusedNamingTheRecord) {
  const fs::path d = temp_dir();
  auto in = flight_samples(100, false);
  write_sgb({}, in, (d / "a.sgb").string());
  const std::string good = bytes_of(d / "a.sgb");
  auto message = [&](const std::string& bytes) {
    std::ofstream(d / "x.sgb", std::ios::binary) << bytes;
    try {
      (void)read_sgb((d / "x.sgb").string());
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(good.substr(0, good.size() - 10)).find("SGB record 100: truncated"), std::string::npos);
  std::string v2 = good;
  v2[8] = 2;
  EXPECT_NE(message(v2).find("SGB version 2"), std::string::npos);
  in[40].time_s = in[39].time_s;
  write_sgb({}, in, (d / "b.sgb").string());
  EXPECT_NE(message(bytes_of(d / "b.sgb")).find("SGB record 41: time_s"), std::string::npos);
  fs::remove_all(d);
}

namespace {

std::vector<GnssFix> track(std::size_t n) {
  std::vector<GnssFix> f(n);
  for (std::size_t k = 0; k < n; ++k) {
    f[k].time_s = 1167264000.0 + 400000.0 + static_cast<double>(k);
    f[k].lat_rad = (50.1 + 1e-4 * static_cast<double>(k)) * kDeg_rad;
    f[k].lon_rad = (10.2 + 2e-4 * static_cast<double>(k)) * kDeg_rad;
    f[k].h_m = 3000.0 + 0.5 * static_cast<double>(k);
    f[k].vel_ned_mps = {11.1, 14.3, -0.5};
    f[k].sigma_pos_ned_m = {0.02, 0.02, 0.04};
    f[k].sigma_vel_ned_mps = {0.01, 0.01, 0.02};
  }
  return f;
}

}  // namespace

TEST(RtklibPos, LlhWithAndWithoutVelocitiesRoundTrip) {
  const fs::path d = temp_dir();
  const auto in = track(100);
  for (bool vel : {false, true}) {
    write_rtklib_pos(in, vel, (d / "a.pos").string());
    EXPECT_TRUE(looks_like_rtklib_pos(bytes_of(d / "a.pos").substr(0, 400)));
    const PosFile p = read_rtklib_pos((d / "a.pos").string());
    ASSERT_EQ(p.fixes.size(), in.size());
    EXPECT_EQ(p.has_velocity, vel);
    EXPECT_EQ(p.time_system, "GPST");
    for (std::size_t k = 0; k < in.size(); ++k) {
      EXPECT_NEAR(p.fixes[k].time_s, in[k].time_s, 1e-6);
      EXPECT_NEAR(p.fixes[k].lat_rad, in[k].lat_rad, 1e-13);
      EXPECT_NEAR(p.fixes[k].h_m, in[k].h_m, 1e-5);
      EXPECT_NEAR(p.fixes[k].sigma_pos_ned_m.z(), 0.04, 1e-9);
      if (vel) {
        EXPECT_NEAR(p.fixes[k].vel_ned_mps.z(), -0.5, 1e-9);
      } else {
        EXPECT_FALSE(p.fixes[k].has_velocity());
      }
    }
  }
  fs::remove_all(d);
}

TEST(RtklibPos, EcefWeekSecondsUtcDmsAndQuality) {
  // ECEF of a known point, as rnx2rtkp writes it (week/seconds, UTC).
  double x, y, z;
  GeographicLib::Geocentric::WGS84().Forward(50.5, 10.25, 1234.5, x, y, z);
  std::ostringstream s;
  s.precision(15);
  s << "% program   : RTKPOST ver.2.4.3\n"
       "%  UTC                 x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   sdy(m)   sdz(m)  "
       "sdxy(m)  sdyz(m)  sdzx(m) age(s)  ratio\n";
  s << "2190 345600.000 " << x << ' ' << y << ' ' << z << "   1  12 0.0100 0.0100 0.0100 0.0000 0.0000 0.0000 0.00 99.9\n";
  s << "2190 345601.000 " << x << ' ' << y << ' ' << z << "   5  12 0.0100 0.0100 0.0100 0.0000 0.0000 0.0000 0.00 99.9\n";
  const PosFile p = read_rtklib_pos_text(s.str(), "ecef.pos");
  ASSERT_EQ(p.fixes.size(), 1u);
  EXPECT_EQ(p.rejected_q, 1u);
  EXPECT_TRUE(p.ecef);
  EXPECT_NEAR(p.fixes[0].lat_rad / kDeg_rad, 50.5, 1e-10);
  EXPECT_NEAR(p.fixes[0].lon_rad / kDeg_rad, 10.25, 1e-10);
  EXPECT_NEAR(p.fixes[0].h_m, 1234.5, 1e-6);
  EXPECT_NEAR(p.fixes[0].sigma_pos_ned_m.norm(), std::sqrt(3.0) * 0.01, 1e-9);
  EXPECT_EQ(p.fixes[0].time_s, 2190 * 604800.0 + 345600.0 + 18.0);  // UTC → GPS

  const std::string dms =
      "%  GPST                  latitude(d'\")   longitude(d'\")  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  "
      "sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n"
      "2026/12/20 14:00:00.000  -33 26 24.0000  -70 39 00.0000   520.0000   2  9 0.01 0.01 0.02 0 0 0 0 0\n";
  const PosFile q = read_rtklib_pos_text(dms, "dms.pos");
  ASSERT_EQ(q.fixes.size(), 1u);
  EXPECT_NEAR(q.fixes[0].lat_rad / kDeg_rad, -33.44, 1e-12);
  EXPECT_NEAR(q.fixes[0].lon_rad / kDeg_rad, -70.65, 1e-12);
  EXPECT_EQ(q.fixes[0].time_s, gps_seconds_of_calendar(2026, 12, 20, 14, 0, 0.0));
}

TEST(RtklibPos, BadFilesAreRefusedNamingTheLine) {
  auto message = [](const std::string& text) {
    try {
      (void)read_rtklib_pos_text(text, "f.pos");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string head =
      "%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  "
      "sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n";
  EXPECT_NE(message(head + "2026/12/20 14:00:00.000 50.1 10.2 x 1 9 0 0 0 0 0 0 0 0\n").find("f.pos:2: height"),
            std::string::npos);
  EXPECT_NE(message(head + "2026/12/20 14:00:01.000 50.1 10.2 1 1 9 0 0 0 0 0 0 0 0\n"
                           "2026/12/20 14:00:00.000 50.1 10.2 1 1 9 0 0 0 0 0 0 0 0\n")
                .find("f.pos:3: time does not increase"),
            std::string::npos);
  EXPECT_NE(message("% height     : geodetic\n" + head).find("geodetic"), std::string::npos);
  EXPECT_NE(message(head + "2026/12/20 14:00:00.000 50.1 10.2 1 5 9 0 0 0 0 0 0 0 0\n").find("no solution kept"),
            std::string::npos);
  EXPECT_NE(message("2026/12/20 14:00:00.000 50.1 10.2 1 1 9\n").find("before the column header"), std::string::npos);
}
