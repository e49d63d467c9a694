// `strapgrav crossovers` on product directories (DESIGN.md "Crossovers and
// campaign adjustment"): crossovers.csv, adjustment.json and the adjusted
// products, with biases injected per line and recovered.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <unistd.h>

#include "engine/campaign/crossover_files.hpp"
#include "engine/formats/product_metadata.hpp"
#include "tests/unit/cli_runner.hpp"

using namespace strapgrav;
namespace fs = std::filesystem;

namespace {

double field_mgal(double lat_deg, double lon_deg) {
  return 20.0 * std::sin(lat_deg * 40.0) + 15.0 * std::cos(lon_deg * 25.0 + 0.3);
}

/// Writes DIR/FLIGHT/gravity.csv: `n` lines along (dlat, dlon) steps, each
/// with its bias; rows between lines (turns) have an empty line id.
void write_flight(const fs::path& dir, const std::string& flight, bool ties, const std::vector<double>& bias,
                  std::mt19937& rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<ProductRow> rows;
  double t = 1e5 * (ties ? 2 : 1);
  for (std::size_t k = 0; k < bias.size(); ++k) {
    for (int i = 0; i < 60; ++i, t += 1.0)  // a turn, off the lines
      rows.push_back({t, 49.9, 9.9, 3000.0, "", Eigen::Vector3d(0, 0, 5.0), Eigen::Vector3d(1, 1, 1)});
    for (int i = 0; i < 400; ++i, t += 1.0) {
      const double lat = ties ? 49.99 + 0.0006 * i : 50.0 + 0.03 * static_cast<double>(k);
      const double lon = ties ? 10.05 + 0.1 * static_cast<double>(k) : 10.0 + 0.0011 * i;
      const std::string id = std::string(ties ? "T" : "L").append(std::to_string(1 + k));
      rows.push_back({t, lat, lon, 3000.0, id,
                      Eigen::Vector3d(0, 0, field_mgal(lat, lon) + bias[k] + 0.05 * n01(rng)),
                      Eigen::Vector3d(1, 1, 0.3)});
    }
  }
  fs::create_directories(dir / flight);
  write_gravity_csv(rows, (dir / flight / "gravity.csv").string());
}

}  // namespace

TEST(CrossoversCli, WritesCrossoversAdjustmentAndAdjustedProducts) {
  const fs::path dir = fs::temp_directory_path() / ("strapgrav-xcli-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  std::mt19937 rng(1);
  const std::vector<double> lb{1.0, -2.0, 0.5, 3.0, -1.5, 0.0}, tb{2.0, -0.5, 1.0, -3.0};
  write_flight(dir, "day1", false, lb, rng);
  write_flight(dir, "day2", true, tb, rng);
  int status = 0;
  const std::string out = test::run_cli("crossovers --products " + (dir / "day1").string() + " " +
                                            (dir / "day2").string() + " --out " + (dir / "x").string(),
                                        &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("24 crossovers"), std::string::npos) << out;

  // crossovers.csv: the contract's columns, 6 × 4 rows, diff = a − b.
  std::ifstream csv(dir / "x" / "crossovers.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("flight_a,line_a,flight_b,line_b,lat_deg,lon_deg,time_a_s,time_b_s,h_a_m,h_b_m,"
                         "dgd_a_mgal,dgd_b_mgal,diff_mgal,diff_adjusted_mgal", 0),
            0u)
      << header;
  int rows = 0;
  for (std::string l; std::getline(csv, l);) ++rows;
  EXPECT_EQ(rows, 24);

  // adjustment.json: biases recovered relative to their mean.
  const nlohmann::json adj = nlohmann::json::parse(std::ifstream(dir / "x" / "adjustment.json"));
  EXPECT_EQ(adj.at("model"), "bias");
  EXPECT_EQ(adj.at("datum"), "mean");
  EXPECT_EQ(adj.at("crossovers"), 24);
  EXPECT_GT(adj.at("rms_before_mgal").get<double>(), 1.0);
  EXPECT_LT(adj.at("rms_after_mgal").get<double>(), 0.15);
  double mean = 0.0;
  for (double b : lb) mean += b;
  for (double b : tb) mean += b;
  mean /= 10.0;
  for (const auto& u : adj.at("lines")) {
    const std::string line = u.at("line");
    const double truth = (line[0] == 'L' ? lb : tb)[std::stoul(line.substr(1)) - 1] - mean;
    EXPECT_NEAR(u.at("bias_mgal").get<double>(), truth, 0.1) << line;
  }

  // The adjusted products: the line's bias removed, the turns unchanged.
  const auto adjusted = read_gravity_csv((dir / "x" / "day1" / "gravity.csv").string());
  const auto original = read_gravity_csv((dir / "day1" / "gravity.csv").string());
  ASSERT_EQ(adjusted.size(), original.size());
  for (std::size_t i = 0; i < original.size(); ++i) {
    if (original[i].line.empty()) {
      EXPECT_EQ(adjusted[i].dg_mgal.z(), original[i].dg_mgal.z());
    } else if (original[i].line == "L2") {
      EXPECT_NEAR(original[i].dg_mgal.z() - adjusted[i].dg_mgal.z(), lb[1] - mean, 0.1);
      EXPECT_GT(adjusted[i].sdg_mgal.z(), original[i].sdg_mgal.z());
    }
  }

  // product.json of an adjusted product: the adjustment named; the source
  // had no product.json, so the rest stays unknown.
  const ProductMetadata meta = read_product_metadata((dir / "x" / "day1").string());
  ASSERT_TRUE(meta.adjustment.has_value());
  EXPECT_TRUE(meta.adjustment->applied);
  EXPECT_EQ(meta.adjustment->method, "crossover adjustment");
  EXPECT_EQ(meta.adjustment->model, "bias");
  EXPECT_EQ(meta.adjustment->datum, "mean");
  EXPECT_EQ(meta.adjustment->unit, "line");
  EXPECT_EQ(meta.adjustment->file, "../adjustment.json");
  EXPECT_EQ(unknown_metadata(meta), (std::vector<std::string>{"software", "filter", "normal_gravity", "datum",
                                                              "drift_correction", "inputs"}));

  // Bad input: a datum that is no line, a directory without gravity.csv.
  const std::string bad = test::run_cli("crossovers --products " + (dir / "day1").string() + " " +
                                            (dir / "day2").string() + " --out " + (dir / "y").string() +
                                            " --datum day9/L1",
                                        &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(bad.find("day9/L1"), std::string::npos) << bad;
  fs::create_directories(dir / "empty");
  const std::string none = test::run_cli("crossovers --products " + (dir / "empty").string() + " --out " +
                                             (dir / "z").string(),
                                         &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(none.find("gravity.csv"), std::string::npos) << none;
  fs::remove_all(dir);
}
