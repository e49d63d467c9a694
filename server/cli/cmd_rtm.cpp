// `strapgrav rtm`: the RTM effect of a DEM at given points, for checking the
// forward model on its own (issue 17).
#include <algorithm>
#include <iostream>
#include <limits>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/formats/csv.hpp"
#include "engine/formats/dem_file.hpp"
#include "engine/terrain/rtm_model.hpp"
#include "server/cli/commands.hpp"

namespace strapgrav::cli {

namespace {

struct RtmPoint {
  double lat_deg, lon_deg, h_m;
};

std::vector<RtmPoint> read_points(const std::string& path) {
  CsvReader r(path, {"lat_deg", "lon_deg", "h_m"});
  std::vector<RtmPoint> pts;
  while (r.next()) {
    const RtmPoint p{r.value(0), r.value(1), r.value(2)};
    if (p.lat_deg < -90.0 || p.lat_deg > 90.0 || p.lon_deg < -360.0 || p.lon_deg > 360.0)
      r.fail("lat_deg/lon_deg out of range");
    pts.push_back(p);
  }
  if (pts.empty()) throw InputError(path, "no points");
  return pts;
}

}  // namespace

void add_rtm(CLI::App& app, Registry& reg) {
  struct Opts {
    std::string dem, points, out, datum = "ellipsoid";
    double undulation_m = 0.0;
    RtmSettings s;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = app.add_subcommand("rtm", "RTM (residual terrain) effect of a DEM at points: dg*_rtm_mgal, NED");
  c->add_option("--dem", o->dem, "DEM: GeoTIFF or ESRI ASCII grid, geographic, heights in m")->required();
  c->add_option("--points", o->points, "CSV with columns lat_deg, lon_deg, h_m (ellipsoidal height)")->required();
  c->add_option("--out", o->out, "output CSV: lat_deg, lon_deg, h_m, dgn_rtm_mgal, dge_rtm_mgal, dgd_rtm_mgal")->required();
  c->add_option("--height-datum", o->datum, "the DEM's heights: ellipsoid or geoid")->check(CLI::IsMember({"ellipsoid", "geoid"}));
  c->add_option("--geoid-undulation-m", o->undulation_m,
                "with --height-datum geoid: the geoid height N over the area, m (added to the DEM's heights)");
  c->add_option("--density-kg-m3", o->s.density_kg_m3, "topographic density, kg/m³")->capture_default_str();
  c->add_option("--radius-km", o->s.radius_km, "integration radius, km")->capture_default_str();
  c->add_option("--fine-arcsec", o->s.fine_arcsec, "resolution of the residual heights, arc seconds")->capture_default_str();
  c->add_option("--reference-arcmin", o->s.reference_arcmin, "reference surface (moving average) width, arc minutes")
      ->capture_default_str();
  reg.push_back({c, [o]() {
    if (o->datum == "ellipsoid" && o->undulation_m != 0.0)
      throw InputError("--geoid-undulation-m", "only with --height-datum geoid");
    const std::vector<RtmPoint> pts = read_points(o->points);
    GeoBox box{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
               std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    for (const RtmPoint& p : pts) {
      box.south_deg = std::min(box.south_deg, p.lat_deg);
      box.north_deg = std::max(box.north_deg, p.lat_deg);
      box.west_deg = std::min(box.west_deg, p.lon_deg);
      box.east_deg = std::max(box.east_deg, p.lon_deg);
    }
    DemGrid dem = read_dem_file(o->dem);
    require_covers(dem, rtm_needed_box(box, o->s.radius_km));
    for (double& h : dem.height_m) h += o->undulation_m;  // to ellipsoidal heights, as the points'
    const RtmModel model(dem, o->s);
    std::vector<Eigen::Vector3d> g;
    g.reserve(pts.size());
    for (const RtmPoint& p : pts) g.push_back(model.effect_mgal(p.lat_deg, p.lon_deg, p.h_m));
    // Everything computed before the output is opened: bad input writes nothing.
    CsvWriter w(o->out, {"lat_deg", "lon_deg", "h_m", "dgn_rtm_mgal", "dge_rtm_mgal", "dgd_rtm_mgal"});
    for (std::size_t i = 0; i < pts.size(); ++i) {
      w.fixed(pts[i].lat_deg, 9);
      w.fixed(pts[i].lon_deg, 9);
      w.fixed(pts[i].h_m, 3);
      for (int k = 0; k < 3; ++k) w.fixed(g[i][k], 4);
      w.end_row();
    }
    w.close();
    std::cerr << "rtm: " << pts.size() << " points, DEM " << dem.rows << " × " << dem.cols << " cells\n";
    return 0;
  }});
}

}  // namespace strapgrav::cli
