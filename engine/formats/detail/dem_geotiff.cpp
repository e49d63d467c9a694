// GeoTIFF DEMs through libtiff and libgeotiff (Debian libgeotiff-dev):
// the geographic model check, the tie point and pixel scale, the samples.
#include "engine/formats/detail/dem_geotiff.hpp"

#include <geotiff/geotiff.h>
#include <geotiff/geovalues.h>
#include <geotiff/xtiffio.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <memory>
#include <sstream>
#include <vector>

#include "engine/core/error.hpp"

namespace strapgrav::detail {

namespace {

/// One sample of a decoded strip or tile as a double.
double sample(const unsigned char* p, int format, int bits) {
  auto get = [p](auto v) {
    std::memcpy(&v, p, sizeof v);
    return static_cast<double>(v);
  };
  if (format == SAMPLEFORMAT_IEEEFP) return bits == 32 ? get(float{}) : get(double{});
  const bool sgn = format == SAMPLEFORMAT_INT;
  switch (bits) {
    case 8: return sgn ? get(std::int8_t{}) : get(std::uint8_t{});
    case 16: return sgn ? get(std::int16_t{}) : get(std::uint16_t{});
    case 32: return sgn ? get(std::int32_t{}) : get(std::uint32_t{});
    default: return sgn ? get(std::int64_t{}) : get(std::uint64_t{});
  }
}

struct TiffCloser {
  void operator()(TIFF* t) const { XTIFFClose(t); }
};
struct GtifCloser {
  void operator()(GTIF* g) const { GTIFFree(g); }
};

/// Reads every sample into `out` (file order: row 0 northernmost).
void read_samples(TIFF* t, const std::string& path, std::uint32_t w, std::uint32_t h, int format, int bits,
                  std::vector<double>& out) {
  const int bytes = bits / 8;
  out.assign(static_cast<std::size_t>(w) * h, NAN);
  std::vector<unsigned char> buf(static_cast<std::size_t>(TIFFIsTiled(t) ? TIFFTileSize(t) : TIFFStripSize(t)));
  if (TIFFIsTiled(t)) {
    std::uint32_t tw = 0, th = 0;
    TIFFGetField(t, TIFFTAG_TILEWIDTH, &tw);
    TIFFGetField(t, TIFFTAG_TILELENGTH, &th);
    for (std::uint32_t y0 = 0; y0 < h; y0 += th)
      for (std::uint32_t x0 = 0; x0 < w; x0 += tw) {
        if (TIFFReadEncodedTile(t, TIFFComputeTile(t, x0, y0, 0, 0), buf.data(), static_cast<tmsize_t>(buf.size())) < 0)
          throw InputError(path, "unreadable tile at column " + std::to_string(x0) + ", row " + std::to_string(y0));
        for (std::uint32_t y = y0; y < std::min(h, y0 + th); ++y)
          for (std::uint32_t x = x0; x < std::min(w, x0 + tw); ++x)
            out[static_cast<std::size_t>(y) * w + x] = sample(&buf[((y - y0) * tw + (x - x0)) * bytes], format, bits);
      }
    return;
  }
  std::uint32_t rows_per_strip = h;
  TIFFGetField(t, TIFFTAG_ROWSPERSTRIP, &rows_per_strip);
  for (std::uint32_t y0 = 0; y0 < h; y0 += rows_per_strip) {
    if (TIFFReadEncodedStrip(t, TIFFComputeStrip(t, y0, 0), buf.data(), static_cast<tmsize_t>(buf.size())) < 0)
      throw InputError(path, "unreadable strip at row " + std::to_string(y0));
    for (std::uint32_t y = y0; y < std::min(h, y0 + rows_per_strip); ++y)
      for (std::uint32_t x = 0; x < w; ++x)
        out[static_cast<std::size_t>(y) * w + x] = sample(&buf[((y - y0) * w + x) * bytes], format, bits);
  }
}

}  // namespace

void refuse_nodata(const DemGrid& g, double nodata) {
  std::size_t bad = 0, first = 0;
  for (std::size_t i = 0; i < g.height_m.size(); ++i)
    if (!std::isfinite(g.height_m[i]) || (std::isfinite(nodata) && g.height_m[i] == nodata)) {
      if (bad++ == 0) first = i;
    }
  if (bad == 0) return;
  std::ostringstream m;
  m << bad << " cells without a height (no-data), the first at lat "
    << g.lat_centre_deg(static_cast<double>(first / static_cast<std::size_t>(g.cols))) << ", lon "
    << g.lon_centre_deg(static_cast<double>(first % static_cast<std::size_t>(g.cols))) << ": the RTM needs every height (fill them, e.g. the sea with 0)";
  throw InputError(g.source, m.str());
}

DemGrid read_geotiff(const std::string& path) {
  TIFFSetWarningHandler(nullptr);  // libtiff would print unknown-tag warnings to stderr
  std::unique_ptr<TIFF, TiffCloser> tif(XTIFFOpen(path.c_str(), "r"));
  if (!tif) throw InputError(path, "not a readable TIFF");
  std::unique_ptr<GTIF, GtifCloser> gt(GTIFNew(tif.get()));
  if (!gt) throw InputError(path, "no GeoTIFF keys");
  unsigned short model = 0, raster = RasterPixelIsArea;
  if (GTIFKeyGet(gt.get(), GTModelTypeGeoKey, &model, 0, 1) != 1) throw InputError(path, "GeoTIFF without GTModelTypeGeoKey");
  if (model != ModelTypeGeographic)
    throw InputError(path, "projected coordinates (GTModelTypeGeoKey " + std::to_string(model) +
                               "): the DEM must be geographic (lat/lon)");
  GTIFKeyGet(gt.get(), GTRasterTypeGeoKey, &raster, 0, 1);
  std::uint32_t w = 0, h = 0;
  std::uint16_t spp = 1, bits = 0, format = SAMPLEFORMAT_UINT;
  TIFFGetField(tif.get(), TIFFTAG_IMAGEWIDTH, &w);
  TIFFGetField(tif.get(), TIFFTAG_IMAGELENGTH, &h);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLESPERPIXEL, &spp);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_BITSPERSAMPLE, &bits);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLEFORMAT, &format);
  if (spp != 1) throw InputError(path, std::to_string(spp) + " samples per pixel: a DEM has one band");
  if (bits % 8 != 0 || bits < 8 || bits > 64 || (format == SAMPLEFORMAT_IEEEFP && bits != 32 && bits != 64) ||
      (format != SAMPLEFORMAT_IEEEFP && format != SAMPLEFORMAT_INT && format != SAMPLEFORMAT_UINT))
    throw InputError(path, "unsupported samples (" + std::to_string(bits) + " bits, format " + std::to_string(format) + ")");
  std::uint16_t n_tie = 0, n_scale = 0;
  double* tie = nullptr;
  double* scale = nullptr;
  if (!TIFFGetField(tif.get(), TIFFTAG_GEOTIEPOINTS, &n_tie, &tie) || n_tie < 6 ||
      !TIFFGetField(tif.get(), TIFFTAG_GEOPIXELSCALE, &n_scale, &scale) || n_scale < 2)
    throw InputError(path, "GeoTIFF without a tie point and pixel scale (a transformation matrix is not supported)");
  if (!(scale[0] > 0.0) || !(scale[1] > 0.0)) throw InputError(path, "GeoTIFF pixel scale not positive");
  DemGrid g;
  g.source = path;
  g.cols = static_cast<int>(w);
  g.rows = static_cast<int>(h);
  g.dlon_deg = scale[0];
  g.dlat_deg = scale[1];
  // The tie point maps raster (i, j) to (lon, lat); a pixel-is-point raster's
  // integer positions are the cell centres.
  const double shift = raster == RasterPixelIsPoint ? 0.5 : 0.0;
  g.west_deg = tie[3] - (tie[0] + shift) * scale[0];
  const double north = tie[4] + (tie[1] + shift) * scale[1];
  g.south_deg = north - h * scale[1];
  if (g.west_deg < -360.0 || g.east_deg() > 360.0 || g.south_deg < -90.0 - 1e-9 || north > 90.0 + 1e-9)
    throw InputError(path, "coordinates outside ±360° / ±90° although declared geographic");
  std::vector<double> file_order;
  read_samples(tif.get(), path, w, h, format, bits, file_order);
  g.height_m.resize(file_order.size());
  for (std::uint32_t y = 0; y < h; ++y)  // file row 0 is the northernmost
    std::copy_n(&file_order[static_cast<std::size_t>(y) * w], w, &g.height_m[static_cast<std::size_t>(h - 1 - y) * w]);
  char* nodata_text = nullptr;
  double nodata = NAN;
  if (TIFFGetField(tif.get(), TIFFTAG_GDAL_NODATA, &nodata_text) && nodata_text != nullptr) nodata = std::atof(nodata_text);
  refuse_nodata(g, nodata);
  return g;
}

}  // namespace strapgrav::detail
