// The crossover pipeline of a campaign (see campaign_crossovers.hpp).
#include "engine/campaign/campaign_crossovers.hpp"

#include <algorithm>
#include <cmath>

#include "engine/campaign/crossover_files.hpp"
#include "engine/core/error.hpp"

namespace strapgrav {

double default_max_gap_s(const std::vector<ProductRow>& rows) {
  std::vector<double> dt;
  dt.reserve(rows.size());
  for (std::size_t i = 1; i < rows.size(); ++i) dt.push_back(rows[i].time_s - rows[i - 1].time_s);
  if (dt.empty()) return 3.0;
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  return 3.0 * dt[dt.size() / 2];
}

void CampaignCrossoverBuilder::add_flight(const std::string& flight, const std::vector<ProductRow>& rows,
                                          const std::string& field) {
  if (std::find(result_.flights.begin(), result_.flights.end(), flight) != result_.flights.end())
    throw InputError(field, "two products are both of flight '" + flight + "'");
  result_.flights.push_back(flight);
  const double gap = options_.max_gap_s > 0.0 ? options_.max_gap_s : default_max_gap_s(rows);
  for (SurveyLine& l : split_into_lines(flight, rows, gap)) result_.lines.push_back(std::move(l));
}

CampaignCrossovers CampaignCrossoverBuilder::finish() && {
  result_.crossovers = find_crossovers(result_.lines, options_.search);
  result_.adjustment = adjust_crossovers(result_.lines, result_.crossovers, options_.adjustment);
  return std::move(result_);
}

nlohmann::json crossover_rows_json(const CampaignCrossovers& c) {
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t i = 0; i < c.crossovers.size(); ++i) {
    const Crossover& x = c.crossovers[i];
    rows.push_back({{"flight_a", c.lines[x.line_a].flight},
                    {"line_a", c.lines[x.line_a].line},
                    {"flight_b", c.lines[x.line_b].flight},
                    {"line_b", c.lines[x.line_b].line},
                    {"lat_deg", x.lat_deg},
                    {"lon_deg", x.lon_deg},
                    {"time_a_s", x.a.time_s},
                    {"time_b_s", x.b.time_s},
                    {"h_a_m", number(x.a.h_m)},
                    {"h_b_m", number(x.b.h_m)},
                    {"dgd_a_mgal", x.a.dgd_mgal},
                    {"dgd_b_mgal", x.b.dgd_mgal},
                    {"diff_mgal", x.diff_mgal()},
                    {"diff_adjusted_mgal", number(c.adjustment.diff_adjusted_mgal[i])},
                    {"rejected", static_cast<bool>(c.adjustment.rejected[i])}});
  }
  return rows;
}

}  // namespace strapgrav
