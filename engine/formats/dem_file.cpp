// DEM files: the dispatch by content and the ESRI ASCII grid.
#include "engine/formats/dem_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/formats/detail/dem_geotiff.hpp"

namespace strapgrav {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

/// A .prj beside an ESRI grid that declares a projected system.
void refuse_projected_prj(const std::string& path) {
  const std::string prj = path.substr(0, path.find_last_of('.')) + ".prj";
  std::ifstream in(prj);
  if (!in) return;
  std::stringstream s;
  s << in.rdbuf();
  if (s.str().find("PROJCS") != std::string::npos || s.str().find("PROJCRS") != std::string::npos)
    throw InputError(path, "projected coordinates (" + prj + " declares a projection): the DEM must be geographic (lat/lon)");
}

DemGrid read_esri_ascii(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open");
  DemGrid g;
  g.source = path;
  double x = NAN, y = NAN, cell = NAN, dx = NAN, dy = NAN, nodata = NAN;
  bool centre = false;
  int line = 0;
  // The header: "key value" lines (ncols, nrows, xll…, yll…, cellsize, nodata_value) in any order.
  for (;;) {
    const std::streampos at = in.tellg();
    std::string key;
    if (!(in >> key)) throw InputError(path, "header ends before the data");
    if (!std::isalpha(static_cast<unsigned char>(key[0]))) {
      in.seekg(at);
      break;
    }
    ++line;
    double v = NAN;
    if (!(in >> v)) throw InputError(path + ":" + std::to_string(line), "header value of '" + key + "' is not a number");
    const std::string k = lower(key);
    if (k == "ncols") g.cols = static_cast<int>(v);
    else if (k == "nrows") g.rows = static_cast<int>(v);
    else if (k == "xllcorner" || k == "xllcenter") { x = v; centre = k == "xllcenter"; }
    else if (k == "yllcorner" || k == "yllcenter") y = v;
    else if (k == "cellsize") cell = dx = dy = v;
    else if (k == "dx") dx = v;
    else if (k == "dy") dy = v;
    else if (k == "nodata_value") nodata = v;
    else throw InputError(path + ":" + std::to_string(line), "unknown header key '" + key + "'");
  }
  (void)cell;
  if (g.cols < 2 || g.rows < 2 || !std::isfinite(x) || !std::isfinite(y) || !(dx > 0.0) || !(dy > 0.0))
    throw InputError(path, "ESRI ASCII header needs ncols, nrows ≥ 2, xllcorner/xllcenter, yllcorner/yllcenter, cellsize (or dx, dy) > 0");
  g.dlat_deg = dy;
  g.dlon_deg = dx;
  g.west_deg = centre ? x - 0.5 * dx : x;
  g.south_deg = centre ? y - 0.5 * dy : y;
  if (g.west_deg < -360.0 || g.east_deg() > 360.0 || g.south_deg < -90.0 - 1e-9 || g.north_deg() > 90.0 + 1e-9)
    throw InputError(path, "coordinates outside ±360° / ±90°: projected coordinates? the DEM must be geographic (lat/lon)");
  refuse_projected_prj(path);
  g.height_m.resize(static_cast<std::size_t>(g.rows) * g.cols);
  for (int r = g.rows - 1; r >= 0; --r)  // the file's first data row is the northernmost
    for (int c = 0; c < g.cols; ++c) {
      double v = NAN;
      if (!(in >> v))
        throw InputError(path, "data row " + std::to_string(g.rows - r) + " column " + std::to_string(c + 1) +
                                   ": missing or not a number (" + std::to_string(g.rows) + " × " + std::to_string(g.cols) + " expected)");
      g.height_m[static_cast<std::size_t>(r) * g.cols + c] = v;
    }
  std::string extra;
  if (in >> extra) throw InputError(path, "more data than nrows × ncols");
  detail::refuse_nodata(g, nodata);
  return g;
}

}  // namespace

DemGrid read_dem_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open");
  char head[8] = {};
  in.read(head, sizeof head);
  const std::string h(head, static_cast<std::size_t>(in.gcount()));
  if (h.rfind("II*", 0) == 0 || h.rfind("MM", 0) == 0) return detail::read_geotiff(path);
  if (h.rfind("CDF", 0) == 0 || h.rfind("\x89HDF", 0) == 0)
    throw InputError(path, "netCDF grids are not read by this build (no GDAL: libgdal-dev conflicts with libboost1.81-dev "
                           "on Debian 12); convert it to an ESRI ASCII grid or a GeoTIFF, e.g. with gmt grdconvert");
  if (lower(h).rfind("ncols", 0) == 0 || lower(h).rfind("nrows", 0) == 0) return read_esri_ascii(path);
  throw InputError(path, "not a DEM this build reads (GeoTIFF or ESRI ASCII grid)");
}

void write_esri_ascii_grid(const DemGrid& g, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path, "cannot write");
  out << std::setprecision(12) << "ncols " << g.cols << "\nnrows " << g.rows << "\nxllcorner " << g.west_deg
      << "\nyllcorner " << g.south_deg << "\ncellsize " << g.dlat_deg << "\nNODATA_value -9999\n";
  out << std::setprecision(9);
  for (int r = g.rows - 1; r >= 0; --r) {
    for (int c = 0; c < g.cols; ++c) out << (c ? " " : "") << g.at(r, c);
    out << "\n";
  }
  if (!out) throw InputError(path, "write failed");
}

}  // namespace strapgrav
