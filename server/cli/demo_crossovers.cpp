// The crossover part of `strapgrav demo` (see demo_crossovers.hpp).
#include "server/cli/demo_crossovers.hpp"

#include <cmath>
#include <iomanip>
#include <iostream>

namespace strapgrav::cli::demo {

using nlohmann::json;

void make_cross_line(Scenario& s, int n) {
  PatternSpec& p = s.pattern;
  if (n % 2 != 0 || p.lines != 1 || (p.fly_ties && p.ties > 0)) return;
  // The start moves half a line along and half a line back across (the
  // lines go to the right of the heading), spherical degrees: the crossing
  // needs to be near the middle of both lines, not at an exact point.
  constexpr double kMetresPerDeg = 111195.0;
  const double half_m = 0.5 * p.length_km * 1000.0;
  const double h = p.heading_deg * M_PI / 180.0;
  const double north_m = half_m * (std::cos(h) + std::sin(h));
  const double east_m = half_m * (std::sin(h) - std::cos(h));
  p.start_lat_deg += north_m / kMetresPerDeg;
  p.start_lon_deg += east_m / (kMetresPerDeg * std::cos(p.start_lat_deg * M_PI / 180.0));
  p.heading_deg = std::fmod(p.heading_deg + 90.0, 360.0);
}

namespace {

std::string name_of(const std::map<std::string, std::string>& names, const json& id) {
  const std::string key = id.is_string() ? id.get<std::string>() : id.dump();
  auto it = names.find(key);
  return it == names.end() ? "flight " + key : it->second;
}

void print_rows(const json& rows, const std::map<std::string, std::string>& names) {
  constexpr std::size_t kShown = 12;
  // Indented: the table's rows are not flight rows (which start with the flight's name).
  std::cout << "   " << std::left << std::setw(18) << "line a" << std::setw(18) << "line b" << std::right << std::setw(12)
            << "a - b mGal" << std::setw(12) << "adjusted" << "\n";
  for (std::size_t i = 0; i < rows.size() && i < kShown; ++i) {
    const json& r = rows[i];
    std::cout << "   " << std::left << std::setw(18) << name_of(names, r["flight_a"]) + " " + r["line_a"].get<std::string>()
              << std::setw(18) << name_of(names, r["flight_b"]) + " " + r["line_b"].get<std::string>() << std::right
              << fmt(r["diff_mgal"], 2, 12) << fmt(r["diff_adjusted_mgal"], 2, 12)
              << (r["rejected"].get<bool>() ? "  (rejected)" : "") << "\n";
  }
  if (rows.size() > kShown) std::cout << "   … " << rows.size() - kShown << " more\n";
}

}  // namespace

void print_crossovers(DemoClient& api, std::int64_t cid, const std::map<std::string, std::string>& names) {
  const std::string route = "/v1/campaigns/" + std::to_string(cid) + "/crossovers";
  const json x = expect(api.get(route), 200, "crossovers").parsed();
  std::cout << "\n== crossovers (GET " << route << "; each flight's latest successful job)\n";
  print_rows(x["crossovers"], names);
  for (const std::string model : {"bias", "bias-drift"}) {
    const json adj = model == "bias" ? x["adjustment"]
                                     : expect(api.get(route + "?model=" + model), 200, "crossovers").parsed()["adjustment"];
    std::cout << "crossover RMS (" << adj["used"] << " of " << adj["crossovers"] << " crossovers, " << x["lines"]
              << " line pieces): before " << fmt(adj["rms_before_mgal"], 2, 0) << " mGal, after the " << model
              << " adjustment per line " << fmt(adj["rms_after_mgal"], 2, 0) << " mGal (single line "
              << fmt(adj["single_line_before_mgal"], 2, 0) << " -> " << fmt(adj["single_line_after_mgal"], 2, 0)
              << ")\n";
  }
}

}  // namespace strapgrav::cli::demo
