// gravity.csv rows written without a file (engine/formats/gravity_csv.hpp
// append_gravity_csv_row, which the service's campaign products stream)
// must be byte for byte what write_gravity_csv writes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <unistd.h>

#include "engine/formats/gravity_csv.hpp"
#include "tests/unit/test_support.hpp"

using namespace strapgrav;

TEST(GravityCsv, RowsAppendedToTextAreTheBytesOfTheFile) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<ProductRow> rows;
  rows.push_back({312000.25, 50.0300000012345, 10.0300000098765, 2500.12345, "L1", {0.123456, -2.5, 12.00005},
                  {0.5, 0.5, 0.41234}});
  rows.push_back({312001.0, 50.03, 10.03, 2500.0, "", {nan, nan, nan}, {nan, nan, nan}});
  rows.push_back({1e9 + 0.1, -33.9, -70.7, -12.5, "T12", {1e3 / 3.0, -1e-5, -0.00004}, {1.0, 2.0, nan}});
  const auto dir = std::filesystem::temp_directory_path() / ("sg_gravity_csv_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "gravity.csv").string();
  write_gravity_csv(rows, path);
  std::string text;
  for (std::size_t k = 0; k < gravity_csv_header().size(); ++k) text += (k ? "," : "") + gravity_csv_header()[k];
  text += '\n';
  for (const ProductRow& r : rows) {
    append_gravity_csv_row(text, r);
    text += '\n';
  }
  EXPECT_EQ(text, test::file_bytes(path));
  // And it reads back: the missing values as NaN, the line ids as written.
  const auto back = read_gravity_csv(path);
  ASSERT_EQ(back.size(), rows.size());
  EXPECT_TRUE(std::isnan(back[1].dg_mgal.z()));
  EXPECT_EQ(back[2].line, "T12");
  std::filesystem::remove_all(dir);
}
