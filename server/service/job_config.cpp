#include "server/service/job_config.hpp"

#include <cmath>

#include "db/catalog.hpp"
#include "engine/earth/earth.hpp"
#include "server/service/job_runner.hpp"

namespace strapgrav::server {

using nlohmann::json;

namespace {

/// One stored flight reference as an element of the processing config's "reference".
json reference_for_config(const json& r) {
  json x = {{"lat_deg", r.at("lat_deg")}, {"lon_deg", r.at("lon_deg")}, {"h_m", r.at("h_m")}};
  if (r.contains("dg_mgal")) {
    x["dg_mgal"] = r.at("dg_mgal");
  } else {
    // The down component of the normal gravity vector is |γ| (positive): the
    // disturbance is g − γ (DESIGN.md).
    const double lat = r.at("lat_deg").get<double>() * M_PI / 180.0;
    const double gamma_mgal = earth::normal_gravity_ned(lat, r.at("h_m").get<double>())(2) * 1e5;
    x["dg_mgal"] = r.at("g_mgal").get<double>() - gamma_mgal;
  }
  for (const char* h : {"dgn_mgal", "dge_mgal"})
    if (r.contains(h)) x[h] = r.at(h);
  return x;
}

}  // namespace

json effective_job_config(db::Connection& c, const db::ClaimedJob& job) {
  json cfg = json::parse(job.config_json);
  auto flight = db::get_flight(c, *job.flight_id);
  if (!flight) throw PermanentJobError("flight " + std::to_string(*job.flight_id) + " was deleted");
  auto campaign = db::get_campaign(c, flight->campaign_id);
  if (campaign && !cfg.contains("lever_arm_m")) cfg["lever_arm_m"] = campaign->lever_arm_m;
  // The flight's GNSS CSV layout, unless the job's config gives its own.
  const json format = json::parse(flight->gnss_format_json);
  for (const auto& [key, value] : format.items()) {
    json& gnss = cfg["gnss"];
    if (!gnss.contains(key)) gnss[key] = value;
  }
  if (!cfg.contains("reference")) {
    json refs = json::array();
    for (const json& r : json::parse(flight->reference_json)) refs.push_back(reference_for_config(r));
    cfg["reference"] = refs;
  }
  return cfg;
}

}  // namespace strapgrav::server
