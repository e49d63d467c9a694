/**
 * @file write_seed_corpus.cpp
 * @brief Writes the seed corpora of the fuzz targets (corpus/<target>/)
 *        with strapgrav's own writers: a few valid files of each format and
 *        configuration, and edge cases made from them (truncated, header
 *        only, one record). Run by tests/fuzz/make_seed_corpus.sh; the
 *        corpora are committed, so CI does not run it.
 *
 * Usage: write_seed_corpus DIR (DIR/fuzz_imu_csv/... are created).
 */
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "engine/core/units.hpp"
#include "engine/formats/imr.hpp"
#include "engine/formats/rtklib_pos.hpp"
#include "engine/formats/series_files.hpp"
#include "engine/formats/series_io.hpp"
#include "engine/formats/sgb.hpp"
#include "engine/processing/processing_config.hpp"
#include "engine/processing/processing_config_example.hpp"
#include "engine/simulation/campaign_scenario.hpp"
#include "engine/simulation/lab_scenario.hpp"
#include "engine/simulation/scenario.hpp"

namespace fs = std::filesystem;
using namespace strapgrav;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void put(const fs::path& p, const std::string& bytes) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << bytes;
}

/// Five samples at 100 Hz, a level IMU at rest (gravity on −z FRD… as Δv on z), optionally with temperature.
std::vector<ImuSample> imu_samples(bool temperature) {
  std::vector<ImuSample> out;
  for (int k = 1; k <= 5; ++k) {
    ImuSample s;
    s.time_s = 1.0e9 + 0.01 * k;
    s.dv_mps = {1e-5 * k, -2e-5, -0.0981};
    s.dtheta_rad = {1e-7, -3e-7 * k, 7.29e-7};
    if (temperature) s.temp_c = 21.5 + 0.01 * k;
    out.push_back(s);
  }
  return out;
}

/// Four fixes at 1 Hz near 52° N, with velocities and σ.
std::vector<GnssFix> gnss_fixes() {
  std::vector<GnssFix> out;
  for (int k = 0; k < 4; ++k) {
    GnssFix f;
    f.time_s = 1.0e9 + k;
    f.lat_rad = (52.38 + 1e-5 * k) * kDeg_rad;
    f.lon_rad = 9.71 * kDeg_rad;
    f.h_m = 1200.0 + 0.1 * k;
    f.vel_ned_mps = {60.0, 1.5, -0.2};
    f.sigma_pos_ned_m = {0.02, 0.02, 0.04};
    f.sigma_vel_ned_mps = {0.01, 0.01, 0.02};
    out.push_back(f);
  }
  return out;
}

/// The IMU seeds of one format: written files, then truncated and header-only cuts.
void imu_corpus(const fs::path& dir, ImuFormat format, std::size_t header_bytes) {
  const fs::path tmp = dir / "tmp.bin";
  fs::create_directories(dir);
  for (bool temp : {false, true}) {
    write_imu_file(tmp.string(), format, imu_samples(temp));
    const std::string bytes = slurp(tmp);
    const std::string tag = temp ? "temp" : "plain";
    put(dir / ("valid_" + tag), bytes);
    put(dir / ("truncated_" + tag), bytes.substr(0, bytes.size() - 7));
    if (!temp) put(dir / "header_only", bytes.substr(0, std::min(header_bytes, bytes.size())));
  }
  fs::remove(tmp);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: write_seed_corpus DIR\n";
    return 2;
  }
  const fs::path root = argv[1];
  // IMU: imu.csv (header line), SGB (64-byte header), IMR (512-byte header).
  imu_corpus(root / "fuzz_imu_csv", ImuFormat::kCsv, 60);
  imu_corpus(root / "fuzz_sgb", ImuFormat::kSgb, kSgbHeaderBytes);
  imu_corpus(root / "fuzz_imr", ImuFormat::kImr, kImrHeaderBytes);
  {
    // IMR with rates instead of increments (the other reading of the records).
    ImrHeader h;
    h.rate_hz = 100.0;
    h.gyro_increments = h.accel_increments = false;
    h.gyro_scale = std::ldexp(1.0, -20) / kDeg_rad;
    h.accel_scale = std::ldexp(1.0, -16);
    std::vector<ImuSample> sow = imu_samples(false);
    for (ImuSample& s : sow) s.time_s -= 999993600.0;  // seconds of the week
    const fs::path p = root / "fuzz_imr" / "valid_rates";
    write_imr(h, sow, p.string());
  }
  // GNSS CSV: the first byte selects the layout (fuzz_gnss_csv.cpp): 0 gnss.csv, 1 tab export, 2 ';', 3 blanks.
  {
    const fs::path dir = root / "fuzz_gnss_csv";
    fs::create_directories(dir);
    const fs::path tmp = dir / "tmp.csv";
    GnssCsvWriter w(tmp.string());
    for (const GnssFix& f : gnss_fixes()) w.write(f);
    w.close();
    const std::string csv = slurp(tmp);
    fs::remove(tmp);
    put(dir / "gnss_csv", std::string(1, '\0') + csv);
    put(dir / "gnss_csv_truncated", std::string(1, '\0') + csv.substr(0, csv.size() / 2));
    put(dir / "gnss_csv_header_only", std::string(1, '\0') + csv.substr(0, csv.find('\n') + 1));
    std::string semi = csv;
    for (char& c : semi)
      if (c == ',') c = ';';
    put(dir / "semicolon", std::string(1, '\2') + semi);
    put(dir / "grafnav_tab", std::string(1, '\1') +
                                 "GPSTime\tLatitude\tLongitude\tH-Ell\tVNorth\tVEast\tVDown\n"
                                 "1000000000.0\t52.38\t9.71\t1200.0\t60.0\t1.5\t-0.2\n"
                                 "1000000001.0\t52.38001\t9.71\t1200.1\t60.0\t1.5\t-0.2\n");
    put(dir / "blanks", std::string(1, '\3') +
                            "t lat_deg lon_deg height\n1000000000.0  52.38 9.71 1200.0\n"
                            "1000000001.0\t52.38001 9.71   1200.1\n");
  }
  // RTKLIB .pos: the first byte selects the quality flags kept (fuzz_rtklib_pos.cpp).
  {
    const fs::path dir = root / "fuzz_rtklib_pos";
    fs::create_directories(dir);
    for (bool vel : {false, true}) {
      const fs::path tmp = dir / "tmp.pos";
      write_rtklib_pos(gnss_fixes(), vel, tmp.string());
      const std::string pos = slurp(tmp);
      fs::remove(tmp);
      put(dir / (vel ? "llh_velocity" : "llh"), std::string(1, '\0') + pos);
      if (vel) put(dir / "llh_truncated", std::string(1, '\0') + pos.substr(0, pos.size() * 2 / 3));
    }
    put(dir / "ecef_week_utc", std::string(1, '\1') +
                                   "% program   : RTKPOST ver.2.4.3\n"
                                   "%  UTC                 x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   "
                                   "sdy(m)   sdz(m)  sdxy(m)  sdyz(m)  sdzx(m) age(s)  ratio\n"
                                   "2190 345600.000 4051158.83 733050.27 4895436.54   1  12 0.0100 0.0100 0.0100 "
                                   "0.0000 0.0000 0.0000 0.00 99.9\n"
                                   "2190 345601.000 4051158.83 733050.27 4895436.54   5  12 0.0100 0.0100 0.0100 "
                                   "0.0000 0.0000 0.0000 0.00 99.9\n");
    put(dir / "dms_gpst", std::string(1, '\2') +
                              "%  GPST                  latitude(d'\")   longitude(d'\")  height(m)   Q  ns   sdn(m)   "
                              "sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n"
                              "2026/12/20 14:00:00.000  -33 26 24.0000  -70 39 00.0000   520.0000   1  9 0.01 0.01 "
                              "0.02 0 0 0 0 0\n");
  }
  // Processing configs: the commented example, the defaults as written, a GNSS export layout.
  {
    const fs::path dir = root / "fuzz_processing_config";
    put(dir / "example", processing_config_example_text());
    ProcessingConfig c;
    put(dir / "defaults", to_json(c).dump(1));
    c.gnss_csv.columns = {{"time_s", "GPSTime"}, {"lat_deg", "Latitude"}};
    c.gnss_csv.delimiter = '\t';
    put(dir / "gnss_columns", to_json(c).dump());
  }
  // Scenarios: the three commented examples and their defaults as written.
  {
    const fs::path dir = root / "fuzz_scenario";
    put(dir / "scenario_example", scenario_example_text());
    put(dir / "lab_example", lab_scenario_example_text());
    put(dir / "campaign_example", campaign_scenario_example_text());
    put(dir / "scenario_defaults", to_json(Scenario{}).dump());
  }
  return 0;
}
