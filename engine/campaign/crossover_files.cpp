// What `strapgrav crossovers` writes (see crossover_files.hpp).
#include "engine/campaign/crossover_files.hpp"

#include <cmath>
#include <map>

#include "engine/core/error.hpp"
#include "engine/formats/csv.hpp"

namespace strapgrav {

namespace {

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

const std::vector<std::string>& crossover_columns() {
  static const std::vector<std::string> columns{
      "flight_a",   "line_a",   "flight_b",   "line_b",     "lat_deg",    "lon_deg",   "time_a_s",
      "time_b_s",   "h_a_m",    "h_b_m",      "dgd_a_mgal", "dgd_b_mgal", "diff_mgal", "diff_adjusted_mgal",
      "rejected"};
  return columns;
}

void write_crossovers_csv(const std::vector<SurveyLine>& lines, const std::vector<Crossover>& crossovers,
                          const AdjustmentResult& adjustment, const std::string& path) {
  CsvWriter w(path, crossover_columns());
  for (std::size_t i = 0; i < crossovers.size(); ++i) {
    const Crossover& x = crossovers[i];
    w.text(lines[x.line_a].flight);
    w.text(lines[x.line_a].line);
    w.text(lines[x.line_b].flight);
    w.text(lines[x.line_b].line);
    w.fixed(x.lat_deg, 9);
    w.fixed(x.lon_deg, 9);
    w.num(x.a.time_s);
    w.num(x.b.time_s);
    w.fixed(x.a.h_m, 3);
    w.fixed(x.b.h_m, 3);
    w.fixed(x.a.dgd_mgal, 4);
    w.fixed(x.b.dgd_mgal, 4);
    w.fixed(x.diff_mgal(), 4);
    w.fixed(adjustment.diff_adjusted_mgal[i], 4);
    w.num(adjustment.rejected[i] ? 1.0 : 0.0);
    w.end_row();
  }
  w.close();
}

std::string to_string(AdjustmentModel model) { return model == AdjustmentModel::kBias ? "bias" : "bias-drift"; }

AdjustmentModel adjustment_model_from_string(const std::string& name, const std::string& field) {
  if (name == "bias") return AdjustmentModel::kBias;
  if (name == "bias-drift") return AdjustmentModel::kBiasDrift;
  throw InputError(field, "'" + name + "' is not a model: bias | bias-drift");
}

nlohmann::json adjustment_json(const AdjustmentResult& a) {
  std::size_t rejected = 0;
  for (bool r : a.rejected) rejected += r ? 1 : 0;
  nlohmann::json units = nlohmann::json::array();
  for (const UnitCorrection& u : a.units) {
    units.push_back({{"flight", u.flight},
                     {"line", u.line},
                     {"bias_mgal", u.bias_mgal},
                     {"drift_mgal_per_h", u.drift_mgal_per_h},
                     {"sigma_mgal", number_or_null(u.sigma_mgal)},
                     {"sigma_drift_mgal_per_h", number_or_null(u.sigma_drift_mgal_per_h)},
                     {"t_mid_s", u.t_mid_s},
                     {"crossovers", u.crossovers},
                     {"connected", u.connected},
                     {"drift_estimated", u.drift_estimated}});
  }
  return {{"model", to_string(a.options.model)},
          {"unit", a.options.unit == AdjustmentUnit::kLine ? "line" : "flight"},
          {"datum", a.options.datum.empty() ? "mean" : a.options.datum},
          {"weighted", a.options.weighted},
          {"crossovers", a.used + rejected},
          {"used", a.used},
          {"rejected", rejected},
          {"reject_k", a.options.reject_k},
          {"iterations", a.iterations},
          {"rms_before_mgal", a.rms_before_mgal},
          {"rms_after_mgal", a.rms_after_mgal},
          {"single_line_before_mgal", a.rms_before_mgal / std::sqrt(2.0)},
          {"single_line_after_mgal", a.rms_after_mgal / std::sqrt(2.0)},
          {"sigma0", a.sigma0},
          {"lines", units}};
}

std::vector<ProductRow> adjusted_product(const std::string& flight, std::vector<ProductRow> rows,
                                         const AdjustmentResult& a) {
  std::map<std::string, const UnitCorrection*> by_line;
  const UnitCorrection* whole_flight = nullptr;
  for (const UnitCorrection& u : a.units) {
    if (u.flight != flight || !u.connected) continue;
    if (a.options.unit == AdjustmentUnit::kFlight) whole_flight = &u;
    else by_line[u.line] = &u;
  }
  for (ProductRow& r : rows) {
    const UnitCorrection* u = whole_flight;
    if (!u && !r.line.empty()) {
      auto it = by_line.find(r.line);
      if (it != by_line.end()) u = it->second;
    }
    if (!u) continue;
    r.dg_mgal.z() -= u->at(r.time_s);
    if (std::isfinite(u->sigma_mgal))
      r.sdg_mgal.z() = std::sqrt(r.sdg_mgal.z() * r.sdg_mgal.z() + u->sigma_mgal * u->sigma_mgal);
  }
  return rows;
}

ProductMetadata adjusted_product_metadata(ProductMetadata source, const AdjustmentResult& a) {
  ProductAdjustment adj;
  adj.applied = true;
  adj.method = "crossover adjustment";
  adj.model = to_string(a.options.model);
  adj.datum = a.options.datum.empty() ? "mean" : a.options.datum;
  adj.unit = a.options.unit == AdjustmentUnit::kLine ? "line" : "flight";
  adj.file = "../adjustment.json";
  source.adjustment = adj;
  return source;
}

}  // namespace strapgrav
