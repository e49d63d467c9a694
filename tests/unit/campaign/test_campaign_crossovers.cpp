// The campaign crossover pipeline (engine/campaign/campaign_crossovers), which
// `strapgrav crossovers` and the service's campaign routes share.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/campaign/campaign_crossovers.hpp"
#include "engine/campaign/crossover_files.hpp"
#include "tests/unit/test_support.hpp"

using namespace strapgrav;

namespace {

/// A 1-Hz product of one straight line `id` from (lat0, lon0) to (lat1, lon1),
/// δg_D = offset + a gentle along-track slope, with a turn row (no line) before it.
std::vector<ProductRow> line_product(const std::string& id, double lat0, double lon0, double lat1, double lon1,
                                     int n, double t0, double offset_mgal) {
  std::vector<ProductRow> rows;
  rows.push_back({t0 - 1.0, lat0, lon0, 1500.0, "", {0, 0, offset_mgal}, {0.5, 0.5, 0.5}});
  for (int i = 0; i < n; ++i) {
    const double f = static_cast<double>(i) / (n - 1);
    const double lat = lat0 + f * (lat1 - lat0), lon = lon0 + f * (lon1 - lon0);
    rows.push_back({t0 + i, lat, lon, 1500.0, id, {0.0, 0.0, offset_mgal + 100.0 * (lat - 50.0)}, {0.5, 0.5, 0.5}});
  }
  return rows;
}

}  // namespace

TEST(CampaignCrossovers, FlightsAreSplitIntoLinesCrossedAndAdjusted) {
  CampaignCrossoverBuilder b({});
  // Flight 1: a north-south line; flight 2: an east-west tie 3 mGal higher.
  b.add_flight("1", line_product("L1", 49.9, 10.0, 50.1, 10.0, 101, 1000.0, 0.0), "flight");
  b.add_flight("2", line_product("T1", 50.0, 9.9, 50.0, 10.1, 101, 5000.0, 3.0), "flight");
  const CampaignCrossovers c = std::move(b).finish();
  ASSERT_EQ(c.flights.size(), 2u);
  ASSERT_EQ(c.lines.size(), 2u);
  ASSERT_EQ(c.crossovers.size(), 1u);
  const nlohmann::json rows = crossover_rows_json(c);
  ASSERT_EQ(rows.size(), 1u);
  const nlohmann::json& x = rows[0];
  EXPECT_EQ(x["flight_a"], "1");
  EXPECT_EQ(x["line_b"], "T1");
  // diff = a − b; the tie is 3 mGal above the line where they cross.
  EXPECT_NEAR(x["diff_mgal"].get<double>(), x["dgd_a_mgal"].get<double>() - x["dgd_b_mgal"].get<double>(), 1e-12);
  EXPECT_NEAR(x["diff_mgal"].get<double>(), -3.0, 1e-6);
  EXPECT_NEAR(c.adjustment.rms_before_mgal, 3.0, 1e-6);
  EXPECT_NEAR(c.adjustment.rms_after_mgal, 0.0, 1e-6);  // two biases, one difference: fitted exactly
  for (const std::string& column : crossover_columns()) EXPECT_TRUE(x.contains(column)) << column;
}

TEST(CampaignCrossovers, LinesThatDoNotCrossGiveZeroCrossoversAndAZeroAdjustment) {
  CampaignCrossoverBuilder b({});
  b.add_flight("1", line_product("L1", 49.9, 10.0, 50.1, 10.0, 101, 1000.0, 0.0), "flight");
  b.add_flight("2", line_product("L2", 49.9, 10.1, 50.1, 10.1, 101, 5000.0, 3.0), "flight");
  CampaignCrossoverBuilder empty({});
  for (CampaignCrossovers c : {std::move(b).finish(), std::move(empty).finish()}) {
    EXPECT_TRUE(c.crossovers.empty());
    EXPECT_EQ(c.adjustment.used, 0u);
    EXPECT_EQ(c.adjustment.rms_before_mgal, 0.0);
    EXPECT_EQ(c.adjustment.rms_after_mgal, 0.0);
    EXPECT_TRUE(crossover_rows_json(c).empty());
    for (const UnitCorrection& u : c.adjustment.units) EXPECT_FALSE(u.connected);
  }
}

TEST(CampaignCrossovers, AFlightAddedTwiceIsRefusedNamingTheField) {
  CampaignCrossoverBuilder b({});
  const auto rows = line_product("L1", 49.9, 10.0, 50.1, 10.0, 11, 1000.0, 0.0);
  b.add_flight("7", rows, "--products");
  const std::string msg = test::error_of([&] { b.add_flight("7", rows, "--products"); });
  EXPECT_NE(msg.find("--products"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'7'"), std::string::npos) << msg;
}

TEST(CampaignCrossovers, DefaultGapIsThreeMedianSteps) {
  std::vector<ProductRow> rows = line_product("L1", 49.9, 10.0, 50.1, 10.0, 11, 1000.0, 0.0);
  EXPECT_DOUBLE_EQ(default_max_gap_s(rows), 3.0);
  for (ProductRow& r : rows) r.time_s *= 0.5;
  EXPECT_DOUBLE_EQ(default_max_gap_s(rows), 1.5);
  EXPECT_DOUBLE_EQ(default_max_gap_s({}), 3.0);
}
