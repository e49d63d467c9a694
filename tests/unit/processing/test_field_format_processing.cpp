// One simulated flight through every input format (issue 12's round trips):
// its IMU as SGB and as Waypoint IMR (navigation-grade scale factors, GPS
// seconds of week), its GNSS as RTKLIB .pos with and without velocities;
// each processes to the product of the CSV route.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "engine/formats/gps_time.hpp"
#include "engine/formats/gravity_csv.hpp"
#include "engine/formats/rtklib_pos.hpp"
#include "engine/formats/series_io.hpp"
#include "tests/unit/cli_runner.hpp"

using namespace strapgrav;
namespace fs = std::filesystem;

namespace {

/// Runs `strapgrav ARGS` and fails the test on a non-zero exit.
void cli(const std::string& args) {
  int status = 0;
  const std::string out = test::run_cli(args, &status);
  ASSERT_EQ(status, 0) << "strapgrav " << args << "\n" << out;
}

/// Largest |dgd| difference of two products on common rows (times matched
/// after removing `offset_s` from the second's), and the rows compared.
double max_dgd_difference(const std::vector<ProductRow>& a, const std::vector<ProductRow>& b, double offset_s,
                          std::size_t* compared) {
  double worst = 0.0;
  *compared = 0;
  std::size_t j = 0;
  for (const ProductRow& r : a) {
    while (j < b.size() && b[j].time_s + offset_s < r.time_s - 1e-6) ++j;
    if (j == b.size()) break;
    if (std::abs(b[j].time_s + offset_s - r.time_s) > 1e-6) continue;
    if (!std::isfinite(r.dg_mgal.z()) || !std::isfinite(b[j].dg_mgal.z())) continue;
    worst = std::max(worst, std::abs(r.dg_mgal.z() - b[j].dg_mgal.z()));
    ++*compared;
  }
  return worst;
}

}  // namespace

TEST(FieldFormatProcessing, SgbImrAndPosRoutesGiveTheCsvProduct) {
  const fs::path d = fs::temp_directory_path() / ("strapgrav-ffp-" + std::to_string(::getpid()));
  fs::remove_all(d);
  const std::string sim = (d / "sim").string();
  cli("simulate --scenario " + std::string(STRAPGRAV_SOURCE_DIR) + "/tests/data/short_survey.json --out " + sim +
      " --quiet");
  const std::string config = " --config " + sim + "/config.json --quiet";
  auto process = [&](const std::string& imu, const std::string& gnss, const std::string& out) {
    cli("process --imu " + imu + " --gnss " + gnss + config + " --out " + (d / out).string());
    return read_gravity_csv((d / out / "gravity.csv").string());
  };
  const auto csv = process(sim + "/imu.csv", sim + "/gnss.csv", "csv");
  ASSERT_GT(csv.size(), 3000u);
  // Rows with a product (δg_D is empty where the filter has no support).
  std::size_t with_product = 0;
  for (const ProductRow& r : csv) with_product += std::isfinite(r.dg_mgal.z()) ? 1 : 0;
  ASSERT_GT(with_product, csv.size() / 2);

  // IMU as SGB: bit-exact samples, the identical product.
  cli("convert --in " + sim + "/imu.csv --out " + (d / "imu.sgb").string());
  const auto sgb = process((d / "imu.sgb").string(), sim + "/gnss.csv", "sgb");
  std::size_t n = 0;
  EXPECT_EQ(max_dgd_difference(csv, sgb, 0.0, &n), 0.0);
  EXPECT_GE(n, with_product * 99 / 100);
  EXPECT_EQ(sgb.size(), csv.size());

  // IMU as IMR (int32 counts of 2^-33 rad and 2^-27 m/s, seconds of week):
  // the product in the IMU's time base, within 0.01 mGal.
  cli("convert --in " + sim + "/imu.csv --out " + (d / "imu.imr").string());
  const auto imr = process((d / "imu.imr").string(), sim + "/gnss.csv", "imr");
  const double week_start_s = std::floor(csv.front().time_s / kGpsWeek_s) * kGpsWeek_s;
  EXPECT_LT(imr.front().time_s, kGpsWeek_s);
  const double imr_diff = max_dgd_difference(csv, imr, week_start_s, &n);
  EXPECT_GE(n, with_product * 99 / 100);
  EXPECT_LT(imr_diff, 0.01) << "IMR route, mGal";

  // GNSS as RTKLIB .pos (calendar GPST, σ, with and without outvel): within
  // 0.05 mGal of the CSV route with the same content.
  const std::vector<GnssFix> fixes = read_gnss_csv(sim + "/gnss.csv");
  write_rtklib_pos(fixes, true, (d / "vel.pos").string());
  const auto pos_vel = process(sim + "/imu.csv", (d / "vel.pos").string(), "pos-vel");
  const double pos_vel_diff = max_dgd_difference(csv, pos_vel, 0.0, &n);
  EXPECT_GE(n, with_product * 99 / 100);
  EXPECT_LT(pos_vel_diff, 0.05) << ".pos with velocities, mGal";

  std::vector<GnssFix> no_vel = fixes;
  for (GnssFix& f : no_vel) f.vel_ned_mps = f.sigma_vel_ned_mps = Eigen::Vector3d::Constant(kNaN);
  {
    GnssCsvWriter w((d / "novel.csv").string());
    for (const GnssFix& f : no_vel) w.write(f);
    w.close();
  }
  write_rtklib_pos(no_vel, false, (d / "novel.pos").string());
  const auto csv_novel = process(sim + "/imu.csv", (d / "novel.csv").string(), "csv-novel");
  const auto pos_novel = process(sim + "/imu.csv", (d / "novel.pos").string(), "pos-novel");
  const double pos_novel_diff = max_dgd_difference(csv_novel, pos_novel, 0.0, &n);
  EXPECT_GE(n, with_product * 99 / 100);
  EXPECT_LT(pos_novel_diff, 0.05) << ".pos without velocities, mGal";
  // report.json names the software and every input with its format and SHA-256.
  auto inputs = [&](const std::string& out) {
    std::ifstream in(d / out / "report.json");
    const nlohmann::json r = nlohmann::json::parse(in);
    EXPECT_EQ(r.at("software").at("name"), "strapgrav");
    EXPECT_FALSE(r.at("software").at("version").get<std::string>().empty());
    return r.at("inputs");
  };
  const nlohmann::json in_csv = inputs("csv"), in_sgb = inputs("sgb"), in_pos = inputs("pos-vel");
  ASSERT_EQ(in_csv.size(), 3u);  // imu, gnss, config
  EXPECT_EQ(in_csv[0].at("format"), "csv");
  EXPECT_EQ(in_sgb[0].at("format"), "sgb");
  EXPECT_EQ(in_pos[1].at("format"), "pos");
  EXPECT_EQ(in_csv[0].at("sha256").get<std::string>().size(), 64u);
  EXPECT_NE(in_csv[0].at("sha256"), in_sgb[0].at("sha256"));
  EXPECT_EQ(in_csv[1].at("sha256"), in_sgb[1].at("sha256"));
  {
    // The digest agrees with coreutils' sha256sum.
    std::unique_ptr<FILE, int (*)(FILE*)> p(popen(("sha256sum " + sim + "/imu.csv").c_str(), "r"), pclose);
    char digest[65] = {};
    ASSERT_EQ(std::fread(digest, 1, 64, p.get()), 64u);
    EXPECT_EQ(std::string(digest), in_csv[0].at("sha256").get<std::string>());
  }
  std::printf("[ measure ] largest dgd difference to the CSV route: SGB 0, IMR %.2e, .pos %.2e (with velocities), "
              "%.2e (positions only) mGal\n",
              imr_diff, pos_vel_diff, pos_novel_diff);
  fs::remove_all(d);
}
