// GET /v1/campaigns/{cid}/crossovers and /products (issue 14, item 5) on two
// small simulated flights processed by the real worker pool (`strapgrav
// process`): flight A flies lines 1 and 2, flight B line 2 and the tie that
// crosses both lines; a third flight has no job. The route's crossovers and
// adjustment must be the command line's (`strapgrav crossovers` on the same
// products, the flight directory named by the flight id), diff = a − b, the
// adjusted products differ from the raw ones by each line's bias, every
// format parses, and the access rules and parameter checks hold.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "api/service.hpp"
#include "db/results.hpp"
#include "engine/formats/gravity_csv.hpp"
#include "engine/formats/json_reader.hpp"
#include "engine/simulation/scenario.hpp"
#include "engine/simulation/simulator.hpp"
#include "server/service/process_runner.hpp"
#include "server/service/worker_pool.hpp"
#include "tests/integration/child_process.hpp"
#include "tests/integration/http_client.hpp"
#include "tests/integration/in_process_service.hpp"
#include "tests/integration/pg_fixture.hpp"

using namespace strapgrav;
using namespace std::chrono_literals;
using nlohmann::json;
using strapgrav::testing::Client;
using strapgrav::testing::PgEnvironment;
using strapgrav::testing::Reply;
namespace fs = std::filesystem;
using strapgrav::testing::read_whole;
using strapgrav::testing::run_to_exit;

namespace {

/// The small grid: two 16-km lines 12 km apart and one tie across both
/// (each ≥ 200 s of straight flight with the run-ins: line detection keeps
/// 120 s after trimming and smoothing the ends), 100 Hz, 2-minute parked
/// periods; `part` picks what one flight flies.
json scenario(unsigned seed, double start_gps_s, const json& part) {
  json pattern = {{"start_lat_deg", 50.03}, {"start_lon_deg", 10.03}, {"lines", 2},       {"length_km", 16},
                  {"spacing_km", 12},       {"ties", 1},              {"altitude_m", 1500}, {"tie_altitude_m", 1500},
                  {"run_in_km", 2}};
  pattern.update(part);
  return {{"name", "crossover test"},
          {"seed", seed},
          {"start_gps_s", start_gps_s},
          {"imu_rate_hz", 100},
          {"airport", {{"static_pre_s", 120}, {"static_post_s", 120}, {"taxi_m", 200}}},
          {"pattern", pattern},
          {"gravity_field", {{"origin_lat_deg", 50.1}, {"origin_lon_deg", 10.1}, {"extent_km", 40}}}};
}


/// A simulated flight as the test uploads it.
struct TestFlight {
  fs::path dir;        ///< imu.csv, gnss.csv
  json reference;      ///< parking-position gravity
  std::int64_t id = 0; ///< flight id
  std::int64_t job = 0;
};

TestFlight simulate(const json& s, const fs::path& dir) {
  const Simulation sim(scenario_from_json(s));
  simulate_to_directory(sim, dir.string());
  TestFlight f;
  f.dir = dir;
  f.reference = json::array();
  for (const ReferencePoint& r : sim.references())
    f.reference.push_back({{"lat_deg", r.lat_deg}, {"lon_deg", r.lon_deg}, {"h_m", r.h_m}, {"dg_mgal", r.dg_mgal.z()}});
  return f;
}

/// The CSV body split into lines.
std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

class CampaignProducts : public ::testing::Test {
 protected:
  static inline strapgrav::testing::InProcessService* svc = nullptr;
  static inline server::WorkerPool* workers = nullptr;
  static inline std::string crew, viewer_b, admin;
  static inline std::int64_t cid = 0, empty_cid = 0, skipped_fid = 0;
  static inline std::vector<TestFlight> flights;
  static inline fs::path root;

  static void SetUpTestSuite() {
    svc = new strapgrav::testing::InProcessService(api::Validators{});
    crew = svc->token(api::Role::Crew, "org-a", "crew a");
    viewer_b = svc->token(api::Role::Viewer, "org-b", "viewer b");
    admin = svc->token(api::Role::Admin, "ops", "admin");
    server::WorkerOptions w;
    w.workers = 2;
    w.lease_s = 30;
    w.heartbeat_s = 0.5;
    w.poll_s = 0.2;
    server::ProcessRunnerOptions ro;
    ro.executable = STRAPGRAV_EXE;
    workers = new server::WorkerPool(*svc->pool, w, server::make_process_runner(ro));
    workers->start();
    root = PgEnvironment::dir() / "campaign-products";
    fs::create_directories(root);
    flights.push_back(simulate(scenario(31, 1047384000, {{"fly_ties", false}}), root / "sim-a"));
    flights.push_back(simulate(
        scenario(32, 1047384000 + 90000, {{"first_line", 2}, {"last_line", 2}, {"fly_ties", true}}), root / "sim-b"));

    Client c(svc->port, crew);
    const json campaign = {{"name", "grid"}, {"imu", {{"model", "sim"}, {"serial", "SIM"}}}, {"lever_arm_m", {0.0, 0.0, -1.5}}};
    cid = c.post("/v1/campaigns", campaign).json()["id"];
    empty_cid = c.post("/v1/campaigns", campaign).json()["id"];
    const std::string flights_path = "/v1/campaigns/" + std::to_string(cid) + "/flights";
    const json config = {{"imu", {{"profile", "navigation-grade"}}}, {"filter", {{"length_s", 120}}}};
    int n = 0;
    for (TestFlight& f : flights) {
      ++n;
      const json body = {{"name", "flight " + std::to_string(n)}, {"date", "2013-03-1" + std::to_string(4 + n)},
                         {"reference", f.reference}};
      f.id = c.post(flights_path, body).json()["id"];
      const std::string fp = "/v1/flights/" + std::to_string(f.id);
      for (const char* kind : {"imu", "gnss"})
        ASSERT_EQ(c.send("PUT", fp + "/" + kind, read_whole(f.dir / (std::string(kind) + ".csv"))).status, 201);
      f.job = c.post(fp + "/jobs", {{"config", config}}).json()["job_id"];
    }
    // A flight without a job: listed as skipped, in both campaigns.
    skipped_fid = c.post(flights_path, {{"name", "not flown"}, {"date", "2013-03-20"}}).json()["id"];
    c.post("/v1/campaigns/" + std::to_string(empty_cid) + "/flights", {{"name", "not flown"}, {"date", "2013-03-20"}});
    for (const TestFlight& f : flights) {
      json st;
      for (auto t0 = std::chrono::steady_clock::now(); std::chrono::steady_clock::now() - t0 < 240s;) {
        st = c.get("/v1/jobs/" + std::to_string(f.job)).json();
        const std::string s = st.value("state", "");
        if (s == "succeeded" || s == "failed" || s == "cancelled") break;
        std::this_thread::sleep_for(200ms);
      }
      ASSERT_EQ(st.value("state", ""), "succeeded") << st.dump();
    }
  }

  static void TearDownTestSuite() {
    if (workers) workers->stop();
    delete workers;
    workers = nullptr;
    delete svc;
    svc = nullptr;
  }

  static std::string campaign(const std::string& what) { return "/v1/campaigns/" + std::to_string(cid) + "/" + what; }

  /// Each flight's product (GET /v1/flights/{fid}/gravity?format=csv) in ROOT/products/FID/gravity.csv.
  static std::vector<std::string> product_dirs() {
    Client c(svc->port, crew);
    std::vector<std::string> dirs;
    for (const TestFlight& f : flights) {
      const fs::path d = root / "products" / std::to_string(f.id);
      fs::create_directories(d);
      Reply g = c.get("/v1/flights/" + std::to_string(f.id) + "/gravity?format=csv");
      EXPECT_EQ(g.status, 200);
      std::ofstream(d / "gravity.csv", std::ios::binary) << g.body;
      dirs.push_back(d.string());
    }
    return dirs;
  }
};

TEST_F(CampaignProducts, CrossoversAreTheCommandLinesOnTheSameProducts) {
  Client c(svc->port, crew);
  Reply r = c.get(campaign("crossovers"));
  ASSERT_EQ(r.status, 200) << r.body;
  const json x = r.json();
  ASSERT_EQ(x["flights"].size(), 3u);
  EXPECT_EQ(x["flights"][2]["flight_id"], skipped_fid);
  EXPECT_TRUE(x["flights"][2]["skipped"].get<bool>());
  EXPECT_TRUE(x["flights"][2]["job_id"].is_null());
  EXPECT_FALSE(x["flights"][0]["skipped"].get<bool>());
  EXPECT_EQ(x["flights"][0]["job_id"], flights[0].job);
  EXPECT_EQ(x["model"], "bias");

  // The tie of B crosses line 1 and line 2 of A and B's own line 2.
  const json& rows = x["crossovers"];
  ASSERT_GE(rows.size(), 3u) << r.body;
  std::size_t across = 0;
  double sum2 = 0.0, sum2_after = 0.0;
  std::size_t used = 0;
  for (const json& row : rows) {
    EXPECT_NEAR(row["diff_mgal"].get<double>(), row["dgd_a_mgal"].get<double>() - row["dgd_b_mgal"].get<double>(),
                1e-9);
    across += row["flight_a"] != row["flight_b"] ? 1 : 0;
    for (const char* f : {"flight_a", "flight_b"}) {
      const std::string id = row[f];
      EXPECT_TRUE(id == std::to_string(flights[0].id) || id == std::to_string(flights[1].id)) << id;
    }
    if (row["rejected"].get<bool>()) continue;
    ++used;
    sum2 += std::pow(row["diff_mgal"].get<double>(), 2);
    sum2_after += std::pow(row["diff_adjusted_mgal"].get<double>(), 2);
  }
  EXPECT_GE(across, 2u);
  const json& adj = x["adjustment"];
  EXPECT_EQ(adj["crossovers"], rows.size());
  EXPECT_EQ(adj["used"], used);
  EXPECT_NEAR(adj["rms_before_mgal"].get<double>(), std::sqrt(sum2 / static_cast<double>(used)), 1e-9);
  EXPECT_NEAR(adj["rms_after_mgal"].get<double>(), std::sqrt(sum2_after / static_cast<double>(used)), 1e-9);
  EXPECT_LT(adj["rms_after_mgal"].get<double>(), adj["rms_before_mgal"].get<double>());
  std::cout << "[ measure ] " << rows.size() << " crossovers (" << across << " across flights) of " << x["lines"]
            << " line pieces: RMS " << adj["rms_before_mgal"] << " mGal before, " << adj["rms_after_mgal"]
            << " after the bias adjustment\n";

  // The command line on the same products gives the same crossovers and adjustment.
  const std::vector<std::string> dirs = product_dirs();
  const fs::path out = root / "cli-crossovers";
  std::vector<std::string> argv = {STRAPGRAV_EXE, "crossovers", "--out", out.string(), "--products"};
  argv.insert(argv.end(), dirs.begin(), dirs.end());
  ASSERT_EQ(run_to_exit(argv), 0);
  const json cli = read_json_file((out / "adjustment.json").string());
  EXPECT_EQ(cli["crossovers"], adj["crossovers"]);
  EXPECT_EQ(cli["used"], adj["used"]);
  EXPECT_NEAR(cli["rms_before_mgal"].get<double>(), adj["rms_before_mgal"].get<double>(), 1e-9);
  EXPECT_NEAR(cli["rms_after_mgal"].get<double>(), adj["rms_after_mgal"].get<double>(), 1e-9);
  ASSERT_EQ(cli["lines"].size(), adj["lines"].size());
  for (std::size_t i = 0; i < adj["lines"].size(); ++i) {
    EXPECT_EQ(cli["lines"][i]["flight"], adj["lines"][i]["flight"]);
    EXPECT_EQ(cli["lines"][i]["line"], adj["lines"][i]["line"]);
    EXPECT_NEAR(cli["lines"][i]["bias_mgal"].get<double>(), adj["lines"][i]["bias_mgal"].get<double>(), 1e-9);
  }
  EXPECT_EQ(lines_of(read_whole(out / "crossovers.csv")).size(), rows.size() + 1);

  // The drift model is another adjustment of the same crossovers.
  Reply d = c.get(campaign("crossovers?model=bias-drift"));
  ASSERT_EQ(d.status, 200) << d.body;
  EXPECT_EQ(d.json()["model"], "bias-drift");
  EXPECT_EQ(d.json()["adjustment"]["model"], "bias-drift");
  EXPECT_EQ(d.json()["crossovers"].size(), rows.size());
}

TEST_F(CampaignProducts, CsvIsEveryFlightsProductAndAdjustedDiffersByTheBias) {
  Client c(svc->port, crew);
  Reply raw = c.get(campaign("products?format=csv"));
  ASSERT_EQ(raw.status, 200) << raw.body.substr(0, 300);
  EXPECT_EQ(raw.headers["content-type"], "text/csv");
  EXPECT_EQ(raw.headers["transfer-encoding"], "chunked");
  Reply adjusted = c.get(campaign("products?format=csv&adjusted=true"));
  ASSERT_EQ(adjusted.status, 200);
  const json adj = c.get(campaign("crossovers")).json()["adjustment"];

  // Both parse as gravity.csv (the trailing flight column is ignored) ...
  const fs::path d = root / "products-csv";
  fs::create_directories(d);
  std::ofstream(d / "raw.csv", std::ios::binary) << raw.body;
  std::ofstream(d / "adjusted.csv", std::ios::binary) << adjusted.body;
  const std::vector<ProductRow> r = read_gravity_csv((d / "raw.csv").string());
  const std::vector<ProductRow> a = read_gravity_csv((d / "adjusted.csv").string());
  ASSERT_EQ(r.size(), a.size());
  const std::vector<std::string> text = lines_of(raw.body);
  EXPECT_EQ(text.front(), "time_s,lat_deg,lon_deg,h_m,line,dgn_mgal,dge_mgal,dgd_mgal,sdgn_mgal,sdge_mgal,sdgd_mgal,flight");
  // ... and hold each flight's product in order, named by the flight id.
  std::size_t row = 0;
  for (const TestFlight& f : flights) {
    Reply g = c.get("/v1/flights/" + std::to_string(f.id) + "/gravity?format=csv");
    const std::size_t n = lines_of(g.body).size() - 1;
    ASSERT_GT(n, 100u);
    for (std::size_t i = 0; i < n; ++i, ++row) {
      const std::string& l = text[row + 1];
      ASSERT_EQ(l.substr(l.rfind(',') + 1), std::to_string(f.id)) << l;
    }
  }
  EXPECT_EQ(row, r.size());

  // adjusted = raw − bias of the row's line (σ of the bias in quadrature), unchanged off the lines.
  std::map<std::pair<std::string, std::string>, double> bias;
  for (const json& u : adj["lines"])
    if (u["connected"].get<bool>()) bias[{u["flight"], u["line"]}] = u["bias_mgal"];
  ASSERT_GE(bias.size(), 3u);
  std::size_t corrected = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const std::string& l = text[i + 1];
    const std::string flight = l.substr(l.rfind(',') + 1);
    auto it = bias.find({flight, r[i].line});
    const double b = it == bias.end() ? 0.0 : it->second;
    if (!std::isfinite(r[i].dg_mgal.z())) continue;
    ASSERT_NEAR(r[i].dg_mgal.z() - a[i].dg_mgal.z(), b, 1.01e-4) << l;  // both rounded to 4 decimals
    EXPECT_EQ(r[i].dg_mgal.x(), a[i].dg_mgal.x());
    if (it != bias.end() && std::abs(b) > 1e-3) ++corrected;
  }
  EXPECT_GT(corrected, 100u);
}

TEST_F(CampaignProducts, XyzAndGeoJsonParse) {
  Client c(svc->port, crew);
  for (const char* adjusted : {"false", "true"}) {
    SCOPED_TRACE(adjusted);
    Reply xyz = c.get(campaign(std::string("products?format=xyz&adjusted=") + adjusted));
    ASSERT_EQ(xyz.status, 200);
    // Geosoft XYZ: comments, //flight and //date statements, LINE/TIE
    // sections, rows of the 10 columns ('*' the dummy).
    std::size_t flight_statements = 0, sections = 0, data = 0;
    std::set<std::string> flights_seen;
    for (const std::string& l : lines_of(xyz.body)) {
      if (l.rfind("//flight ", 0) == 0) {
        ++flight_statements;
        flights_seen.insert(l.substr(9));
      } else if (l.rfind("//date ", 0) == 0) {
        EXPECT_EQ(l.size(), 17u) << l;  // //date YYYY/MM/DD
      } else if (l.rfind("/", 0) == 0) {
        continue;
      } else if (l.rfind("LINE ", 0) == 0 || l.rfind("TIE ", 0) == 0) {
        ++sections;
      } else {
        std::istringstream in(l);
        std::size_t fields = 0;
        for (std::string v; in >> v; ++fields)
          if (v != "*") (void)std::stod(v);
        ASSERT_EQ(fields, 10u) << l;
        ++data;
      }
    }
    EXPECT_EQ(flight_statements, 2u);
    EXPECT_EQ(flights_seen, (std::set<std::string>{std::to_string(flights[0].id), std::to_string(flights[1].id)}));
    EXPECT_GE(sections, 4u);
    EXPECT_GT(data, 200u);
    EXPECT_NE(xyz.body.find("/ skipped: flight " + std::to_string(skipped_fid)), std::string::npos);
    EXPECT_EQ(xyz.body.find("/ adjustment: none") != std::string::npos, std::string(adjusted) == "false");
    // Each flight's metadata is its job's product.json, kept with its results.
    EXPECT_NE(xyz.body.find("/ metadata: product.json"), std::string::npos);
    EXPECT_NE(xyz.body.find("/ software: strapgrav "), std::string::npos);
    EXPECT_EQ(xyz.body.find("/ metadata: none"), std::string::npos);

    Reply geo = c.get(campaign(std::string("products?format=geojson&adjusted=") + adjusted));
    ASSERT_EQ(geo.status, 200);
    EXPECT_EQ(geo.headers["content-type"], "application/geo+json");
    const json g = geo.json();
    ASSERT_TRUE(g.is_object()) << geo.body.substr(0, 300);
    EXPECT_EQ(g["type"], "FeatureCollection");
    EXPECT_EQ(g["features"].size(), sections);
    std::set<std::string> in_features;
    for (const json& f : g["features"]) {
      EXPECT_EQ(f["type"], "Feature");
      EXPECT_EQ(f["geometry"]["type"], "LineString");
      EXPECT_EQ(f["properties"]["time_s"].size(), f["geometry"]["coordinates"].size());
      in_features.insert(f["properties"]["flight"].get<std::string>());
    }
    EXPECT_EQ(in_features, flights_seen);
    EXPECT_EQ(g["strapgrav"]["flights"].size(), 2u);
    EXPECT_EQ(g["strapgrav"]["skipped"].size(), 1u);
    EXPECT_EQ(g["strapgrav"]["adjusted"].get<bool>(), std::string(adjusted) == "true");
  }
}

TEST_F(CampaignProducts, ACampaignWithoutCrossingLinesAnswersZeroCrossovers) {
  Client c(svc->port, crew);
  Reply r = c.get("/v1/campaigns/" + std::to_string(empty_cid) + "/crossovers");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(r.json()["crossovers"].empty());
  EXPECT_EQ(r.json()["adjustment"]["crossovers"], 0);
  EXPECT_EQ(r.json()["adjustment"]["rms_before_mgal"], 0.0);
  EXPECT_TRUE(r.json()["flights"][0]["skipped"].get<bool>());
  Reply p = c.get("/v1/campaigns/" + std::to_string(empty_cid) + "/products?adjusted=true");
  ASSERT_EQ(p.status, 200) << p.body;
  EXPECT_EQ(lines_of(p.body).size(), 1u);  // the header alone
  Reply g = c.get("/v1/campaigns/" + std::to_string(empty_cid) + "/products?format=geojson");
  ASSERT_EQ(g.status, 200);
  EXPECT_TRUE(g.json()["features"].empty());
}

TEST_F(CampaignProducts, OtherOrganizationsGet404AndBadParameters400NamingThem) {
  for (const char* what : {"crossovers", "products"}) {
    SCOPED_TRACE(what);
    EXPECT_EQ(Client(svc->port, viewer_b).get(campaign(what)).status, 404);
    EXPECT_EQ(Client(svc->port).get(campaign(what)).status, 401);
    EXPECT_EQ(Client(svc->port, admin).get(campaign(what)).status, 200);
    EXPECT_EQ(Client(svc->port, crew).get("/v1/campaigns/999999/" + std::string(what)).status, 404);
  }
  Client c(svc->port, crew);
  for (auto [target, field] : {std::pair{"crossovers?model=drift", "model"}, std::pair{"products?format=shp", "format"},
                               std::pair{"products?adjusted=yes", "adjusted"},
                               std::pair{"products?adjusted=true&model=x", "model"}}) {
    Reply r = c.get(campaign(target));
    EXPECT_EQ(r.status, 400) << target;
    EXPECT_EQ(r.field(), field) << target << " " << r.body;
  }
}

/// The mean sensor temperature of imu.csv between t0_s and t1_s (GPS s).
double mean_temperature_c(const fs::path& imu_csv, double t0_s, double t1_s) {
  std::ifstream in(imu_csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  for (std::istringstream h(line); std::getline(h, line, ',');) header.push_back(line);
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t ti = col("time_s"), ki = col("temp_c");
  double sum = 0.0;
  long n = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    for (std::istringstream r(line); std::getline(r, line, ',');) f.push_back(line);
    if (f.size() <= std::max(ti, ki)) continue;
    const double t = std::stod(f[ti]);
    if (t >= t0_s && t <= t1_s) {
      sum += std::stod(f[ki]);
      ++n;
    }
  }
  return n > 0 ? sum / static_cast<double>(n) : std::nan("");
}

/// Waits (up to 240 s: `strapgrav process` on a loaded machine) for a job's final state.
json wait_final(Client& c, std::int64_t job) {
  json st;
  for (auto t0 = std::chrono::steady_clock::now(); std::chrono::steady_clock::now() - t0 < 240s;) {
    st = c.get("/v1/jobs/" + std::to_string(job)).json();
    const std::string s = st.value("state", "");
    if (s == "succeeded" || s == "failed" || s == "cancelled") break;
    std::this_thread::sleep_for(200ms);
  }
  return st;
}

// The service path with a calibration (issue 13, defect 10): a job queued
// through HTTP with a calibration_id of the caller's organization runs
// `strapgrav process --calibration` with that document. A thermal Z-bias
// model of 2 µg/°C (a constant bias the static periods absorb; a slope
// they cannot) changes the closure by 2 µg/°C × (T_post − T_pre) × 0.980665
// mGal/µg, the report names the calibration, the product differs from the
// same flight's uncalibrated one. Another organization's calibration_id is
// refused like one that does not exist (400 naming calibration_id: the API
// does not reveal other organizations' ids) and queues nothing.
TEST_F(CampaignProducts, JobWithACalibrationUsesItAndAForeignCalibrationIsRefused) {
  Client c(svc->port, crew);
  const json campaign = {{"name", "calibrated"}, {"imu", {{"model", "sim"}, {"serial", "SIM"}}}, {"lever_arm_m", {0.0, 0.0, -1.5}}};
  const std::int64_t k_cid = c.post("/v1/campaigns", campaign).json()["id"];
  const TestFlight& a = flights[0];
  const std::int64_t fid =
      c.post("/v1/campaigns/" + std::to_string(k_cid) + "/flights",
             {{"name", "flight 1 again"}, {"date", "2013-03-15"}, {"reference", a.reference}})
          .json()["id"];
  const std::string fp = "/v1/flights/" + std::to_string(fid);
  for (const char* kind : {"imu", "gnss"})
    ASSERT_EQ(c.send("PUT", fp + "/" + kind, read_whole(a.dir / (std::string(kind) + ".csv"))).status, 201);
  json doc = json::parse(read_whole(fs::path(STRAPGRAV_SOURCE_DIR) / "tests/fuzz/corpus/fuzz_calibration/thermal_zbias"));
  const double slope_ug_per_c = 2.0;
  doc["imu_serial"] = "SIM";
  doc["thermal"]["degree"] = 1;
  doc["thermal"]["ref_c"] = 20.0;
  doc["thermal"]["zbias_coeffs_ug"] = {0.0, slope_ug_per_c};
  doc["thermal"]["zbias_coeff_sigmas_ug"] = {0.1, 0.01};
  Reply k = c.post("/v1/calibrations", {{"method", "thermal"}, {"imu_serial", "SIM"}, {"document", doc}});
  ASSERT_EQ(k.status, 201) << k.body;
  const std::int64_t kid = k.json()["id"];

  // Another organization's calibration, and one that does not exist: the same refusal, nothing queued.
  Client b(svc->port, svc->token(api::Role::Crew, "org-b", "crew b"));
  Reply kb = b.post("/v1/calibrations", {{"method", "thermal"}, {"imu_serial", "SIM"}, {"document", doc}});
  ASSERT_EQ(kb.status, 201) << kb.body;
  const std::int64_t foreign = kb.json()["id"];
  const auto jobs_now = [&] {
    auto conn = svc->pool->acquire();
    return conn->exec("SELECT count(*) FROM jobs").int64(0, 0);
  };
  const std::int64_t jobs_before = jobs_now();
  Reply refused = c.post(fp + "/jobs", {{"config", json::object()}, {"calibration_id", foreign}});
  EXPECT_EQ(refused.status, 400) << refused.body;
  EXPECT_EQ(refused.code(), "bad_request");
  EXPECT_EQ(refused.field(), "calibration_id");
  Reply missing = c.post(fp + "/jobs", {{"config", json::object()}, {"calibration_id", foreign + 1000}});
  EXPECT_EQ(missing.status, 400);
  EXPECT_EQ(refused.json()["error"]["message"].get<std::string>(),
            "calibration_id: no calibration " + std::to_string(foreign));
  EXPECT_EQ(missing.json()["error"]["message"].get<std::string>(),
            "calibration_id: no calibration " + std::to_string(foreign + 1000));
  EXPECT_EQ(jobs_now(), jobs_before);
  EXPECT_EQ(Client(svc->port, crew).get("/v1/calibrations/" + std::to_string(foreign)).status, 404);

  // The same flight without and with the calibration.
  const json config = {{"imu", {{"profile", "navigation-grade"}}}, {"filter", {{"length_s", 120}}}};
  const std::int64_t plain = c.post(fp + "/jobs", {{"config", config}}).json()["job_id"];
  const std::int64_t calibrated = c.post(fp + "/jobs", {{"config", config}, {"calibration_id", kid}}).json()["job_id"];
  EXPECT_EQ(jobs_now(), jobs_before + 2);
  ASSERT_EQ(wait_final(c, plain).value("state", ""), "succeeded");
  ASSERT_EQ(wait_final(c, calibrated).value("state", ""), "succeeded");
  const auto stored = [&](const std::string& sql, std::int64_t job) {
    auto conn = svc->pool->acquire();
    return conn->exec(sql, db::Params().int64(job)).text(0, 0);
  };
  EXPECT_EQ(stored("SELECT coalesce(calibration_id::text, 'none') FROM jobs WHERE id = $1", calibrated), std::to_string(kid));
  const json report = json::parse(stored("SELECT report FROM result_sets WHERE job_id = $1", calibrated));
  ASSERT_TRUE(report.contains("calibration")) << report.dump().substr(0, 400);
  EXPECT_EQ(report["calibration"]["method"], "thermal (zbias)");
  EXPECT_EQ(report["calibration"]["imu_serial"], "SIM");
  EXPECT_EQ(report["calibration"]["samples_corrected"], report["imu_samples"]);
  EXPECT_FALSE(json::parse(stored("SELECT report FROM result_sets WHERE job_id = $1", plain)).contains("calibration"));

  // The closure moves by the slope times the warming between the static periods.
  const json c0 = json::parse(stored("SELECT document::text FROM closures WHERE job_id = $1", plain));
  const json c1 = json::parse(stored("SELECT document::text FROM closures WHERE job_id = $1", calibrated));
  const fs::path imu = a.dir / "imu.csv";
  const double t_pre_c = mean_temperature_c(imu, c0["pre"]["t0"], c0["pre"]["t1"]);
  const double t_post_c = mean_temperature_c(imu, c0["post"]["t0"], c0["post"]["t1"]);
  const double expected_mgal = slope_ug_per_c * (t_post_c - t_pre_c) * 0.980665;
  const double moved_mgal = c1["closure_mgal"].get<double>() - c0["closure_mgal"].get<double>();
  std::cout << "[ measure ] thermal Z-bias calibration through the service: closure " << c0["closure_mgal"] << " -> "
            << c1["closure_mgal"] << " mGal, moved " << moved_mgal << " (expected " << expected_mgal << " from "
            << t_pre_c << " -> " << t_post_c << " degC)\n";
  ASSERT_GT(std::abs(expected_mgal), 2.0);  // the flight warms enough for the test to mean something
  EXPECT_NEAR(moved_mgal, expected_mgal, 0.1 * std::abs(expected_mgal));

  // The products differ (by the thermal bias along the flight), row for row on the same times.
  Reply g0 = c.get(fp + "/gravity?job=" + std::to_string(plain));
  Reply g1 = c.get(fp + "/gravity?job=" + std::to_string(calibrated));
  ASSERT_EQ(g0.status, 200);
  ASSERT_EQ(g1.status, 200);
  const json r0 = g0.json()["rows"], r1 = g1.json()["rows"];
  ASSERT_EQ(r0.size(), r1.size());
  double largest_mgal = 0.0;
  for (std::size_t i = 0; i < r0.size(); ++i) {
    EXPECT_EQ(r0[i][0], r1[i][0]);
    if (r0[i][7].is_number() && r1[i][7].is_number())
      largest_mgal = std::max(largest_mgal, std::abs(r1[i][7].get<double>() - r0[i][7].get<double>()));
  }
  EXPECT_GT(largest_mgal, 1.0);
  // The closure table pairs them: the plain job and the thermal one with its calibration.
  const json row = c.get("/v1/campaigns/" + std::to_string(k_cid) + "/closures").json()["closures"][0];
  EXPECT_EQ(row["job_id"], plain);
  EXPECT_EQ(row["thermal_job_id"], calibrated);
  EXPECT_EQ(row["calibration_id"], kid);
  EXPECT_EQ(row["calibration_method"], "thermal");
  EXPECT_NEAR(row["closure_thermal_mgal"].get<double>(), c1["closure_mgal"].get<double>(), 1e-9);

  // The quality report of each job (issue 15): report.html as `process --report` wrote it,
  // with the job's closure and line count; the latest successful job's without ?job.
  Reply h0 = c.get(fp + "/report?job=" + std::to_string(plain));
  ASSERT_EQ(h0.status, 200) << h0.body.substr(0, 300);
  EXPECT_EQ(h0.headers["content-type"], "text/html; charset=utf-8");
  EXPECT_EQ(h0.headers["x-job-id"], std::to_string(plain));
  EXPECT_EQ(h0.body.rfind("<!DOCTYPE html>", 0), 0u);
  char closure[64];
  std::snprintf(closure, sizeof closure, "<span id=\"closure-mgal\">%.3f</span>", c0["closure_mgal"].get<double>());
  EXPECT_NE(h0.body.find(closure), std::string::npos) << closure;
  const std::size_t line_count =
      json::parse(stored("SELECT document::text FROM lines WHERE job_id = $1", plain))["lines"].size();
  EXPECT_NE(h0.body.find("<span id=\"line-count\">" + std::to_string(line_count) + "</span>"), std::string::npos);
  std::cout << "[ measure ] report.html of the test flight: " << h0.body.size() << " bytes, " << line_count
            << " lines\n";
  Reply latest = c.get(fp + "/report");
  ASSERT_EQ(latest.status, 200);
  const std::int64_t latest_job = [&] {
    auto conn = svc->pool->acquire();
    return *db::latest_result_job(*conn, fid);
  }();
  EXPECT_EQ(latest.headers["x-job-id"], std::to_string(latest_job));
  EXPECT_EQ(latest.body, c.get(fp + "/report?job=" + std::to_string(latest_job)).body);
  // Not there: a job of no result of this flight, a flight without results, another organization.
  Reply no_job = c.get(fp + "/report?job=999999");
  EXPECT_EQ(no_job.status, 404);
  EXPECT_EQ(no_job.code(), "not_found");
  EXPECT_EQ(no_job.field(), "job");
  const std::int64_t bare = c.post("/v1/campaigns/" + std::to_string(k_cid) + "/flights",
                                   {{"name", "not processed"}, {"date", "2013-03-16"}})
                                .json()["id"];
  Reply none = c.get("/v1/flights/" + std::to_string(bare) + "/report");
  EXPECT_EQ(none.status, 404) << none.body;
  EXPECT_EQ(none.code(), "not_found");
  EXPECT_EQ(Client(svc->port, viewer_b).get(fp + "/report").status, 404);
  EXPECT_EQ(Client(svc->port).get(fp + "/report").status, 401);
}

}  // namespace

STRAPGRAV_PG_TEST_MAIN()
