#include "engine/formats/line_plan.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/formats/csv.hpp"
#include "engine/formats/json_reader.hpp"

namespace strapgrav {

namespace {

/// A plan is a few hundred lines; anything near this is not a plan.
constexpr std::size_t kMaxPlanBytes = 64u << 20;
/// Longest accepted name (a line id, not a description).
constexpr std::size_t kMaxNameChars = 64;
/// Two ends closer than this are one point, not a line (m).
constexpr double kMinLineLength_m = 10.0;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the line plan");
  std::string text;
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::size_t>(std::max<std::streamoff>(0, in.tellg()));
  if (size > kMaxPlanBytes) throw InputError(path + ": " + std::to_string(size) + " bytes is not a line plan");
  in.seekg(0);
  text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return text;
}

/// Refuses a name gravity.csv or the XYZ export could not carry.
void check_name(const std::string& name, const std::string& where) {
  if (name.empty()) throw InputError(where + ": name: empty (every planned line needs a name)");
  if (name.size() > kMaxNameChars)
    throw InputError(where + ": name: longer than " + std::to_string(kMaxNameChars) + " characters");
  for (char ch : name) {
    const bool ok = (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') ||
                    ch == '.' || ch == '_' || ch == '-';
    if (!ok)
      throw InputError(where + ": name: '" + name +
                       "' has a character other than letters, digits, '.', '_' and '-' (it becomes gravity.csv's "
                       "line column and an XYZ section name)");
  }
}

void check_position(double lat, double lon, const std::string& where, const std::string& lat_field,
                    const std::string& lon_field) {
  if (!(std::abs(lat) <= 90.0))
    throw InputError(where + ": " + lat_field + ": " + std::to_string(lat) + " is not a latitude (−90 … 90°)");
  if (!(std::abs(lon) <= 180.0))
    throw InputError(where + ": " + lon_field + ": " + std::to_string(lon) + " is not a longitude (−180 … 180°)");
}

/// Rough distance for the degenerate-line check (spherical, m).
double rough_distance_m(double lat1, double lon1, double lat2, double lon2) {
  constexpr double kMetresPerDegree = 111195.0;
  const double dn = (lat2 - lat1) * kMetresPerDegree;
  const double de = std::remainder(lon2 - lon1, 360.0) * kMetresPerDegree * std::cos(0.5 * (lat1 + lat2) * M_PI / 180.0);
  return std::hypot(dn, de);
}

void set_ends(PlannedLine& l) {
  l.lat1_deg = l.vertices_deg.front()[0];
  l.lon1_deg = l.vertices_deg.front()[1];
  l.lat2_deg = l.vertices_deg.back()[0];
  l.lon2_deg = l.vertices_deg.back()[1];
  const double d = rough_distance_m(l.lat1_deg, l.lon1_deg, l.lat2_deg, l.lon2_deg);
  if (d < kMinLineLength_m)
    throw InputError(l.where + ": its ends are " + std::to_string(d) + " m apart (a line needs two distinct ends)");
}

/// The CSV forms: the header's columns choose the form.
LinePlan read_csv_plan(const std::string& path, const std::string& header) {
  auto has = [&](const char* col) {
    std::stringstream ss(header);
    for (std::string c; std::getline(ss, c, ',');) {
      while (!c.empty() && (c.back() == '\r' || c.back() == ' ' || c.back() == '\t')) c.pop_back();
      while (!c.empty() && (c.front() == ' ' || c.front() == '\t')) c.erase(0, 1);
      if (c == col) return true;
    }
    return false;
  };
  LinePlan plan;
  plan.path = path;
  std::vector<std::string> cols;
  if (has("lat1_deg") || has("lon1_deg")) {
    plan.form = LinePlanForm::kEndPoints;
    cols = {"name", "lat1_deg", "lon1_deg", "lat2_deg", "lon2_deg"};
  } else if (has("start_s") || has("end_s")) {
    plan.form = LinePlanForm::kTimeWindows;
    cols = {"name", "start_s", "end_s"};
  } else {
    throw InputError(path + ":1: not a line plan: expected a GeoJSON FeatureCollection of LineStrings, or a CSV "
                            "with the columns name,lat1_deg,lon1_deg,lat2_deg,lon2_deg (end points) or "
                            "name,start_s,end_s (time windows); the header is '" + header.substr(0, 200) + "'");
  }
  CsvReader r(path, cols);
  while (r.next()) {
    PlannedLine l;
    l.where = path + ":" + std::to_string(r.line());
    l.name = std::string(r.text(0));
    while (!l.name.empty() && (l.name.back() == ' ' || l.name.back() == '\r')) l.name.pop_back();
    while (!l.name.empty() && l.name.front() == ' ') l.name.erase(0, 1);
    check_name(l.name, l.where);
    if (plan.form == LinePlanForm::kEndPoints) {
      const double lat1 = r.value(1), lon1 = r.value(2), lat2 = r.value(3), lon2 = r.value(4);
      check_position(lat1, lon1, l.where, "lat1_deg", "lon1_deg");
      check_position(lat2, lon2, l.where, "lat2_deg", "lon2_deg");
      l.vertices_deg = {{lat1, lon1}, {lat2, lon2}};
      set_ends(l);
    } else {
      l.start_s = r.value(1);
      l.end_s = r.value(2);
      if (!std::isfinite(l.start_s) || !std::isfinite(l.end_s) || !(l.end_s > l.start_s))
        throw InputError(l.where + ": end_s: " + std::to_string(l.end_s) + " is not after start_s " +
                         std::to_string(l.start_s));
    }
    plan.lines.push_back(std::move(l));
  }
  return plan;
}

/// One position [lon, lat(, h)] of a LineString.
std::array<double, 2> geojson_position(const nlohmann::json& p, const std::string& where) {
  if (!p.is_array() || p.size() < 2 || p.size() > 3 || !p[0].is_number() || !p[1].is_number())
    throw InputError(where + ": a position is [lon, lat] or [lon, lat, h] in degrees (RFC 7946 §3.1.1)");
  const double lon = p[0].get<double>(), lat = p[1].get<double>();
  check_position(lat, lon, where, "latitude (2nd)", "longitude (1st)");
  return {lat, lon};
}

PlannedLine geojson_line(const nlohmann::json& f, const std::string& where) {
  if (!f.is_object() || f.value("type", "") != "Feature")
    throw InputError(where + ": type: not a Feature");
  PlannedLine l;
  l.where = where;
  const auto props = f.find("properties");
  if (props == f.end() || !props->is_object() || !props->contains("name") || !(*props)["name"].is_string())
    throw InputError(where + ".properties.name: missing (every planned line needs a string \"name\")");
  l.name = (*props)["name"].get<std::string>();
  check_name(l.name, where + ".properties");
  const auto g = f.find("geometry");
  if (g == f.end() || !g->is_object())
    throw InputError(where + ".geometry: missing (a planned line is a LineString)");
  const std::string type = g->value("type", "");
  if (type != "LineString")
    throw InputError(where + ".geometry.type: '" + type + "' is not a LineString (planned line '" + l.name + "')");
  const auto c = g->find("coordinates");
  if (c == g->end() || !c->is_array() || c->size() < 2)
    throw InputError(where + ".geometry.coordinates: a LineString needs two or more positions");
  for (std::size_t k = 0; k < c->size(); ++k)
    l.vertices_deg.push_back(geojson_position((*c)[k], where + ".geometry.coordinates[" + std::to_string(k) + "]"));
  set_ends(l);
  return l;
}

LinePlan read_geojson_plan(const std::string& path, const std::string& text) {
  const nlohmann::json j = parse_json_text(text, path);
  if (!j.is_object() || j.value("type", "") != "FeatureCollection" || !j.contains("features") ||
      !j["features"].is_array())
    throw InputError(path + ": not a line plan: a GeoJSON plan is a FeatureCollection with a \"features\" array");
  LinePlan plan;
  plan.path = path;
  plan.form = LinePlanForm::kGeoJson;
  const nlohmann::json& fs = j["features"];
  for (std::size_t i = 0; i < fs.size(); ++i)
    plan.lines.push_back(geojson_line(fs[i], path + ": features[" + std::to_string(i) + "]"));
  return plan;
}

/// Unique names, no overlapping windows, not empty.
void check_plan(const LinePlan& plan) {
  if (plan.lines.empty()) throw InputError(plan.path + ": the line plan has no lines");
  std::set<std::string> names;
  for (const PlannedLine& l : plan.lines)
    if (!names.insert(l.name).second) throw InputError(l.where + ": name: '" + l.name + "' is planned twice");
  if (!plan.has_time_windows()) return;
  std::vector<const PlannedLine*> by_start;
  for (const PlannedLine& l : plan.lines) by_start.push_back(&l);
  std::sort(by_start.begin(), by_start.end(),
            [](const PlannedLine* a, const PlannedLine* b) { return a->start_s < b->start_s; });
  for (std::size_t k = 1; k < by_start.size(); ++k)
    if (by_start[k]->start_s < by_start[k - 1]->end_s)
      throw InputError(by_start[k]->where + ": start_s: window of '" + by_start[k]->name + "' overlaps that of '" +
                       by_start[k - 1]->name + "' (" + by_start[k - 1]->where + "); a product row has one line");
}

}  // namespace

const char* line_plan_form_name(LinePlanForm form) {
  switch (form) {
    case LinePlanForm::kEndPoints: return "end points";
    case LinePlanForm::kTimeWindows: return "time windows";
    case LinePlanForm::kGeoJson: return "GeoJSON";
  }
  return "?";
}

LinePlan read_line_plan(const std::string& path) {
  const std::string text = slurp(path);
  std::size_t first = 0;
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) first = 3;  // UTF-8 byte-order mark
  first = text.find_first_not_of(" \t\r\n", first);
  if (first == std::string::npos) throw InputError(path + ": the line plan is empty");
  LinePlan plan;
  if (text[first] == '{') {
    plan = read_geojson_plan(path, text);
  } else {
    const std::size_t eol = text.find('\n', first);
    plan = read_csv_plan(path, text.substr(first, eol == std::string::npos ? std::string::npos : eol - first));
  }
  check_plan(plan);
  return plan;
}

void write_line_plan_csv(const std::vector<PlannedLine>& lines, const std::string& path) {
  CsvWriter w(path, {"name", "lat1_deg", "lon1_deg", "lat2_deg", "lon2_deg"});
  for (const PlannedLine& l : lines) {
    w.text(l.name);
    w.num(l.lat1_deg);
    w.num(l.lon1_deg);
    w.num(l.lat2_deg);
    w.num(l.lon2_deg);
    w.end_row();
  }
  w.close();
}

}  // namespace strapgrav
