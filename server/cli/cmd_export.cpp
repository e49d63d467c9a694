// `strapgrav export`: a product directory's gravity.csv as plain CSV, Geosoft
// XYZ line data or a GeoJSON FeatureCollection, with the metadata of its
// product.json (DESIGN.md "Field formats, time base and products").
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/formats/atomic_file.hpp"
#include "engine/formats/gravity_csv.hpp"
#include "engine/formats/json_reader.hpp"
#include "engine/formats/product_geojson.hpp"
#include "engine/formats/product_metadata.hpp"
#include "engine/formats/product_xyz.hpp"
#include "server/cli/commands.hpp"

namespace strapgrav::cli {

namespace {

namespace fs = std::filesystem;

struct ExportOpts {
  std::string product, format = "csv", out, flight;
};

/// The flight name of a product directory: its base name (as `crossovers` names flights).
std::string flight_of(const std::string& dir) {
  fs::path p(dir);
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The export's text; everything is read and built before anything is
/// written, so bad input leaves no output behind.
std::string export_text(const ExportOpts& o, const std::string& csv_path, const std::string& flight,
                        std::size_t* rows_out) {
  const std::vector<ProductRow> rows = read_gravity_csv(csv_path);  // checks the file, also for csv
  *rows_out = rows.size();
  if (o.format == "csv") return slurp(csv_path);
  const ProductMetadata meta = read_product_metadata(o.product);
  if (o.format == "xyz") return product_xyz(rows, meta, flight);
  const std::string lines_path = (fs::path(o.product) / "lines.json").string();
  const nlohmann::json lines = fs::exists(lines_path) ? read_json_file(lines_path) : nlohmann::json(nullptr);
  return product_geojson(rows, meta, flight, lines).dump() + "\n";
}

int run_export(const ExportOpts& o) {
  if (o.format != "csv" && o.format != "xyz" && o.format != "geojson")
    throw InputError("--format", "'" + o.format + "' is not a format: csv | xyz | geojson");
  const std::string csv_path = (fs::path(o.product) / "gravity.csv").string();
  if (!fs::is_regular_file(csv_path))
    throw InputError(csv_path + ": no such file (--product names a directory written by `strapgrav process`)");
  const std::string out = o.out.empty() ? (fs::path(o.product) / ("gravity." + o.format)).string() : o.out;
  const bool to_stdout = out == "-";
  std::ostream& note = to_stdout ? std::cerr : std::cout;  // stdout carries the data with --out -
  if (!to_stdout && fs::exists(out) && fs::equivalent(out, csv_path)) {
    (void)read_gravity_csv(csv_path);
    note << csv_path << " is the CSV export already (plain CSV, one header line; metadata in product.json)\n";
    return 0;
  }
  const std::string flight = o.flight.empty() ? flight_of(o.product) : o.flight;
  std::size_t rows = 0;
  const std::string text = export_text(o, csv_path, flight, &rows);
  if (to_stdout) {
    std::cout << text << std::flush;
  } else {
    write_file_atomically(out, text);
  }
  if (o.format != "csv") {
    const auto unknown = unknown_metadata(read_product_metadata(o.product));
    if (!unknown.empty()) {
      note << "note: " << o.product << (fs::exists(fs::path(o.product) / "product.json") ? "/product.json leaves"
                                                                                         : " has no product.json:")
           << " unknown metadata:";
      for (const auto& k : unknown) note << " " << k;
      note << "\n";
    }
  }
  if (!to_stdout) note << "wrote " << out << " (" << o.format << ", " << rows << " rows of " << csv_path << ")\n";
  return 0;
}

}  // namespace

void add_export(CLI::App& app, Registry& reg) {
  auto o = std::make_shared<ExportOpts>();
  CLI::App* c = app.add_subcommand("export", "Export a product as plain CSV, Geosoft XYZ line data or GeoJSON");
  c->add_option("--product", o->product, "product directory (gravity.csv, and product.json, lines.json when present)")
      ->required();
  c->add_option("--format", o->format, "csv | xyz | geojson")->capture_default_str();
  c->add_option("--out", o->out, "file to write (default: DIR/gravity.<format>; - for stdout)");
  c->add_option("--flight", o->flight, "flight name in the export (default: the product directory's name)");
  reg.push_back({c, [o]() { return run_export(*o); }});
}

}  // namespace strapgrav::cli
