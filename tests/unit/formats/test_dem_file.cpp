// DEM files: GeoTIFF (written here with libtiff/libgeotiff) and ESRI ASCII
// grids read back; projected, incomplete and no-data files refused naming
// the file.
#include <gtest/gtest.h>

#include <geotiff/geotiff.h>
#include <geotiff/geovalues.h>
#include <geotiff/xtiffio.h>

#include <filesystem>
#include <fstream>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/formats/dem_file.hpp"
#include <unistd.h>

namespace strapgrav {
namespace {

namespace fs = std::filesystem;

/// A directory of its own, removed at the end of the test.
struct TempDir {
  fs::path dir = fs::temp_directory_path() / ("strapgrav-dem-" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(dir); }
  ~TempDir() { fs::remove_all(dir); }
  [[nodiscard]] std::string path() const { return dir.string(); }
};

/// A small float32 GeoTIFF: rows × cols, north-west corner (north, west),
/// spacing d; height(r_from_north, c). model: ModelTypeGeographic or Projected.
void write_geotiff(const std::string& path, int rows, int cols, double north, double west, double d, unsigned short model,
                   double (*height)(int, int), bool tiled = false) {
  TIFF* t = XTIFFOpen(path.c_str(), "w");
  ASSERT_NE(t, nullptr);
  TIFFSetField(t, TIFFTAG_IMAGEWIDTH, static_cast<std::uint32_t>(cols));
  TIFFSetField(t, TIFFTAG_IMAGELENGTH, static_cast<std::uint32_t>(rows));
  TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, 1);
  TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, 32);
  TIFFSetField(t, TIFFTAG_SAMPLEFORMAT, SAMPLEFORMAT_IEEEFP);
  TIFFSetField(t, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
  TIFFSetField(t, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
  const double tie[6] = {0.0, 0.0, 0.0, west, north, 0.0}, scale[3] = {d, d, 0.0};
  TIFFSetField(t, TIFFTAG_GEOTIEPOINTS, 6, tie);
  TIFFSetField(t, TIFFTAG_GEOPIXELSCALE, 3, scale);
  GTIF* g = GTIFNew(t);
  GTIFKeySet(g, GTModelTypeGeoKey, TYPE_SHORT, 1, model);
  GTIFKeySet(g, GTRasterTypeGeoKey, TYPE_SHORT, 1, RasterPixelIsArea);
  if (model == ModelTypeGeographic) GTIFKeySet(g, GeographicTypeGeoKey, TYPE_SHORT, 1, GCS_WGS_84);
  GTIFWriteKeys(g);
  GTIFFree(g);
  if (tiled) {
    TIFFSetField(t, TIFFTAG_TILEWIDTH, 16);
    TIFFSetField(t, TIFFTAG_TILELENGTH, 16);
    std::vector<float> tile(256);
    for (int y0 = 0; y0 < rows; y0 += 16)
      for (int x0 = 0; x0 < cols; x0 += 16) {
        for (int y = 0; y < 16; ++y)
          for (int x = 0; x < 16; ++x)
            tile[y * 16 + x] = (y0 + y < rows && x0 + x < cols) ? static_cast<float>(height(y0 + y, x0 + x)) : 0.0f;
        TIFFWriteTile(t, tile.data(), static_cast<std::uint32_t>(x0), static_cast<std::uint32_t>(y0), 0, 0);
      }
  } else {
    std::vector<float> row(cols);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) row[c] = static_cast<float>(height(r, c));
      TIFFWriteScanline(t, row.data(), static_cast<std::uint32_t>(r), 0);
    }
  }
  XTIFFClose(t);
}

double slope(int r, int c) { return 1000.0 + 10.0 * r - 3.0 * c; }

TEST(DemFile, ReadsAGeographicGeoTiffSouthUp) {
  TempDir dir;
  for (bool tiled : {false, true}) {
    const std::string path = (fs::path(dir.path()) / (tiled ? "tiled.tif" : "dem.tif")).string();
    write_geotiff(path, 20, 30, 47.0, 10.0, 15.0 / 3600.0, ModelTypeGeographic, slope, tiled);
    const DemGrid g = read_dem_file(path);
    EXPECT_EQ(g.rows, 20);
    EXPECT_EQ(g.cols, 30);
    EXPECT_NEAR(g.west_deg, 10.0, 1e-12);
    EXPECT_NEAR(g.north_deg(), 47.0, 1e-12);
    EXPECT_NEAR(g.dlat_deg, 15.0 / 3600.0, 1e-15);
    // Row 0 of the grid is the southernmost: the file's last row.
    EXPECT_DOUBLE_EQ(g.at(0, 0), slope(19, 0));
    EXPECT_DOUBLE_EQ(g.at(19, 29), slope(0, 29));
  }
}

TEST(DemFile, RefusesAProjectedGeoTiffNamingTheFile) {
  TempDir dir;
  const std::string path = (fs::path(dir.path()) / "utm.tif").string();
  write_geotiff(path, 8, 8, 5200000.0, 600000.0, 30.0, ModelTypeProjected, slope);
  try {
    (void)read_dem_file(path);
    FAIL() << "projected DEM accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("projected"), std::string::npos) << e.what();
  }
}

TEST(DemFile, EsriAsciiRoundTripsAndIsRefusedWhenBroken) {
  TempDir dir;
  DemGrid g;
  g.source = "x";
  g.south_deg = 46.0;
  g.west_deg = 10.0;
  g.dlat_deg = g.dlon_deg = 0.25 / 60.0;
  g.rows = 4;
  g.cols = 5;
  for (int i = 0; i < 20; ++i) g.height_m.push_back(100.0 + 7.5 * i);
  const std::string path = (fs::path(dir.path()) / "dem.asc").string();
  write_esri_ascii_grid(g, path);
  const DemGrid back = read_dem_file(path);
  EXPECT_EQ(back.rows, 4);
  EXPECT_EQ(back.cols, 5);
  EXPECT_NEAR(back.south_deg, 46.0, 1e-12);
  EXPECT_EQ(back.height_m, g.height_m);
  EXPECT_EQ(back.source, path);

  auto expect_refused = [&](const std::string& name, const std::string& text, const std::string& what) {
    const std::string p = (fs::path(dir.path()) / name).string();
    std::ofstream(p) << text;
    try {
      (void)read_dem_file(p);
      FAIL() << name << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  const std::string head = "ncols 2\nnrows 2\nxllcorner 10\nyllcorner 46\ncellsize 0.01\nNODATA_value -9999\n";
  expect_refused("short.asc", head + "1 2\n3\n", "missing");
  expect_refused("nodata.asc", head + "1 2\n3 -9999\n", "no-data");
  expect_refused("utm.asc", "ncols 2\nnrows 2\nxllcorner 600000\nyllcorner 5200000\ncellsize 30\n1 2\n3 4\n", "projected");
  expect_refused("netcdf.nc", std::string("CDF\x01", 4) + "rest", "netCDF");
}

}  // namespace
}  // namespace strapgrav
