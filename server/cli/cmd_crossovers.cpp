// `strapgrav crossovers`: the crossovers of a campaign's products and their
// least-squares adjustment (DESIGN.md "Crossovers and campaign adjustment").
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>

#include "engine/campaign/campaign_crossovers.hpp"
#include "engine/campaign/crossover_files.hpp"
#include "engine/core/error.hpp"
#include "server/cli/commands.hpp"

namespace strapgrav::cli {

namespace {

struct CrossoverOpts {
  std::vector<std::string> products;
  std::string out, model = "bias", datum = "mean", per = "line";
  double reject_k = 3.0, max_gap_s = 0.0, min_separation_s = 0.0, drift_prior = 1.0;
  double min_angle_deg = kCampaignMinCrossingAngle_deg;
  bool unweighted = false, json = false;
};

/// The flight name of a product directory: its base name.
std::string flight_of(const std::string& dir) {
  std::filesystem::path p(dir);
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

int run_crossovers(const CrossoverOpts& o) {
  CampaignCrossoverOptions co;
  co.max_gap_s = o.max_gap_s;
  co.search.min_time_separation_s = o.min_separation_s;
  co.search.min_angle_deg = o.min_angle_deg;
  AdjustmentOptions& ao = co.adjustment;
  ao.model = adjustment_model_from_string(o.model, "--model");
  ao.unit = o.per == "flight" ? AdjustmentUnit::kFlight : AdjustmentUnit::kLine;
  ao.datum = o.datum == "mean" ? std::string() : o.datum;
  ao.weighted = !o.unweighted;
  ao.reject_k = o.reject_k;
  ao.drift_prior_mgal_per_h = o.drift_prior;
  // The pipeline the service runs too (engine/campaign/campaign_crossovers);
  // the flight is the directory's base name.
  CampaignCrossoverBuilder builder(co);
  std::vector<std::vector<ProductRow>> products;
  std::vector<ProductMetadata> metadata;  // read first: a bad product.json fails before anything is written
  for (const std::string& dir : o.products) {
    products.push_back(read_gravity_csv((std::filesystem::path(dir) / "gravity.csv").string()));
    metadata.push_back(read_product_metadata(dir));
    builder.add_flight(flight_of(dir), products.back(), "--products (the flight is the directory's base name)");
  }
  const CampaignCrossovers campaign = std::move(builder).finish();
  const std::vector<std::string>& flights = campaign.flights;
  const std::vector<SurveyLine>& lines = campaign.lines;
  const std::vector<Crossover>& xs = campaign.crossovers;
  const AdjustmentResult& r = campaign.adjustment;

  std::filesystem::create_directories(o.out);
  const std::filesystem::path out(o.out);
  write_crossovers_csv(lines, xs, r, (out / "crossovers.csv").string());
  const nlohmann::json adj = adjustment_json(r);
  std::ofstream((out / "adjustment.json").string()) << adj.dump(2) << "\n";
  for (std::size_t f = 0; f < flights.size(); ++f) {
    std::filesystem::create_directories(out / flights[f]);
    write_gravity_csv(adjusted_product(flights[f], products[f], r), (out / flights[f] / "gravity.csv").string());
    // product.json: the source product's metadata (unknown where it has
    // none) with the adjustment recorded.
    write_product_metadata(adjusted_product_metadata(metadata[f], r), (out / flights[f]).string());
  }
  if (o.json) {
    std::cout << adj.dump(2) << "\n";
    return 0;
  }
  std::cout << std::fixed << std::setprecision(3) << lines.size() << " line pieces of " << flights.size()
            << " flights, " << xs.size() << " crossovers (" << r.used << " used, " << xs.size() - r.used
            << " rejected)\n"
            << "crossover RMS before " << r.rms_before_mgal << " mGal (single line " << r.rms_before_mgal / std::sqrt(2.0)
            << "), after " << o.model << " adjustment " << r.rms_after_mgal << " mGal (single line "
            << r.rms_after_mgal / std::sqrt(2.0) << ")\n"
            << "wrote " << (out / "crossovers.csv").string() << ", " << (out / "adjustment.json").string()
            << " and the adjusted products " << (out / "FLIGHT" / "gravity.csv").string() << "\n";
  return 0;
}

}  // namespace

void add_crossovers(CLI::App& app, Registry& reg) {
  auto o = std::make_shared<CrossoverOpts>();
  CLI::App* c = app.add_subcommand("crossovers", "Crossovers of a campaign's products and their adjustment");
  c->add_option("--products", o->products, "product directories (each with gravity.csv; the flight is the name)")
      ->required()
      ->check(CLI::ExistingDirectory);
  c->add_option("--out", o->out, "directory for crossovers.csv, adjustment.json and FLIGHT/{gravity.csv,product.json}")->required();
  c->add_option("--model", o->model, "correction per unit: bias | bias-drift")
      ->check(CLI::IsMember({"bias", "bias-drift"}))
      ->capture_default_str();
  c->add_option("--datum", o->datum, "mean (mean correction zero) or FLIGHT/LINE (FLIGHT with --per flight) held at zero")
      ->capture_default_str();
  c->add_option("--per", o->per, "unit of the corrections: line | flight")
      ->check(CLI::IsMember({"line", "flight"}))
      ->capture_default_str();
  c->add_option("--reject-k", o->reject_k, "reject crossovers beyond this many robust sigma (0: none)")
      ->capture_default_str();
  c->add_option("--drift-prior-mgal-per-h", o->drift_prior, "prior 1-sigma of each drift (bias-drift; 0: none)")
      ->capture_default_str();
  c->add_option("--max-gap-s", o->max_gap_s, "a larger time step splits a line (default: 3 median steps)");
  c->add_option("--min-time-separation-s", o->min_separation_s,
                "skip crossovers of two passes closer in time than this")
      ->capture_default_str();
  c->add_option("--min-angle-deg", o->min_angle_deg,
                "skip crossovers of lines meeting at less than this angle (re-flown lines; 0: all, as x2sys)")
      ->capture_default_str();
  c->add_flag("--unweighted", o->unweighted, "equal weights (default: 1/(sigma_a^2 + sigma_b^2) from sdgd_mgal)");
  c->add_flag("--json", o->json, "print adjustment.json");
  reg.push_back({c, [o]() { return run_crossovers(*o); }});
}

}  // namespace strapgrav::cli
