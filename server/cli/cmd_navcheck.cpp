// `strapgrav navcheck`: free-inertial check of a simulated flight directory:
// mechanize imu.csv from the true state with the simulator's true gravity and
// compare with truth.csv. Meaningful on error-free (--ideal) simulations.
#include <cmath>
#include <iomanip>
#include <iostream>

#include "engine/simulation/gravity_field.hpp"
#include "engine/formats/json_reader.hpp"
#include "engine/analysis/nav_check.hpp"
#include "engine/formats/series_io.hpp"
#include "server/cli/commands.hpp"

namespace strapgrav::cli {

void add_navcheck(CLI::App& app, Registry& reg) {
  struct Opts {
    std::string dir;
    double start_s = -1, duration_s = 600;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = app.add_subcommand(
      "navcheck", "Mechanize a simulated flight's imu.csv from the true state and compare with truth.csv");
  c->add_option("--dir", o->dir, "directory written by `strapgrav simulate`")->required();
  c->add_option("--start-s", o->start_s,
                "seconds after the first truth epoch to start (default: when 100 m above the runway)");
  add_former_name(c, "--start", o->start_s);
  c->add_option("--duration-s", o->duration_s, "seconds to mechanize (default 600)");
  add_former_name(c, "--duration", o->duration_s);
  reg.push_back({c, [o]() {
    const nlohmann::json sj = read_json_file(o->dir + "/scenario.json");
    JsonObject gf(sj.at("gravity_field"), "scenario.json:gravity_field");
    const PointMassField field(gravity_field_spec_from_json(gf));
    const DisturbedGravityModel gravity(field);
    const std::vector<TruthRecord> truth = read_truth_csv(o->dir + "/truth.csv");
    if (truth.empty()) throw InputError(o->dir + "/truth.csv: no records");
    std::size_t i0 = 0;
    if (o->start_s >= 0) {
      while (i0 < truth.size() && truth[i0].nav.time_s < truth[0].nav.time_s + o->start_s) ++i0;
    } else {
      const double ground = truth[0].nav.h_m;
      while (i0 < truth.size() && truth[i0].nav.h_m < ground + 100.0) ++i0;
    }
    if (i0 >= truth.size()) throw InputError("navcheck: start is after the end of truth.csv");
    const double t0 = truth[i0].nav.time_s, t1 = t0 + o->duration_s;
    std::vector<NavState> tr;
    for (std::size_t i = i0; i < truth.size() && truth[i].nav.time_s <= t1 + 1e-6; ++i)
      tr.push_back(truth[i].nav);
    std::vector<ImuSample> imu;
    ImuCsvReader r(o->dir + "/imu.csv");
    ImuSample s;
    while (r.next(s)) {
      if (s.time_s <= t0 + 1e-6) continue;
      if (s.time_s > t1 + 1e-6) break;
      imu.push_back(s);
    }
    const NavCheckResult res = check_navigation(truth[i0].nav, imu, tr, gravity);
    const auto& e = res.final;
    const double arcsec = 180.0 / M_PI * 3600.0;
    std::cout << std::setprecision(3) << std::scientific;
    std::cout << "navigation check: " << res.epochs << " IMU epochs over " << std::fixed
              << res.duration_s << " s from t = " << std::setprecision(3) << t0 << "\n"
              << std::scientific << std::setprecision(3)
              << "  position error N/E/D [m]:      " << e.pos_ned_m.transpose() << "\n"
              << "  velocity error N/E/D [m/s]:    " << e.vel_ned_mps.transpose() << "\n"
              << "  attitude error N/E/D [arcsec]: " << (e.att_rad * arcsec).transpose() << "\n";
    const bool ok = e.pos_ned_m.cwiseAbs().maxCoeff() < 0.05 &&
                    e.vel_ned_mps.cwiseAbs().maxCoeff() < 1e-4 &&
                    (e.att_rad * arcsec).cwiseAbs().maxCoeff() < 0.1;
    std::cout << "  limits (0.05 m, 1e-4 m/s, 0.1 arcsec): " << (ok ? "met" : "NOT met") << "\n";
    return ok ? 0 : 3;
  }});
}

}  // namespace strapgrav::cli
