// `strapgrav demo`: the service end to end on this machine. Starts `serve`
// (HTTP API, worker pool, embedded PostgreSQL in the data directory),
// simulates a small campaign of survey flights, creates the campaign and
// flights and uploads the files through the HTTP API as a field crew would,
// queues a processing job per flight, polls them to completion, and prints
// the campaign's closure table, the crossovers of its lines before and after
// their adjustment, and the accuracy of each product against the simulated
// truth, then where to look at the results.
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "api/engine_validators.hpp"
#include "api/service.hpp"
#include "db/job_state.hpp"
#include "db/pool.hpp"
#include "engine/calibration/calibration.hpp"
#include "engine/calibration/calibration_thermal.hpp"
#include "engine/formats/gravity_csv.hpp"
#include "engine/calibration/thermal_fit.hpp"
#include "engine/simulation/lab_scenario.hpp"
#include "engine/simulation/lab_simulation.hpp"
#include "engine/analysis/product_evaluation.hpp"
#include "engine/simulation/simulator.hpp"
#include "engine/calibration/static_detection.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/demo_client.hpp"
#include "server/cli/demo_crossovers.hpp"
#include "server/service/http_server.hpp"
#include "server/service/service_database.hpp"
#include "server/service/service_log.hpp"
#include "server/service/process_runner.hpp"
#include "server/service/worker_pool.hpp"

namespace strapgrav::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
using demo::DemoClient;
using demo::expect;
using demo::fmt;
using demo::make_cross_line;
using demo::print_crossovers;
using demo::Reply;

/// The demonstration flight: a short version of tests/data/short_survey.json
/// (two 20-km lines and a tie at 2500 m, 5-minute parked periods), with the
/// navigation-grade IMU whose Z accelerometer drifts 4 µg/°C as the sensor
/// warms up (what the thermal calibration removes).
const char* kDemoScenario = R"json({
  "name": "demo survey",
  "seed": 21,
  "imu_rate_hz": 300,
  "imu": {"profile": "navigation-grade",
          "accel": {"bias_vs_temp": {"z": {"ref_c": 20, "coeffs_ug": [4.0]}}}},
  "airport": {"static_pre_s": 300, "static_post_s": 300, "taxi_m": 300},
  "pattern": {"start_lat_deg": 50.03, "start_lon_deg": 10.03, "lines": 2, "length_km": 20,
              "spacing_km": 5, "ties": 1, "altitude_m": 2500, "tie_altitude_m": 2500},
  "turbulence": {"vertical_accel_rms_mps2": 0.4, "roll_rms_deg": 1.5, "pitch_rms_deg": 0.5},
  "gravity_field": {"origin_lat_deg": 50.1, "origin_lon_deg": 10.1, "extent_km": 80}
})json";

/// --quick (the bounded form the tests run): one 20-km line, 100 Hz, 3-minute parked periods.
const char* kQuickScenario = R"json({
  "name": "demo survey (quick)",
  "seed": 21,
  "imu_rate_hz": 100,
  "imu": {"profile": "navigation-grade",
          "accel": {"bias_vs_temp": {"z": {"ref_c": 20, "coeffs_ug": [4.0]}}}},
  "airport": {"static_pre_s": 180, "static_post_s": 180, "taxi_m": 200},
  "pattern": {"start_lat_deg": 50.03, "start_lon_deg": 10.03, "lines": 1, "length_km": 20,
              "ties": 0, "fly_ties": false, "run_in_km": 2, "altitude_m": 1500, "tie_altitude_m": 1500},
  "turbulence": {"vertical_accel_rms_mps2": 0.3, "roll_rms_deg": 1.0, "pitch_rms_deg": 0.4},
  "gravity_field": {"origin_lat_deg": 50.1, "origin_lon_deg": 10.1, "extent_km": 60}
})json";

// ------------------------------------------------------------------ helpers

/// YYYY-MM-DD (UTC) of a GPS time (continuous seconds since 1980-01-06; 18 leap seconds).
std::string gps_date(double gps_s) {
  using namespace std::chrono;
  const auto day = sys_days{year{1980} / January / 6} + days{static_cast<long>(std::floor((gps_s - 18.0) / 86400.0))};
  const year_month_day ymd{day};
  std::ostringstream s;
  s << static_cast<int>(ymd.year()) << '-' << std::setw(2) << std::setfill('0') << static_cast<unsigned>(ymd.month())
    << '-' << std::setw(2) << std::setfill('0') << static_cast<unsigned>(ymd.day());
  return s.str();
}

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }


/// One flight of the demo campaign.
struct DemoFlight {
  int number = 0;            ///< 1, 2, …
  std::string name;          ///< "day 1"
  std::string date;          ///< YYYY-MM-DD
  fs::path dir;              ///< simulated files
  json reference;            ///< parking-position gravity (the flight's "reference")
  double speed_mps = 0;      ///< survey speed (half wavelength)
  double duration_h = 0;     ///< flight duration
  std::int64_t flight_id = 0;  ///< id given by POST /v1/campaigns/{cid}/flights
  std::int64_t job_id = 0;     ///< its processing job (no calibration)
  json status;                 ///< last GET /v1/jobs/{id}
  std::int64_t thermal_job_id = 0;  ///< its job with the thermal calibration
  json thermal_status;              ///< last GET of that job
};

/// Simulates flight `n` of the campaign (its own seed, day and sensor warm-up).
DemoFlight simulate_flight(const Scenario& base, int n, const fs::path& root) {
  Scenario s = base;
  make_cross_line(s, n);
  s.seed = base.seed + static_cast<unsigned>(n) * 101u;
  s.name = base.name + ", day " + std::to_string(n);
  s.start_gps_s = base.start_gps_s + 86400.0 * (n - 1) + 3600.0 * (n - 1);
  s.temperature.ambient_c = base.temperature.ambient_c + 6.0 * (n - 1);  // warmer each day
  const Simulation sim(s);
  DemoFlight f;
  f.number = n;
  f.name = "day " + std::to_string(n);
  f.date = gps_date(s.start_gps_s);
  f.dir = root / ("flight-" + std::to_string(n));
  f.speed_mps = s.aircraft.speed_mps;
  f.duration_h = sim.path().duration_s / 3600.0;
  simulate_to_directory(sim, f.dir.string());
  f.reference = json::array();
  for (const ReferencePoint& r : sim.references())
    f.reference.push_back({{"lat_deg", r.lat_deg}, {"lon_deg", r.lon_deg}, {"h_m", r.h_m}, {"dg_mgal", r.dg_mgal.z()}});
  return f;
}

/**
 * @brief The calibration the survey crew brings from the laboratory for the
 *        simulated sensor: a simulated session of the same IMU (the 26
 *        face/edge/corner poses, 1 min each, at four oven temperatures
 *        15–36 °C with 3 h of settling, 10 Hz) and the thermal BSC of
 *        `strapgrav calibrate --method thermal --model bsc` (degree 2): it
 *        removes the Z thermal bias and the triad's non-orthogonality, which
 *        turns the in-flight pitch into a vertical error (issue 3 note).
 */
CalibrationDocument lab_thermal_calibration(const Scenario& s, const std::string& serial) {
  LabScenario lab;
  lab.name = "demo lab session: 26 poses at 15-36 degC";
  lab.serial = serial;
  lab.seed = s.seed + 1000u;
  lab.rate_hz = 10.0;
  lab.imu = s.imu;
  lab.lab_errors = s.lab_errors;
  lab.oven.temperatures_c = {15.0, 22.0, 29.0, 36.0};
  lab.poses.sets = {"26"};
  lab.poses.hold_s = 60.0;
  const LabSimulation sim(lab);
  const StaticIntervalDetector det = run_static_detector(sim);
  ThermalOptions o;
  o.bsc.gravity_mps2 = lab.gravity_mps2();
  o.bsc.latitude_rad = lab.site.lat_deg * M_PI / 180.0;
  const ThermalCalibration t = fit_thermal_bsc(det.intervals(), o);  // gyro_applied: --gyro auto
  CalibrationDocument d;
  d.method = CalibrationMethod::Thermal;
  d.imu_serial = serial;
  d.temp_min_c = t.temp_min_c;
  d.temp_max_c = t.temp_max_c;
  d.source = {{"demo", lab.name}, {"lab_hours", sim.duration_s() / 3600.0}};
  d.thermal = t;
  return d;
}

/// The closure table (layout of METHODS.md's campaign table) with summary rows.
void print_closures(const json& table) {
  std::cout << "\n== closure table (GET /v1/campaigns/" << table["campaign_id"] << "/closures)\n"
            << std::left << std::setw(8) << "flight" << std::setw(11) << "date" << std::right << std::setw(4) << "DOY"
            << std::setw(9) << "Tmin C" << std::setw(9) << "Tmax C" << std::setw(14) << "closure mGal" << std::setw(14)
            << "thermal mGal" << std::setw(12) << "duration h" << std::setw(14) << "drift mGal/h" << std::setw(16)
            << "thermal mGal/h" << "\n";
  std::vector<double> closures, drifts, closures_t, drifts_t;
  for (const json& r : table["closures"]) {
    std::cout << std::left << std::setw(8) << r["flight"].get<std::string>() << std::setw(11)
              << r["date"].get<std::string>() << std::right << std::setw(4) << r["day_of_year"].get<int>() << fmt(r["sensor_temp_min_c"], 1, 9) << fmt(r["sensor_temp_max_c"], 1, 9)
              << fmt(r["closure_mgal"], 2, 14) << fmt(r["closure_thermal_mgal"], 2, 14) << fmt(r["duration_h"], 2, 12)
              << fmt(r["drift_mgal_per_h"], 3, 14) << fmt(r["drift_thermal_mgal_per_h"], 3, 16) << "\n";
    for (auto [key, into] : {std::pair{"closure_mgal", &closures}, std::pair{"drift_mgal_per_h", &drifts},
                             std::pair{"closure_thermal_mgal", &closures_t},
                             std::pair{"drift_thermal_mgal_per_h", &drifts_t}})
      if (r[key].is_number()) into->push_back(r[key].get<double>());
  }
  // mean, min, max, sigma (n − 1), RMS; null when there is nothing to summarise.
  auto stat = [](const std::vector<double>& v, int k) -> json {
    if (v.empty()) return nullptr;
    double mean = 0, rms = 0, lo = v[0], hi = v[0];
    for (double x : v) {
      mean += x;
      rms += x * x;
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    const double n = static_cast<double>(v.size());
    mean /= n;
    double var = 0;
    for (double x : v) var += (x - mean) * (x - mean);
    const double values[] = {mean, lo, hi, v.size() > 1 ? std::sqrt(var / (n - 1)) : 0.0, std::sqrt(rms / n)};
    return values[k];
  };
  const char* names[] = {"mean", "min", "max", "sigma", "RMS"};
  for (int k = 0; k < 5; ++k)
    std::cout << std::left << std::setw(8) << names[k] << std::right << std::setw(11 + 4 + 9 + 9) << ""
              << fmt(stat(closures, k), 2, 14) << fmt(stat(closures_t, k), 2, 14) << std::setw(12) << ""
              << fmt(stat(drifts, k), 3, 14) << fmt(stat(drifts_t, k), 3, 16) << "\n";
  std::cout << "(thermal: the jobs queued with calibration_id, a thermal BSC of the sensor from a simulated 26-pose lab session)\n";
}

/// The command line of `demo`.
struct DemoOptions {
  std::string data = "/tmp/strapgrav-demo";
  std::string listen = "127.0.0.1:0";
  std::string scenario;
  int flights = 3;
  int workers = 2;
  bool quick = false;
  bool serve = false;
};

/// The HTTP options of `--listen HOST:PORT`.
server::HttpOptions listen_options(const std::string& listen) {
  server::HttpOptions h;
  const auto colon = listen.rfind(':');
  if (colon == std::string::npos) throw InputError("--listen: expected HOST:PORT, got '" + listen + "'");
  h.address = listen.substr(0, colon);
  const std::string p = listen.substr(colon + 1);
  int v = -1;
  if (!p.empty() && p.size() <= 5 && p.find_first_not_of("0123456789") == std::string::npos) v = std::stoi(p);
  if (v < 0 || v > 65535) throw InputError("--listen: bad port '" + p + "'");
  h.port = static_cast<unsigned short>(v);
  return h;
}

/**
 * @brief The service as `serve` runs it: embedded PostgreSQL in the data
 *        directory, HTTP API and worker pool, with a crew and a viewer token
 *        of the organization "demo".
 */
struct DemoService {
  /// Starts the service; @param data data directory; @param h listener; @param nworkers worker threads
  DemoService(const fs::path& data, const server::HttpOptions& h, int nworkers)
      : database("", data),
        pool(database.conninfo(), static_cast<std::size_t>(4 + 2 * nworkers + 4)),
        service(pool, {}, api::engine_validators()),
        http_server(service, h),
        workers(pool, worker_options(nworkers), server::make_process_runner()) {
    http_server.start();
    workers.start();
    auto conn = pool.acquire();
    crew = api::create_token(*conn, api::Role::Crew, "demo", "strapgrav demo (crew)");
    viewer = api::create_token(*conn, api::Role::Viewer, "demo", "strapgrav demo (viewer)");
  }
  /// Stops the HTTP server, then the workers.
  void stop() {
    http_server.stop();
    workers.stop();
  }

  server::ServiceDatabase database;  ///< the embedded cluster
  db::Pool pool;                     ///< its connections
  api::Service service;              ///< the API
  server::HttpServer http_server;    ///< the listener
  server::WorkerPool workers;        ///< the workers
  std::string crew;                  ///< crew token (uploads, jobs)
  std::string viewer;                ///< viewer token (reading)

 private:
  static server::WorkerOptions worker_options(int nworkers) {
    server::WorkerOptions w;
    w.workers = nworkers;
    w.heartbeat_s = 1;  // progress reaches the pollers every second
    w.lease_s = 30;
    w.poll_s = 0.5;
    return w;
  }
};

/**
 * @brief Simulates the flights one after another on a thread of its own;
 *        each is handed over (flights()[n - 1]) as soon as it exists, so
 *        that uploading and processing overlap with simulating. Destroyed
 *        early (the demo failed), it simulates no more flights.
 */
class FlightSimulation {
 public:
  /// @param base scenario of the flights; @param nflights how many; @param root their directory
  FlightSimulation(const Scenario& base, int nflights, const fs::path& root)
      : base_(base), root_(root), promises_(static_cast<std::size_t>(nflights)) {
    for (auto& p : promises_) simulated_.push_back(p.get_future());
    thread_ = std::thread([this, nflights] {
      for (int n = 1; n <= nflights; ++n) {
        auto& p = promises_[static_cast<std::size_t>(n - 1)];
        try {
          if (give_up_) throw std::runtime_error("demo stopped");
          p.set_value(simulate_flight(base_, n, root_));
        } catch (...) {
          p.set_exception(std::current_exception());
        }
      }
    });
  }
  ~FlightSimulation() {
    give_up_ = true;
    if (thread_.joinable()) thread_.join();
  }
  FlightSimulation(const FlightSimulation&) = delete;
  FlightSimulation& operator=(const FlightSimulation&) = delete;

  /// The flights, in order, each ready once simulated.
  std::vector<std::future<DemoFlight>>& flights() { return simulated_; }

 private:
  const Scenario base_;
  const fs::path root_;
  std::vector<std::promise<DemoFlight>> promises_;
  std::vector<std::future<DemoFlight>> simulated_;
  std::atomic<bool> give_up_{false};  // set when the demo fails: simulate no more flights
  std::thread thread_;
};

/// The campaign as the crew created it through the API.
struct DemoCampaign {
  std::int64_t id = 0;             ///< campaign id
  std::vector<DemoFlight> flights;  ///< its flights, uploaded, with their jobs queued
};

/// Step 3: the campaign and the lab calibration, then each flight as soon as
/// it is simulated: created, its files uploaded, its two jobs queued.
DemoCampaign create_campaign(DemoClient& api, const Scenario& base, std::vector<std::future<DemoFlight>>& simulated) {
  const json campaign = {{"name", "strapgrav demo campaign"},
                         {"imu", {{"model", "simulated navigation-grade IMU"}, {"serial", "SIM-" + std::to_string(base.seed)}}},
                         {"lever_arm_m", base.aircraft.lever_arm_m}};
  DemoCampaign out;
  const std::int64_t cid = expect(api.post("/v1/campaigns", campaign), 201, "create campaign").parsed()["id"];
  out.id = cid;
  const std::string serial = "SIM-" + std::to_string(base.seed);
  const json calibration = {{"method", "thermal"},
                            {"imu_serial", serial},
                            {"document", to_json(lab_thermal_calibration(base, serial))}};
  const std::int64_t kid = expect(api.post("/v1/calibrations", calibration), 201, "store calibration").parsed()["id"];
  json config = {{"imu", {{"profile", base.ideal ? "ideal" : base.imu.profile}}}, {"filter", {{"length_s", 120}}}};
  std::vector<DemoFlight>& flights = out.flights;
  double upload_bytes = 0, upload_s = 0;
  for (auto& fut : simulated) {
    DemoFlight f = fut.get();
    json body = {{"name", f.name}, {"date", f.date}, {"reference", f.reference}};
    f.flight_id = expect(api.post("/v1/campaigns/" + std::to_string(cid) + "/flights", body), 201, "create flight")
                      .parsed()["id"];
    const std::string flight = "/v1/flights/" + std::to_string(f.flight_id);
    std::cout << "   " << f.name << " (" << f.date << ", " << std::fixed << std::setprecision(2) << f.duration_h
              << " h): flight " << f.flight_id << ", uploading";
    for (const char* kind : {"imu", "gnss"}) {
      const fs::path file = f.dir / (std::string(kind) + ".csv");
      const auto t0 = Clock::now();
      const Reply r = expect(api.put_file(flight + "/" + kind, file), 201, std::string("upload ") + kind);
      const double s = seconds_since(t0);
      const double mb = static_cast<double>(fs::file_size(file)) / 1e6;
      upload_bytes += mb;
      upload_s += s;
      std::cout << " " << kind << ".csv " << std::setprecision(1) << mb << " MB (sha256 "
                << r.parsed()["sha256"].get<std::string>().substr(0, 12) << "…)";
    }
    f.job_id = expect(api.post(flight + "/jobs", {{"config", config}}), 202, "queue job").parsed()["job_id"];
    f.thermal_job_id = expect(api.post(flight + "/jobs", {{"config", config}, {"calibration_id", kid}}), 202,
                              "queue calibrated job")
                           .parsed()["job_id"];
    std::cout << ", jobs " << f.job_id << " and " << f.thermal_job_id << " (calibration " << kid << ") queued\n"
              << std::flush;
    flights.push_back(std::move(f));
  }
  std::cout << "   uploaded " << std::setprecision(1) << upload_bytes << " MB at " << upload_bytes / upload_s
            << " MB/s (validated by the engine's readers)\n";
  return out;
}

/// Step 4: polls the jobs to completion, as a dashboard would; throws unless all succeeded.
void poll_jobs(DemoClient& api, std::vector<DemoFlight>& flights, int workers) {
  std::cout << "== processing (" << workers << " workers; GET /v1/jobs/{id}; per flight: without / with calibration)\n"
            << std::flush;
  const auto t_poll = Clock::now();
  auto last_print = Clock::now() - std::chrono::hours(1);
  auto finished = [](const json& st) {
    const std::optional<db::JobState> state = db::parse_job_state(st.is_object() ? st.value("state", "") : "");
    return state && db::is_final(*state);
  };
  auto brief = [](const json& st) {
    std::ostringstream b;
    b << st.value("state", "?");
    if (db::parse_job_state(st.value("state", "")) == db::JobState::Running)
      b << " " << st.value("stage", "") << " " << std::fixed << std::setprecision(0)
        << 100.0 * st.value("progress", 0.0) << "%";
    return b.str();
  };
  for (;;) {
    bool all_done = true;
    for (DemoFlight& f : flights)
      for (auto [id, st] : {std::pair{f.job_id, &f.status}, std::pair{f.thermal_job_id, &f.thermal_status}}) {
        if (finished(*st)) continue;
        *st = expect(api.get("/v1/jobs/" + std::to_string(id)), 200, "job status").parsed();
        all_done = all_done && finished(*st);
      }
    if (all_done || Clock::now() - last_print > std::chrono::seconds(5)) {
      last_print = Clock::now();
      std::cout << "   [" << std::setw(4) << std::fixed << std::setprecision(0) << seconds_since(t_poll) << " s]";
      for (const DemoFlight& f : flights)
        std::cout << "  " << f.name << ": " << brief(f.status) << " / " << brief(f.thermal_status);
      std::cout << "\n" << std::flush;
    }
    if (all_done) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  for (const DemoFlight& f : flights)
    for (auto [id, st] : {std::pair{f.job_id, &f.status}, std::pair{f.thermal_job_id, &f.thermal_status}})
      if (db::parse_job_state(st->value("state", "")) != db::JobState::Succeeded)
        throw std::runtime_error(f.name + ": job " + std::to_string(id) + " " + st->value("state", "") + ": " +
                                 (*st)["error"].dump());
}

/// Step 7: the accuracy of each product (downloaded through the API) against
/// the simulated truth; returns the worst RMS error with the thermal correction.
double print_accuracy(DemoClient& api, const std::vector<DemoFlight>& flights) {
  std::cout << "\n== accuracy of the products against the simulated truth (on the lines; truth filtered like the"
               " product, L = 120 s)\n"
            << "flight  thermal  epochs  RMS dgd mGal  mean dgd  max |dgd|  RMS sigma  RMS signal  half wavelength km\n";
  double worst = 0;
  for (const DemoFlight& f : flights)
    for (const bool corrected : {false, true}) {
      const std::int64_t job = corrected ? f.thermal_job_id : f.job_id;
      const fs::path product = f.dir / (corrected ? "gravity_thermal_from_service.csv" : "gravity_from_service.csv");
      {
        const Reply g = expect(api.get("/v1/flights/" + std::to_string(f.flight_id) + "/gravity?format=csv&job=" +
                                       std::to_string(job)),
                               200, "gravity product");
        std::ofstream(product, std::ios::binary) << g.body;
      }
      const auto truth = read_truth_csv((f.dir / "truth.csv").string());
      const ProductAccuracy a = evaluate_product(read_gravity_csv(product.string()), truth, 120.0, truth_static_periods(truth));
      if (a.samples == 0) throw std::runtime_error(f.name + ": no product epochs on the lines");
      if (corrected) worst = std::max(worst, a.rms_error_mgal.z());
      std::cout << std::left << std::setw(8) << f.name << std::setw(7) << (corrected ? "with" : "without") << std::right
                << std::setw(8) << a.samples << std::fixed << std::setprecision(3) << std::setw(14)
                << a.rms_error_mgal.z() << std::setw(10) << a.mean_error_mgal.z() << std::setw(11)
                << a.max_error_mgal.z() << std::setw(11) << a.rms_sigma_mgal.z() << std::setw(12) << a.rms_truth_mgal.z()
                << std::setw(20) << std::setprecision(1) << f.speed_mps * 120.0 / 2.0 / 1000.0 << "\n";
    }
  return worst;
}

/// The dashboard (GET /) signed in as `token` on campaign `cid`: the URL
/// fragment is never sent to the server (DESIGN.md "Dashboard").
std::string dashboard_url(const std::string& base_url, const std::string& token, std::int64_t cid) {
  return base_url + "/#token=" + token + "&campaign=" + std::to_string(cid);
}

/// Step 8: where to look (URLs and tokens).
void print_where_to_look(const fs::path& data, const std::string& base_url, const DemoService& svc,
                         const DemoCampaign& campaign) {
  const std::vector<DemoFlight>& flights = campaign.flights;
  const std::string& viewer = svc.viewer;
  const std::string& crew = svc.crew;
  const std::string k = std::to_string(campaign.id);
  std::cout << "\n== where to look\n"
            << "   data directory: " << data.string() << " (database in pg/, simulated flights in demo/flight-N/)\n"
            << "   viewer token:   " << viewer << "\n"
            << "   crew token:     " << crew << "\n"
            << "   dashboard:      " << dashboard_url(base_url, viewer, campaign.id) << "\n"
            << "   closures:       " << base_url << "/v1/campaigns/" << k << "/closures\n"
            << "   crossovers:     " << base_url << "/v1/campaigns/" << k << "/crossovers[?model=bias-drift]\n"
            << "   products:       " << base_url << "/v1/campaigns/" << k
            << "/products?format=csv|xyz|geojson[&adjusted=true]\n"
            << "   flights:        " << base_url << "/v1/campaigns/" << k << "/flights\n";
  for (const DemoFlight& f : flights)
    std::cout << "   " << std::left << std::setw(16) << (f.name + ":") << std::right << base_url << "/v1/flights/"
              << f.flight_id << "/gravity?format=csv   (jobs: " << base_url << "/v1/jobs/" << f.job_id << ", "
              << f.thermal_job_id << ")\n";
  std::cout << "   e.g. curl -H 'Authorization: Bearer " << viewer << "' " << base_url << "/v1/campaigns/" << k
            << "/closures\n";
}

}  // namespace

void add_demo(CLI::App& app, Registry& reg) {
  auto o = std::make_shared<DemoOptions>();
  CLI::App* c = app.add_subcommand(
      "demo", "The service end to end: embedded database, simulated campaign uploaded, processed and evaluated");
  c->add_option("--data", o->data, "data directory (embedded database in DIR/pg, simulated flights in DIR/demo)")
      ->capture_default_str();
  c->add_option("--listen", o->listen, "HOST:PORT of the HTTP API (port 0: any free port)")->capture_default_str();
  c->add_option("--flights", o->flights, "flights in the campaign")->check(CLI::Range(1, 6))->capture_default_str();
  c->add_option("--workers", o->workers, "worker threads processing jobs")->check(CLI::Range(1, 16))->capture_default_str();
  c->add_option("--scenario", o->scenario, "scenario JSON of the flights (default: two 20-km lines and a tie, ~55 min, 300 Hz)");
  c->add_flag("--quick", o->quick, "a bounded form (two short 100 Hz flights) for tests");
  c->add_flag("--serve", o->serve, "keep serving after the demo until Ctrl-C (SIGINT/SIGTERM)");
  reg.push_back({c, [o]() {
    const auto t_start = Clock::now();
    server::set_log_quiet(true);
    const fs::path data = fs::absolute(o->data);
    const fs::path root = data / "demo";
    const Scenario base = !o->scenario.empty() ? read_scenario_file(o->scenario)
                                               : scenario_from_json(json::parse(o->quick ? kQuickScenario : kDemoScenario));
    const int nflights = o->quick && o->flights == 3 ? 2 : o->flights;

    const server::HttpOptions h = listen_options(o->listen);
    fs::create_directories(root);
    // 1. The service: embedded PostgreSQL, HTTP API and worker pool (what `serve` runs).
    std::cout << "== starting the service (embedded PostgreSQL in " << (data / "pg").string() << ")\n" << std::flush;
    DemoService svc(data, h, o->workers);
    const unsigned short port = svc.http_server.port();
    const std::string base_url = "http://" + h.address + ":" + std::to_string(port);
    std::cout << "   listening on " << base_url << " with " << o->workers << " workers\n";

    // 2. Simulate the flights one after another in the background; each is
    //    uploaded and queued as soon as it exists, so processing overlaps.
    std::cout << "== simulating " << nflights << " flights (" << base.imu_rate_hz << " Hz IMU) into " << root.string()
              << "\n" << std::flush;
    FlightSimulation simulation(base, nflights, root);

    // 3. The campaign, through the HTTP API as a crew would create it.
    DemoClient api(port, svc.crew);
    DemoCampaign campaign = create_campaign(api, base, simulation.flights());

    // 4. Poll the jobs to completion, as a dashboard would.
    poll_jobs(api, campaign.flights, o->workers);

    // 5. The closure table.
    const json table =
        expect(api.get("/v1/campaigns/" + std::to_string(campaign.id) + "/closures"), 200, "closures").parsed();
    print_closures(table);

    // 6. The crossovers of the flights' lines, before and after the adjustment.
    std::map<std::string, std::string> names;  // the crossovers name a flight by its id
    for (const DemoFlight& f : campaign.flights) names[std::to_string(f.flight_id)] = f.name;
    print_crossovers(api, campaign.id, names);

    // 7. Accuracy of each product (downloaded through the API) against the simulated truth.
    const double worst = print_accuracy(api, campaign.flights);

    // 8. Where to look.
    print_where_to_look(data, base_url, svc, campaign);
    std::cout << "demo finished in " << std::setprecision(0) << seconds_since(t_start) << " s (worst RMS dgd error with the thermal correction "
              << std::setprecision(3) << worst << " mGal)\n";
    // Last, so that it is what a terminal shows: the dashboard of the campaign.
    const std::string dashboard = dashboard_url(base_url, svc.viewer, campaign.id);
    if (o->serve) {
      std::cout << "serving on " << base_url << " until Ctrl-C; the dashboard (viewer token):\n   " << dashboard << "\n"
                << std::flush;
      svc.http_server.wait_for_signal();
    } else {
      std::cout << "the service stops now; `strapgrav serve --data " << data.string() << " --listen " << h.address << ":"
                << port << "` serves the same URLs and tokens again, and the dashboard (viewer token):\n   " << dashboard
                << "\n";
    }
    svc.stop();
    return 0;
  }});
}

}  // namespace strapgrav::cli
