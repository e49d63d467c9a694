// `strapgrav evaluate`: accuracy of a gravity product against a simulation's
// truth, on the lines, with the product's filter applied to the truth.
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <optional>

#include "engine/formats/gravity_csv.hpp"
#include "engine/formats/json_reader.hpp"
#include "engine/formats/product_metadata.hpp"
#include "engine/analysis/product_evaluation.hpp"
#include "server/cli/commands.hpp"

namespace strapgrav::cli {

namespace {

/// The filter length the product was made with: its metadata (product.json
/// beside gravity.csv: 0 for a raw product), or for a product older than
/// product.json its report.json (config.filter); none when it has neither
/// (a file from elsewhere).
std::optional<double> product_filter_length_s(const std::string& product) {
  const std::filesystem::path dir = std::filesystem::path(product).parent_path();
  const ProductMetadata m = read_product_metadata(dir.string());
  if (m.from_file && m.filter_type == "none") return 0.0;
  if (m.from_file && std::isfinite(m.filter_length_s)) return m.filter_length_s;
  const std::filesystem::path report = dir / "report.json";
  if (!std::filesystem::exists(report)) return std::nullopt;
  const nlohmann::json j = read_json_file(report.string());
  const nlohmann::json* f = j.contains("config") && j["config"].contains("filter") ? &j["config"]["filter"] : nullptr;
  if (f == nullptr || !f->contains("length_s") || !(*f)["length_s"].is_number())
    throw InputError(report.string() + ": config.filter.length_s: missing (not a report written by process)");
  if (f->value("raw", false)) return 0.0;
  return (*f)["length_s"].get<double>();
}

}  // namespace

void add_evaluate(CLI::App& app, Registry& reg) {
  struct Opts {
    std::string product, truth;
    double length_s = -1;  // < 0: the product's
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = app.add_subcommand("evaluate", "Accuracy of gravity.csv against a simulation's truth.csv on the lines");
  c->add_option("--product", o->product, "gravity.csv written by process")->required();
  c->add_option("--truth", o->truth, "truth.csv written by simulate")->required();
  c->add_option("--length-s", o->length_s,
                "filter length applied to the truth, s (0 = none; -1: the product's, from its report.json, else 120)");
  add_former_name(c, "--length", o->length_s);
  c->add_flag("--json", o->json, "print JSON");
  reg.push_back({c, [o]() {
    const std::optional<double> made_with = product_filter_length_s(o->product);
    if (o->length_s < 0) o->length_s = made_with.value_or(120.0);
    else if (made_with && *made_with != o->length_s)
      std::cerr << "evaluate: warning: the truth is filtered with L = " << o->length_s << " s but the product was made with "
                << *made_with << " s: the comparison mixes resolutions\n";
    const auto rows = read_gravity_csv(o->product);
    const auto truth = read_truth_csv(o->truth);
    const ProductAccuracy a = evaluate_product(rows, truth, o->length_s, truth_static_periods(truth));
    if (a.samples == 0) throw InputError(o->product + ": no product epochs on lines to compare");
    auto v3 = [](const Eigen::Vector3d& v) { return nlohmann::json{v.x(), v.y(), v.z()}; };
    if (o->json) {
      std::cout << nlohmann::json{{"samples", a.samples}, {"rms_error_mgal", v3(a.rms_error_mgal)},
                                  {"mean_error_mgal", v3(a.mean_error_mgal)}, {"max_error_mgal", v3(a.max_error_mgal)},
                                  {"rms_sigma_mgal", v3(a.rms_sigma_mgal)}, {"rms_signal_mgal", v3(a.rms_truth_mgal)},
                                  {"filter_length_s", o->length_s}}.dump(2)
                << "\n";
      return 0;
    }
    std::cout << std::fixed << std::setprecision(3) << "accuracy on the lines (" << a.samples
              << " epochs, truth filtered with L = " << std::setprecision(0) << o->length_s << " s):\n"
              << std::setprecision(3)
              << "  RMS error   N/E/D: " << a.rms_error_mgal.transpose() << " mGal\n"
              << "  mean error  N/E/D: " << a.mean_error_mgal.transpose() << " mGal\n"
              << "  max |error| N/E/D: " << a.max_error_mgal.transpose() << " mGal\n"
              << "  RMS sigma   N/E/D: " << a.rms_sigma_mgal.transpose() << " mGal\n"
              << "  RMS signal  N/E/D: " << a.rms_truth_mgal.transpose() << " mGal\n";
    return 0;
  }});
}

}  // namespace strapgrav::cli
