#include "engine/formats/product_metadata.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/formats/atomic_file.hpp"
#include "engine/formats/json_reader.hpp"

namespace strapgrav {

namespace {

nlohmann::json text_or_null(const std::string& s) { return s.empty() ? nlohmann::json(nullptr) : nlohmann::json(s); }
nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

/// What δg in gravity.csv is (DESIGN.md "Conventions").
constexpr const char* kQuantity =
    "gravity disturbance vector dg = g - gamma (actual minus normal gravity at the same point, "
    "NED components); dgd > 0: gravity stronger than normal";
/// What the filter length means (DESIGN.md "File formats", gravity.csv).
constexpr const char* kFilterDefinition =
    "zero-phase low-pass; length_s is the period passed at half amplitude (a Gaussian of sigma_t = 0.187 length_s)";

nlohmann::json adjustment_json(const ProductAdjustment& a) {
  if (!a.applied) return {{"applied", false}};
  return {{"applied", true}, {"method", a.method}, {"model", a.model},
          {"datum", a.datum}, {"unit", a.unit}, {"file", text_or_null(a.file)}};
}

/// A string member that may be null or absent (unknown); empty when so.
std::string string_or_unknown(const nlohmann::json& o, const char* key, const std::string& where) {
  if (!o.is_object() || !o.contains(key) || o.at(key).is_null()) return {};
  if (!o.at(key).is_string()) throw InputError(where + "." + key, "not a string");
  return o.at(key).get<std::string>();
}

double number_or_unknown(const nlohmann::json& o, const char* key, const std::string& where) {
  if (!o.is_object() || !o.contains(key) || o.at(key).is_null()) return kNaN;
  if (!o.at(key).is_number()) throw InputError(where + "." + key, "not a number");
  return o.at(key).get<double>();
}

/// The member `key` of `j` as an object, or null when absent or null.
const nlohmann::json& member(const nlohmann::json& j, const char* key, const std::string& where) {
  static const nlohmann::json null_json;
  if (!j.contains(key) || j.at(key).is_null()) return null_json;
  if (!j.at(key).is_object()) throw InputError(where + "." + key, "not an object");
  return j.at(key);
}

std::optional<ProductAdjustment> adjustment_from_json(const nlohmann::json& a, const std::string& where) {
  if (a.is_null()) return std::nullopt;
  if (!a.contains("applied") || !a.at("applied").is_boolean()) throw InputError(where + ".applied", "not a boolean");
  ProductAdjustment r;
  r.applied = a.at("applied").get<bool>();
  r.method = string_or_unknown(a, "method", where);
  r.model = string_or_unknown(a, "model", where);
  r.datum = string_or_unknown(a, "datum", where);
  r.unit = string_or_unknown(a, "unit", where);
  r.file = string_or_unknown(a, "file", where);
  return r;
}

std::optional<std::vector<ProductInput>> inputs_from_json(const nlohmann::json& j, const std::string& name) {
  if (!j.contains("inputs") || j.at("inputs").is_null()) return std::nullopt;
  if (!j.at("inputs").is_array()) throw InputError(name + ".inputs", "not an array");
  std::vector<ProductInput> inputs;
  for (std::size_t i = 0; i < j.at("inputs").size(); ++i) {
    const std::string where = std::string(name).append(".inputs[").append(std::to_string(i)).append("]");
    const nlohmann::json& x = j.at("inputs")[i];
    inputs.push_back({string_or_unknown(x, "role", where), string_or_unknown(x, "file", where),
                      string_or_unknown(x, "format", where), string_or_unknown(x, "sha256", where)});
  }
  return inputs;
}

}  // namespace

const std::vector<ProductColumn>& gravity_csv_columns() {
  static const std::vector<ProductColumn> columns{
      {"time_s", "s", "time of the sample in the IMU file's time base (GPS time)"},
      {"lat_deg", "deg", "geodetic latitude, WGS84"},
      {"lon_deg", "deg", "longitude, WGS84 (east positive)"},
      {"h_m", "m", "ellipsoidal height above WGS84"},
      {"line", "", "survey line id (L… lines, T… ties); empty off the lines"},
      {"dgn_mgal", "mGal", "gravity disturbance, north component"},
      {"dge_mgal", "mGal", "gravity disturbance, east component"},
      {"dgd_mgal", "mGal", "gravity disturbance, down component (the scalar product); > 0: stronger than normal"},
      {"sdgn_mgal", "mGal", "1-sigma of dgn_mgal (smoother)"},
      {"sdge_mgal", "mGal", "1-sigma of dge_mgal (smoother)"},
      {"sdgd_mgal", "mGal", "1-sigma of dgd_mgal (smoother)"}};
  return columns;
}

std::vector<std::string> unknown_metadata(const ProductMetadata& m) {
  std::vector<std::string> u;
  if (m.software_version.empty()) u.emplace_back("software");
  if (m.filter_type.empty() || !std::isfinite(m.filter_length_s)) u.emplace_back("filter");
  if (m.normal_gravity.empty()) u.emplace_back("normal_gravity");
  if (m.height_datum.empty() || m.time_base.empty()) u.emplace_back("datum");
  if (!m.drift_correction) u.emplace_back("drift_correction");
  if (!m.adjustment) u.emplace_back("adjustment");
  if (!m.inputs) u.emplace_back("inputs");
  return u;
}

nlohmann::json to_json(const ProductMetadata& m) {
  nlohmann::json columns = nlohmann::json::array();
  for (const ProductColumn& c : m.columns) columns.push_back({{"name", c.name}, {"unit", c.unit}, {"meaning", c.meaning}});
  nlohmann::json inputs = nullptr;
  if (m.inputs) {
    inputs = nlohmann::json::array();
    for (const ProductInput& i : *m.inputs)
      inputs.push_back({{"role", i.role}, {"file", i.file}, {"format", i.format}, {"sha256", i.sha256}});
  }
  nlohmann::json software = nullptr;
  if (!m.software_version.empty()) software = {{"name", m.software_name}, {"version", m.software_version}};
  nlohmann::json filter = nullptr;
  if (!m.filter_type.empty())
    filter = {{"type", m.filter_type}, {"length_s", number_or_null(m.filter_length_s)},
              {"output_rate_hz", number_or_null(m.output_rate_hz)}, {"definition", kFilterDefinition}};
  nlohmann::json drift = nullptr;
  if (m.drift_correction) drift = {{"applied", *m.drift_correction}, {"drift_mgal_per_h", number_or_null(m.drift_mgal_per_h)}};
  return {{"format", kProductFormat},
          {"version", kProductFormatVersion},
          {"software", software},
          {"product", {{"file", "gravity.csv"}, {"quantity", kQuantity}}},
          {"filter", filter},
          {"normal_gravity", m.normal_gravity.empty() ? nlohmann::json(nullptr) : nlohmann::json{{"model", m.normal_gravity}}},
          {"datum",
           {{"horizontal", text_or_null(m.horizontal_datum)}, {"height", text_or_null(m.height_datum)},
            {"time_base", text_or_null(m.time_base)}}},
          {"drift_correction", drift},
          {"adjustment", m.adjustment ? adjustment_json(*m.adjustment) : nlohmann::json(nullptr)},
          {"columns", columns},
          {"inputs", inputs}};
}

ProductMetadata product_metadata_from_json(const nlohmann::json& j, const std::string& name) {
  if (!j.is_object()) throw InputError(name, "not a JSON object");
  if (!j.contains("format") || j.at("format") != kProductFormat)
    throw InputError(name + ".format", std::string("not \"").append(kProductFormat).append("\""));
  if (!j.contains("version") || !j.at("version").is_number_integer() || j.at("version").get<int>() != kProductFormatVersion)
    throw InputError(name + ".version", "not a version this strapgrav reads (" +
                                            std::to_string(kProductFormatVersion) + ")");
  // Members are read by name and unknown ones ignored: a later minor
  // addition to product.json must not make an older exporter refuse it.
  ProductMetadata m;
  m.from_file = true;
  const nlohmann::json& sw = member(j, "software", name);
  m.software_name = string_or_unknown(sw, "name", name + ".software");
  m.software_version = string_or_unknown(sw, "version", name + ".software");
  const nlohmann::json& f = member(j, "filter", name);
  m.filter_type = string_or_unknown(f, "type", name + ".filter");
  m.filter_length_s = number_or_unknown(f, "length_s", name + ".filter");
  m.output_rate_hz = number_or_unknown(f, "output_rate_hz", name + ".filter");
  m.normal_gravity = string_or_unknown(member(j, "normal_gravity", name), "model", name + ".normal_gravity");
  const nlohmann::json& d = member(j, "datum", name);
  m.horizontal_datum = string_or_unknown(d, "horizontal", name + ".datum");
  m.height_datum = string_or_unknown(d, "height", name + ".datum");
  m.time_base = string_or_unknown(d, "time_base", name + ".datum");
  const nlohmann::json& dc = member(j, "drift_correction", name);
  if (!dc.is_null()) {
    if (!dc.contains("applied") || !dc.at("applied").is_boolean())
      throw InputError(name + ".drift_correction.applied", "not a boolean");
    m.drift_correction = dc.at("applied").get<bool>();
    m.drift_mgal_per_h = number_or_unknown(dc, "drift_mgal_per_h", name + ".drift_correction");
  }
  m.adjustment = adjustment_from_json(member(j, "adjustment", name), name + ".adjustment");
  if (j.contains("columns") && j.at("columns").is_array()) {
    m.columns.clear();
    for (const nlohmann::json& c : j.at("columns"))
      m.columns.push_back({string_or_unknown(c, "name", name + ".columns"), string_or_unknown(c, "unit", name + ".columns"),
                           string_or_unknown(c, "meaning", name + ".columns")});
  }
  m.inputs = inputs_from_json(j, name);
  return m;
}

void write_product_metadata(const ProductMetadata& m, const std::string& dir) {
  write_file_atomically(dir + "/product.json", to_json(m).dump(2) + "\n");
}

ProductMetadata read_product_metadata(const std::string& dir) {
  const std::string path = dir + "/product.json";
  if (!std::filesystem::exists(path)) return ProductMetadata{};
  return product_metadata_from_json(read_json_file(path), path);
}

std::vector<std::string> metadata_text_lines(const ProductMetadata& m) {
  auto known = [](const std::string& s) { return s.empty() ? std::string("unknown") : s; };
  auto num = [](double v) {
    std::ostringstream os;
    os << v;
    return std::isfinite(v) ? os.str() : std::string("unknown");
  };
  std::vector<std::string> l;
  l.push_back(std::string("format: ").append(kProductFormat).append(" version ").append(std::to_string(kProductFormatVersion)));
  l.push_back("metadata: " + std::string(m.from_file ? "product.json" : "none (no product.json: a product older than it)"));
  l.push_back("software: " + (m.software_version.empty() ? std::string("unknown") : m.software_name + " " + m.software_version));
  l.push_back(std::string("quantity: ") + kQuantity);
  l.push_back("filter: " + (m.filter_type.empty() ? std::string("unknown")
                                                  : m.filter_type + ", length " + num(m.filter_length_s) +
                                                        " s (period passed at half amplitude), rows at " +
                                                        num(m.output_rate_hz) + " Hz"));
  l.push_back("normal_gravity: " + known(m.normal_gravity));
  l.push_back("horizontal_datum: " + known(m.horizontal_datum));
  l.push_back("height_datum: " + known(m.height_datum));
  l.push_back("time_base: " + known(m.time_base));
  l.push_back("drift_correction: " +
              (!m.drift_correction ? std::string("unknown")
                                   : (*m.drift_correction ? "applied, " + num(m.drift_mgal_per_h) + " mGal/h removed"
                                                          : std::string("not applied"))));
  const ProductAdjustment* a = m.adjustment ? &*m.adjustment : nullptr;
  l.push_back("adjustment: " + (!a ? std::string("unknown")
                                   : (!a->applied ? std::string("none")
                                                  : a->method + ", model " + a->model + ", datum " + a->datum +
                                                        ", per " + a->unit + (a->file.empty() ? "" : " (" + a->file + ")"))));
  if (m.inputs)
    for (const ProductInput& i : *m.inputs)
      l.push_back("input: " + i.role + " " + i.file + " (" + i.format + ") sha256 " + i.sha256);
  else
    l.emplace_back("input: unknown");
  const auto u = unknown_metadata(m);
  if (!u.empty()) {
    std::string s = "unknown_metadata:";
    for (const auto& k : u) s.append(" ").append(k);
    l.push_back(s);
  }
  return l;
}

}  // namespace strapgrav
