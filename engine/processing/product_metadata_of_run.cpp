#include "engine/processing/product_metadata_of_run.hpp"

#include "engine/earth/earth.hpp"
#include "engine/formats/gps_time.hpp"

namespace strapgrav {

namespace {

std::optional<std::vector<ProductInput>> report_inputs(const nlohmann::json& report) {
  if (!report.contains("inputs") || !report.at("inputs").is_array()) return std::nullopt;
  std::vector<ProductInput> inputs;
  auto text = [](const nlohmann::json& o, const char* k) {
    return o.contains(k) && o.at(k).is_string() ? o.at(k).get<std::string>() : std::string();
  };
  for (const nlohmann::json& i : report.at("inputs"))
    inputs.push_back({text(i, "role"), text(i, "file"), text(i, "format"), text(i, "sha256")});
  return inputs;
}

}  // namespace

ProductMetadata product_metadata_of_run(const ProcessResult& r, const ProcessingConfig& config,
                                        const nlohmann::json& report) {
  ProductMetadata m;
  m.from_file = true;
  if (report.contains("software") && report.at("software").is_object()) {
    const nlohmann::json& s = report.at("software");
    m.software_name = s.value("name", "");
    m.software_version = s.value("version", "");
  }
  // gravity_product.cpp: the zero-phase Gaussian (math/lowpass.hpp) unless raw.
  m.filter_type = config.raw ? "none" : "gaussian-lowpass";
  m.filter_length_s = config.filter_length_s;
  m.output_rate_hz = config.output_rate_hz;
  m.normal_gravity = earth::kNormalGravityModelName;
  m.horizontal_datum = "WGS84 geodetic latitude and longitude, degrees";
  m.height_datum = "WGS84 ellipsoidal height, m";
  // DESIGN.md "Time base": the IMU file's time base; IMR and CSV times below
  // one week are GPS seconds of week.
  m.time_base = r.start_s < kGpsWeek_s ? "GPS seconds of week (the IMU file's time base)"
                                       : "GPS seconds (the IMU file's time base)";
  const Closure& c = r.products.closure;
  m.drift_correction = config.drift_correction && c.valid;
  if (c.valid) m.drift_mgal_per_h = c.drift_mgal_per_h;
  m.adjustment = ProductAdjustment{};
  m.inputs = report_inputs(report);
  return m;
}

}  // namespace strapgrav
