/**
 * @file fuzz_gnss_csv.cpp
 * @brief libFuzzer target: GNSS CSV files, as gnss.csv (DESIGN.md) or as an
 *        export read through a column map (engine/formats/gnss_columns.hpp).
 *
 * The first byte picks the layout, so that one corpus covers each: gnss.csv
 * itself; a GrafNav-style export (renamed columns, tab separated); `;`
 * separated with gnss.csv's names; blank separated with a partial map. The
 * layouts are read from their config JSON, the path a flight's layout takes.
 * The rest goes through every GNSS reader (fuzz_gnss_series.hpp).
 */
#include <cstddef>
#include <cstdint>

#include "fuzz_gnss_series.hpp"

namespace {

/// The layouts, as a processing config's "gnss" object spells them.
strapgrav::GnssCsvLayout layout_for(std::uint8_t selector) {
  static const nlohmann::json layouts[] = {
      nlohmann::json::object(),
      {{"columns", {{"time_s", "GPSTime"}, {"lat_deg", "Latitude"}, {"lon_deg", "Longitude"}, {"h_m", "H-Ell"},
                    {"vn_mps", "VNorth"}, {"ve_mps", "VEast"}, {"vd_mps", "VDown"}}},
       {"delimiter", "tab"}},
      {{"delimiter", ";"}},
      {{"columns", {{"time_s", "t"}, {"h_m", "height"}}}, {"delimiter", "space"}},
  };
  nlohmann::json gnss = layouts[selector % 4];
  strapgrav::JsonObject o(gnss, "gnss");
  return strapgrav::gnss_csv_layout_from_json(o);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const strapgrav::GnssCsvLayout layout = layout_for(data[0]);
  strapgrav::fuzz::check_gnss_all_ways(strapgrav::fuzz::fuzz_bytes(data + 1, size - 1), {}, layout);
  return 0;
}
