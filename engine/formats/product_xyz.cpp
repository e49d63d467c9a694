#include "engine/formats/product_xyz.hpp"

#include <cmath>
#include <cstdio>

namespace strapgrav {

namespace {

/// Appends one value with `decimals` decimals, or the Geosoft dummy `*`.
void append_value(std::string& out, double v, int decimals) {
  out.push_back(' ');
  if (!std::isfinite(v)) {
    out.push_back('*');
    return;
  }
  char buf[64];
  const int n = std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  out.append(buf, static_cast<std::size_t>(n));
}

void append_row(std::string& out, const ProductRow& r) {
  const std::size_t start = out.size();
  append_value(out, r.time_s, 6);
  append_value(out, r.lat_deg, 9);
  append_value(out, r.lon_deg, 9);
  append_value(out, r.h_m, 3);
  for (int k = 0; k < 3; ++k) append_value(out, r.dg_mgal[k], 4);
  for (int k = 0; k < 3; ++k) append_value(out, r.sdg_mgal[k], 4);
  out.erase(start, 1);  // no leading blank
  out.push_back('\n');
}

std::string header(const std::vector<ProductRow>& rows, const ProductMetadata& meta, const std::string& flight) {
  std::size_t off_lines = 0;
  for (const ProductRow& r : rows) off_lines += r.line.empty() ? 1 : 0;
  std::string h = "/ strapgrav gravity product: Geosoft XYZ line data\n";
  h.append("/ flight: ").append(flight).append("\n");
  for (const std::string& l : metadata_text_lines(meta)) h.append("/ ").append(l).append("\n");
  for (const ProductColumn& c : meta.columns) {
    if (c.name == "line") continue;
    h.append("/ column ").append(c.name).append(" [").append(c.unit).append("]: ").append(c.meaning).append("\n");
  }
  h.append("/ sections: LINE <id> per survey line, TIE <id> per tie line (id starting with T)\n");
  h.append("/ dummy: * (no value)\n");
  h.append("/ rows off the lines left out: ").append(std::to_string(off_lines)).append("\n");
  h.append("/");
  for (const std::string& c : xyz_columns()) h.append(" ").append(c);
  h.append("\n");
  return h;
}

}  // namespace

const std::vector<std::string>& xyz_columns() {
  static const std::vector<std::string> columns{"time_s",   "lat_deg",  "lon_deg",   "h_m",       "dgn_mgal",
                                                "dge_mgal", "dgd_mgal", "sdgn_mgal", "sdge_mgal", "sdgd_mgal"};
  return columns;
}

std::string product_xyz(const std::vector<ProductRow>& rows, const ProductMetadata& meta, const std::string& flight) {
  std::string out = header(rows, meta, flight);
  out.reserve(out.size() + rows.size() * 110);
  const std::string* current = nullptr;
  for (const ProductRow& r : rows) {
    if (r.line.empty()) {
      current = nullptr;
      continue;
    }
    if (!current || *current != r.line) {
      out.append(r.line.front() == 'T' ? "TIE " : "LINE ").append(r.line).append("\n");
      current = &r.line;
    }
    append_row(out, r);
  }
  return out;
}

}  // namespace strapgrav
