#include "engine/formats/gravity_csv.hpp"

#include <charconv>
#include <cmath>
#include <optional>
#include <string_view>

#include "engine/formats/csv.hpp"

namespace strapgrav {

namespace {

void append_number(std::string& out, double v, std::optional<int> decimals) {
  if (std::isnan(v)) return;
  char tmp[64];
  const auto r = decimals ? std::to_chars(tmp, tmp + sizeof tmp, v, std::chars_format::fixed, *decimals)
                          : std::to_chars(tmp, tmp + sizeof tmp, v);
  out.append(tmp, r.ptr);
}

}  // namespace

const std::vector<std::string>& gravity_csv_header() {
  static const std::vector<std::string> h{"time_s",   "lat_deg",  "lon_deg",  "h_m",       "line",     "dgn_mgal",
                                          "dge_mgal", "dgd_mgal", "sdgn_mgal", "sdge_mgal", "sdgd_mgal"};
  return h;
}

void append_gravity_csv_row(std::string& out, const ProductRow& r) {
  // The digits of write_gravity_csv (CsvWriter::num and ::fixed);
  // test_gravity_csv checks that both write the same bytes.
  append_number(out, r.time_s, std::nullopt);
  out += ',';
  append_number(out, r.lat_deg, 9);
  out += ',';
  append_number(out, r.lon_deg, 9);
  out += ',';
  append_number(out, r.h_m, 3);
  out += ',';
  out += r.line;
  for (int k = 0; k < 3; ++k) out += ',', append_number(out, r.dg_mgal[k], 4);
  for (int k = 0; k < 3; ++k) out += ',', append_number(out, r.sdg_mgal[k], 4);
}

void write_gravity_csv(const std::vector<ProductRow>& rows, const std::string& path) {
  CsvWriter w(path, gravity_csv_header());
  for (const ProductRow& r : rows) {
    w.num(r.time_s);
    w.fixed(r.lat_deg, 9);
    w.fixed(r.lon_deg, 9);
    w.fixed(r.h_m, 3);
    w.text(r.line);
    for (int k = 0; k < 3; ++k) w.fixed(r.dg_mgal[k], 4);
    for (int k = 0; k < 3; ++k) w.fixed(r.sdg_mgal[k], 4);
    w.end_row();
  }
  w.close();
}

std::vector<ProductRow> read_gravity_csv(const std::string& path) {
  CsvReader r(path, {"time_s", "lat_deg", "lon_deg", "h_m", "dgn_mgal", "dge_mgal", "dgd_mgal"},
              {"line", "sdgn_mgal", "sdge_mgal", "sdgd_mgal"});
  std::vector<ProductRow> rows;
  while (r.next()) {
    ProductRow p;
    p.time_s = r.value(0);
    p.lat_deg = r.value(1);
    p.lon_deg = r.value(2);
    p.h_m = r.value(3);
    // Product values may be missing (NaN) where the filter has no support.
    auto opt = [&](std::size_t i) {
      const std::string_view t = r.text(i);
      double v = std::nan("");
      if (!t.empty() && t != "nan" && !parse_double(t, v)) r.fail("not a number: '" + std::string(t) + "'");
      return v;
    };
    p.dg_mgal = {opt(4), opt(5), opt(6)};
    p.line = std::string(r.text(7));
    p.sdg_mgal = {opt(8), opt(9), opt(10)};
    rows.push_back(p);
  }
  return rows;
}

}  // namespace strapgrav
