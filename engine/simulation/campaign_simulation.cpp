// A campaign flown and written (see campaign_simulation.hpp).
#include "engine/simulation/campaign_simulation.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numeric>

#include "engine/core/units.hpp"
#include "engine/formats/atomic_file.hpp"
#include "engine/formats/gps_time.hpp"

namespace strapgrav {

namespace {

/// "campaign.flights[i]", the field of flight i.
std::string flight_field(std::size_t i) {
  return std::string("campaign.flights[").append(std::to_string(i)).append("]");
}

/// Refuses two flights in the air (or on the apron, static periods
/// included) at the same time: one instrument flies one flight at a time.
void check_schedule(const CampaignScenario& c, const std::vector<std::unique_ptr<Simulation>>& flights) {
  std::vector<std::size_t> order(flights.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  auto start = [&](std::size_t i) { return flights[i]->scenario().start_gps_s; };
  auto end = [&](std::size_t i) { return start(i) + flights[i]->path().duration_s; };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return start(a) < start(b); });
  for (std::size_t k = 1; k < order.size(); ++k) {
    const std::size_t prev = order[k - 1], next = order[k];
    if (start(next) < end(prev)) {
      char when[160];
      std::snprintf(when, sizeof when, "starts %.0f s before '%s' (%.2f h from GPS %.0f) ends",
                    end(prev) - start(next), c.flights[prev].name.c_str(), flights[prev]->path().duration_s / 3600.0,
                    start(prev));
      throw InputError(flight_field(next) + ".start_offset_s",
                       "flight '" + c.flights[next].name + "' " + when + ": one instrument flies one flight at a time");
    }
  }
}

/// The sensor temperature range of a flight (minute steps and both ends).
std::pair<double, double> temperature_range_c(const Simulation& sim) {
  const TemperatureProfileSpec& t = sim.scenario().temperature;
  const double d = sim.path().duration_s;
  double lo = sensor_temperature_c(t, d), hi = lo;
  for (double s = 0.0; s < d; s += 60.0) {
    const double v = sensor_temperature_c(t, s);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return {lo, hi};
}

nlohmann::json flown_json(const CampaignFlight& f, const Simulation& sim) {
  const Scenario& s = sim.scenario();
  nlohmann::json lines = nlohmann::json::array();
  for (const FlownLine& l : sim.path().lines) lines.push_back(l.id);
  const UtcDate d = gps_to_utc_date(s.start_gps_s);
  char date[16];
  std::snprintf(date, sizeof date, "%04d-%02d-%02d", d.year, d.month, d.day);
  const auto [t_lo, t_hi] = temperature_range_c(sim);
  const Eigen::Vector3d ba = s.imu.accel.bias / kMicroG_mps2;
  const Eigen::Vector3d bg = s.imu.gyro.bias / kDegPerHour_radps;
  return {{"name", f.name},
          {"directory", f.name},
          {"day", f.day},
          {"date", date},
          {"start_gps_s", s.start_gps_s},
          {"end_gps_s", s.start_gps_s + sim.path().duration_s},
          {"duration_h", sim.path().duration_s / 3600.0},
          {"seed", s.seed},
          {"lines", lines},
          {"sensor_temp_c", {t_lo, t_hi}},
          {"accel_bias_ug", {ba.x(), ba.y(), ba.z()}},
          {"gyro_bias_deg_per_h", {bg.x(), bg.y(), bg.z()}}};
}

}  // namespace

CampaignSimulation::CampaignSimulation(CampaignScenario c) : c_(std::move(c)) {
  for (std::size_t i = 0; i < c_.flights.size(); ++i) {
    try {
      flights_.push_back(std::make_unique<Simulation>(flight_scenario(c_, i)));
    } catch (const InputError& e) {
      throw InputError(flight_field(i) + " ('" + c_.flights[i].name + "'): " + e.what());
    }
  }
  check_schedule(c_, flights_);
}

long CampaignSimulation::imu_count() const {
  long n = 0;
  for (const auto& f : flights_) n += f->imu_count();
  return n;
}

nlohmann::json CampaignSimulation::campaign_json() const {
  nlohmann::json j = to_json(c_);
  nlohmann::json flown = nlohmann::json::array();
  for (std::size_t i = 0; i < flights_.size(); ++i) flown.push_back(flown_json(c_.flights[i], *flights_[i]));
  j["flown"] = flown;
  return j;
}

void CampaignSimulation::write(const std::string& dir, const std::function<void(double)>& progress) const {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create directory: " + ec.message());
  const double total = static_cast<double>(std::max(1L, imu_count()));
  long done = 0;
  for (std::size_t i = 0; i < flights_.size(); ++i) {
    const double before = static_cast<double>(done), share = static_cast<double>(flights_[i]->imu_count());
    std::function<void(double)> p;
    if (progress) p = [&](double f) { progress((before + f * share) / total); };
    simulate_to_directory(*flights_[i], (std::filesystem::path(dir) / c_.flights[i].name).string(), p);
    done += flights_[i]->imu_count();
  }
  write_file_atomically((std::filesystem::path(dir) / "campaign.json").string(), campaign_json().dump(2) + "\n");
}

}  // namespace strapgrav
