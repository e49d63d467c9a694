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
  std::string h = "/ strapgrav gravity product: Geosoft XYZ line data\n";
  h.append("/ flight: ").append(flight).append("\n");
  h.append(xyz_metadata_comments(meta));
  h.append(xyz_conventions_comments());
  h.append("/ rows off the lines left out: ").append(std::to_string(xyz_rows_off_lines(rows))).append("\n");
  h.append(xyz_column_names_comment());
  return h;
}

}  // namespace

const std::vector<std::string>& xyz_columns() {
  static const std::vector<std::string> columns{"time_s",   "lat_deg",  "lon_deg",   "h_m",       "dgn_mgal",
                                                "dge_mgal", "dgd_mgal", "sdgn_mgal", "sdge_mgal", "sdgd_mgal"};
  return columns;
}

std::string xyz_metadata_comments(const ProductMetadata& meta) {
  std::string h;
  for (const std::string& l : metadata_text_lines(meta)) h.append("/ ").append(l).append("\n");
  for (const ProductColumn& c : meta.columns) {
    if (c.name == "line") continue;
    h.append("/ column ").append(c.name).append(" [").append(c.unit).append("]: ").append(c.meaning).append("\n");
  }
  return h;
}

std::string xyz_conventions_comments() {
  return "/ sections: LINE <id> per survey line, TIE <id> per tie line (id starting with T)\n"
         "/ dummy: * (no value)\n";
}

std::string xyz_column_names_comment() {
  std::string h = "/";
  for (const std::string& c : xyz_columns()) h.append(" ").append(c);
  return h.append("\n");
}

std::size_t xyz_rows_off_lines(const std::vector<ProductRow>& rows) {
  std::size_t off_lines = 0;
  for (const ProductRow& r : rows) off_lines += r.line.empty() ? 1 : 0;
  return off_lines;
}

void append_xyz_sections(std::string& out, const std::vector<ProductRow>& rows) {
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
}

std::string product_xyz(const std::vector<ProductRow>& rows, const ProductMetadata& meta, const std::string& flight) {
  std::string out = header(rows, meta, flight);
  append_xyz_sections(out, rows);
  return out;
}

}  // namespace strapgrav
