// `strapgrav evaluate` filters the truth with the product's own filter length
// (issue 13: it used 120 s whatever the product was made with).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/formats/product_metadata.hpp"
#include "tests/unit/cli_runner.hpp"

namespace {

namespace fs = std::filesystem;
using strapgrav::test::run_cli;

/// A 2000-s northward line at 1 Hz with a 200-s sinusoidal dgd: truth.csv and a
/// gravity.csv equal to the unfiltered truth, in DIR.
void write_flight(const fs::path& dir) {
  fs::create_directories(dir);
  std::ofstream truth(dir / "truth.csv"), product(dir / "gravity.csv");
  truth << "time_s,lat_deg,lon_deg,h_m,vn_mps,ve_mps,vd_mps,roll_deg,pitch_deg,yaw_deg,dgn_mgal,dge_mgal,dgd_mgal\n";
  product << "time_s,lat_deg,lon_deg,h_m,line,dgn_mgal,dge_mgal,dgd_mgal,sdgn_mgal,sdge_mgal,sdgd_mgal\n";
  truth.precision(12);
  product.precision(12);
  for (int i = 0; i <= 2000; ++i) {
    const double lat = 45.0 + i * 100.0 / 111'000.0;
    const double dgd = 10.0 * std::sin(2.0 * M_PI * i / 200.0);
    truth << i << "," << lat << ",7,3000,100,0,0,0,0,0,0,0," << dgd << "\n";
    product << i << "," << lat << ",7,3000,L1,0,0," << dgd << ",1,1,1\n";
  }
}

double evaluated_length_s(const fs::path& dir, const std::string& extra, double* rms_d) {
  int status = -1;
  const std::string out = run_cli("evaluate --product " + (dir / "gravity.csv").string() + " --truth " +
                                      (dir / "truth.csv").string() + " --json " + extra,
                                  &status);
  EXPECT_EQ(status, 0) << out;
  // stderr (a warning) comes first in the captured output: the JSON starts at "{".
  const std::size_t brace = out.find('{');
  const nlohmann::json j = nlohmann::json::parse(brace == std::string::npos ? out : out.substr(brace), nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << out;
  if (j.is_discarded()) return -1;
  *rms_d = j["rms_error_mgal"][2].get<double>();
  return j["filter_length_s"].get<double>();
}

TEST(EvaluateCli, TruthIsFilteredWithTheProductsFilterLength) {
  const fs::path dir = fs::temp_directory_path() / ("sg_evaluate_" + std::to_string(::getpid()));
  write_flight(dir);
  double rms = 0;
  // No report beside the product: the documented default.
  EXPECT_EQ(evaluated_length_s(dir, "", &rms), 120.0);
  const double rms_120 = rms;
  // A raw product (report.json says so): the truth is not filtered, and the
  // unfiltered product equals it.
  std::ofstream(dir / "report.json") << R"({"config":{"filter":{"length_s":120,"raw":true}}})";
  EXPECT_EQ(evaluated_length_s(dir, "", &rms), 0.0);
  EXPECT_LT(rms, 1e-6);
  EXPECT_GT(rms_120, 1.0) << "filtering the truth of an unfiltered product must show as an error";
  // The product's length is used; an explicit one wins.
  std::ofstream(dir / "report.json") << R"({"config":{"filter":{"length_s":300,"raw":false}}})";
  EXPECT_EQ(evaluated_length_s(dir, "", &rms), 300.0);
  EXPECT_EQ(evaluated_length_s(dir, "--length-s 0", &rms), 0.0);
  EXPECT_LT(rms, 1e-6);
  // The product's metadata (product.json), where there is one, says it first.
  strapgrav::ProductMetadata m;
  m.filter_type = "gaussian-lowpass";
  m.filter_length_s = 200.0;
  strapgrav::write_product_metadata(m, dir.string());
  EXPECT_EQ(evaluated_length_s(dir, "", &rms), 200.0);
  fs::remove_all(dir);
}

}  // namespace
