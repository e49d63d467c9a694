#include "engine/formats/dem_file.hpp"
#include "engine/simulation/simulator.hpp"
#include "engine/simulation/survey_pattern.hpp"
#include "engine/core/units.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "engine/earth/earth.hpp"
#include "engine/formats/series_io.hpp"
#include "engine/sensors/imu_error_generator.hpp"
#include "engine/sensors/temperature_profile.hpp"

namespace strapgrav {

namespace {

double wrap_deg180(double a_rad) {
  double a = std::remainder(a_rad, 2.0 * M_PI);
  if (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}
}  // namespace

Scenario make_ideal(Scenario s) {
  s.ideal = true;
  s.imu = imu_profile("ideal");
  s.lab_errors = LabErrorExtension{};
  s.gnss.ideal = true;
  return s;
}

Simulation::Simulation(const Scenario& s) : s_(s.ideal ? make_ideal(s) : s) {
  field_ = std::make_unique<PointMassField>(s_.gravity);
  const GravityFieldSpec& g = s_.gravity;
  if (g.enabled && g.terrain.enabled) {
    RtmSettings rtm;
    rtm.radius_km = g.terrain.radius_km;
    rtm.fine_arcsec = g.terrain.spacing_arcsec;
    rtm.reference_arcmin = g.terrain.reference_arcmin;
    rtm.density_kg_m3 = g.terrain.density_kg_m3;
    terrain_ = std::make_unique<TerrainField>(
        synthetic_terrain_dem(g.terrain, g.origin_lat_deg, g.origin_lon_deg, g.extent_km), rtm);
  }
  sum_ = std::make_unique<SumField>(*field_, terrain_.get());
  path_ = generate_flight_path(s_);
  traj_ = std::make_unique<Trajectory>(path_, s_.start_gps_s, sum_.get());
}

long Simulation::imu_count() const {
  return static_cast<long>(std::floor(path_.duration_s * s_.imu_rate_hz + 1e-9));
}

void Simulation::run(SimulationSink& sink, const std::function<void(double)>& progress) const {
  const double rate = s_.imu_rate_hz;
  const long n = imu_count();
  const long truth_every = std::lround(rate / s_.truth_rate_hz);
  const double gnss_dt = 1.0 / s_.gnss.rate_hz;
  ImuErrorGenerator imu_err(s_.imu, 1.0 / rate, static_cast<std::uint64_t>(s_.seed) * 1000003ULL + 1);
  const bool lab_ext = !s_.lab_errors.empty();
  GnssErrorGenerator gnss_err(s_.gnss, static_cast<std::uint64_t>(s_.seed) * 1000033ULL + 2);
  const Eigen::Vector3d lever(s_.aircraft.lever_arm_m[0], s_.aircraft.lever_arm_m[1],
                              s_.aircraft.lever_arm_m[2]);
  long next_gnss = 0;
  const long progress_every = std::max(1L, n / 200);

  auto emit_gnss_until = [&](double t_rel) {
    while (static_cast<double>(next_gnss) * gnss_dt <= t_rel + 1e-12) {
      const double tg = static_cast<double>(next_gnss) * gnss_dt;
      ++next_gnss;
      if (gnss_err.in_outage(tg)) continue;
      const TruthPoint p = traj_->at_rel(tg);
      const Eigen::Matrix3d c_nb = p.nav.q_nb.toRotationMatrix();
      const Eigen::Vector3d l_n = c_nb * lever;
      const auto r = earth::radii(p.nav.lat_rad);
      GnssFix f;
      f.time_s = s_.start_gps_s + tg;
      f.lat_rad = p.nav.lat_rad + l_n.x() / (r.meridian_m + p.nav.h_m);
      f.lon_rad = p.nav.lon_rad + l_n.y() / ((r.prime_vertical_m + p.nav.h_m) * std::cos(p.nav.lat_rad));
      f.h_m = p.nav.h_m - l_n.z();
      f.vel_ned_mps = p.nav.vel_ned_mps + c_nb * p.omega_nb_b_radps.cross(lever);
      sink.gnss(gnss_err.apply(f));
    }
  };

  {
    TruthPoint p0 = traj_->at_rel(0.0);
    p0.euler_rad.z() = wrap_deg180(p0.euler_rad.z());
    sink.truth(p0);
  }
  emit_gnss_until(0.0);
  for (long k = 1; k <= n; ++k) {
    const double t0 = static_cast<double>(k - 1) / rate;
    const double t1 = static_cast<double>(k) / rate;
    ImuSample truth = traj_->increments_rel(t0, t1);
    const double temp = sensor_temperature_c(s_.temperature, t1);
    truth.temp_c = temp;
    if (s_.ideal) {
      sink.imu(truth);
    } else {
      ImuSample meas = imu_err.apply(truth, temp);
      // The lab extension of the accelerometer model, at the true specific
      // force, as the lab simulator adds it (lab_simulation.cpp).
      if (lab_ext && !s_.imu.ideal) meas.dv_mps += s_.lab_errors.accel_error_mps2(truth.dv_mps * rate) / rate;
      sink.imu(meas);
    }
    if (k % truth_every == 0) {
      TruthPoint p = traj_->at_rel(t1);
      p.euler_rad.z() = wrap_deg180(p.euler_rad.z());
      sink.truth(p);
    }
    emit_gnss_until(t1);
    if (progress && k % progress_every == 0) progress(static_cast<double>(k) / static_cast<double>(n));
  }
  if (progress) progress(1.0);
}

std::vector<ReferencePoint> Simulation::references() const {
  std::vector<ReferencePoint> out;
  for (const StaticPeriod& sp : {path_.static_pre, path_.static_post}) {
    if (sp.t_end_s <= sp.t_start_s) continue;
    const TruthPoint p = traj_->at_rel(0.5 * (sp.t_start_s + sp.t_end_s));
    const Eigen::Vector3d dg = sum_->disturbance_ned(p.nav.lat_rad, p.nav.lon_rad, p.nav.h_m);  // the whole truth, terrain included
    out.push_back({p.nav.lat_rad / kDeg_rad, p.nav.lon_rad / kDeg_rad, p.nav.h_m, dg / kMgal_mps2,
                   s_.start_gps_s + sp.t_start_s, s_.start_gps_s + sp.t_end_s});
  }
  return out;
}

nlohmann::json Simulation::truth_summary() const {
  nlohmann::json lines = nlohmann::json::array();
  for (const FlownLine& l : path_.lines)
    lines.push_back({{"id", l.id}, {"plan_name", l.plan_name}, {"t_start_s", s_.start_gps_s + l.t_start_s},
                     {"t_end_s", s_.start_gps_s + l.t_end_s}, {"altitude_m", l.altitude_m}});
  nlohmann::json refs = nlohmann::json::array();
  nlohmann::json statics = nlohmann::json::array();
  for (const ReferencePoint& r : references()) {
    refs.push_back({{"lat_deg", r.lat_deg}, {"lon_deg", r.lon_deg}, {"h_m", r.h_m},
                    {"dg_mgal", r.dg_mgal.z()}});
    statics.push_back({{"t_start_s", r.t_start_s}, {"t_end_s", r.t_end_s},
                       {"dgn_mgal", r.dg_mgal.x()}, {"dge_mgal", r.dg_mgal.y()},
                       {"dgd_mgal", r.dg_mgal.z()}});
  }
  return {{"lines", lines},
          {"static_periods", statics},
          {"reference", refs},
          {"start_gps_s", s_.start_gps_s},
          {"end_gps_s", s_.start_gps_s + path_.duration_s},
          {"imu_samples", imu_count()}};
}

namespace {
class FileSink final : public SimulationSink {
 public:
  FileSink(const std::string& dir, bool with_temp)
      : imu_(dir + "/imu.csv", with_temp), gnss_(dir + "/gnss.csv"), truth_(dir + "/truth.csv") {}
  void imu(const ImuSample& s) override { imu_.write(s); }
  void gnss(const GnssFix& f) override { gnss_.write(f); }
  void truth(const TruthPoint& p) override { truth_.write(p.nav, p.euler_rad, p.dg_ned_mps2); }
  void close() {
    imu_.close();
    gnss_.close();
    truth_.close();
  }

 private:
  ImuCsvWriter imu_;
  GnssCsvWriter gnss_;
  TruthCsvWriter truth_;
};
}  // namespace

namespace {
class MemorySink final : public SimulationSink {
 public:
  explicit MemorySink(SimulatedRecordings& r) : r_(r) {}
  void imu(const ImuSample& s) override { r_.imu.push_back(s); }
  void gnss(const GnssFix& f) override { r_.gnss.push_back(f); }
  void truth(const TruthPoint& p) override {
    r_.truth.push_back({p.nav, p.euler_rad, p.dg_ned_mps2 / kMgal_mps2});
  }

 private:
  SimulatedRecordings& r_;
};
}  // namespace

SimulatedRecordings simulate_to_memory(const Simulation& sim) {
  SimulatedRecordings r;
  r.imu.reserve(static_cast<std::size_t>(sim.imu_count()));
  MemorySink sink(r);
  sim.run(sink);
  return r;
}

nlohmann::json processing_config_for(const Simulation& sim) {
  nlohmann::json refs = nlohmann::json::array();
  for (const ReferencePoint& r : sim.references())
    refs.push_back({{"lat_deg", r.lat_deg}, {"lon_deg", r.lon_deg}, {"h_m", r.h_m}, {"dg_mgal", r.dg_mgal.z()},
                    {"dgn_mgal", r.dg_mgal.x()}, {"dge_mgal", r.dg_mgal.y()}});
  const Scenario& s = sim.scenario();
  const std::string profile = s.ideal ? std::string("ideal") : s.imu.profile;
  return {{"lever_arm_m", s.aircraft.lever_arm_m},
          {"imu", {{"profile", profile}}},
          {"filter", {{"length_s", 120}}},
          {"reference", refs}};
}

void simulate_to_directory(const Simulation& sim, const std::string& dir,
                           const std::function<void(double)>& progress) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create directory: " + ec.message());
  FileSink sink(dir, true);
  sim.run(sink, progress);
  sink.close();
  nlohmann::json j = to_json(sim.scenario());
  j["truth"] = sim.truth_summary();
  std::ofstream out(dir + "/scenario.json");
  out << j.dump(2) << "\n";
  if (!out) throw InputError(dir + "/scenario.json: write failed");
  // The crew's line plan of the pattern (issue 14), for `process` with lines.plan.
  write_pattern_plan(sim.scenario(), dir + "/lines_plan.csv");
  // The synthetic terrain's DEM (issue 17), for `process` with rtm.dem = "terrain_dem.asc".
  if (sim.terrain() != nullptr) write_esri_ascii_grid(sim.terrain()->model().fine(), dir + "/terrain_dem.asc");
  std::ofstream cfg(dir + "/config.json");
  cfg << processing_config_for(sim).dump(2) << "\n";
  if (!cfg) throw InputError(dir + "/config.json: write failed");
}

}  // namespace strapgrav
