// The contract gaps of issue 13, item 8: an explicit start 0 on a stored
// partial upload is a wrong start (409, not a silent restart); tokens can be
// revoked (DELETE /v1/tokens/{id}, admins only) and a revoked token is refused
// on its next request; a flight's reference takes the horizontal disturbance
// (dgn_mgal, dge_mgal) the processing config carries and may be left out.
#include <chrono>
#include <optional>
#include <thread>

#include "api/service.hpp"
#include "db/catalog.hpp"
#include "db/connection.hpp"
#include "db/job_queue.hpp"
#include "db/pool.hpp"
#include "db/tokens.hpp"
#include "server/service/http_server.hpp"
#include "server/service/job_config.hpp"
#include "server/service/service_log.hpp"
#include "tests/integration/http_client.hpp"
#include "tests/integration/in_process_service.hpp"
#include "tests/integration/pg_fixture.hpp"

using namespace strapgrav;
using nlohmann::json;
using strapgrav::testing::Client;
using strapgrav::testing::PgEnvironment;
using strapgrav::testing::Reply;

namespace {

class HttpContract : public ::testing::Test {
 protected:
  static inline strapgrav::testing::InProcessService* svc = nullptr;
  static inline db::Pool* pool = nullptr;
  static inline std::string crew, admin;
  static inline unsigned short port = 0;

  static void SetUpTestSuite() {
    // No file validator: the upload tests send arbitrary bytes. The token
    // cache keeps its default (5 s), so a refusal right after a revocation
    // proves the cache was dropped, not that it expired.
    svc = new strapgrav::testing::InProcessService(api::Validators{});
    pool = svc->pool.get();
    port = svc->port;
    crew = svc->token(api::Role::Crew, "org-a", "crew a");
    admin = svc->token(api::Role::Admin, "ops", "admin");
  }

  static void TearDownTestSuite() {
    delete svc;
    svc = nullptr;
  }

  static std::int64_t make_campaign(Client& c) {
    Reply r = c.post("/v1/campaigns", {{"name", "survey"}, {"imu", {{"model", "m"}, {"serial", "s"}}},
                                       {"lever_arm_m", {0.1, 0.0, -1.2}}});
    EXPECT_EQ(r.status, 201) << r.body;
    return r.json().value("id", std::int64_t{0});
  }
  static Reply post_flight(Client& c, std::int64_t cid, const json& body) {
    return c.post("/v1/campaigns/" + std::to_string(cid) + "/flights", body);
  }
  static std::int64_t make_flight(Client& c) {
    Reply r = post_flight(c, make_campaign(c), {{"name", "F1"}, {"date", "2024-06-01"}});
    EXPECT_EQ(r.status, 201) << r.body;
    return r.json().value("id", std::int64_t{0});
  }
  static std::string range(std::size_t first, std::size_t last, std::size_t total) {
    return std::string("bytes ").append(std::to_string(first)).append("-").append(std::to_string(last))
        .append("/").append(std::to_string(total));
  }
};

/// The reply is an error of `status` with code `code` and a message.
::testing::AssertionResult is_error(const Reply& r, int status, const std::string& code) {
  if (r.status != status || r.code() != code)
    return ::testing::AssertionFailure() << "status " << r.status << " (want " << status << " " << code
                                         << "): " << r.body;
  return ::testing::AssertionSuccess();
}

}  // namespace

TEST_F(HttpContract, StartZeroOnAStoredPartialUploadIs409WithTheOffset) {
  Client c(port, crew);
  const std::int64_t fid = make_flight(c);
  const std::string path = "/v1/flights/" + std::to_string(fid) + "/imu";
  const std::string file(3000, 'a');
  Reply first = c.send("PUT", path, file.substr(0, 1000), {{"Content-Range", range(0, 999, file.size())}});
  ASSERT_EQ(first.status, 202) << first.body;

  // `bytes 0-…` and `?offset=0` name a start like any other: 409, the stored part kept.
  Reply again = c.send("PUT", path, file, {{"Content-Range", range(0, file.size() - 1, file.size())}});
  EXPECT_TRUE(is_error(again, 409, "offset_mismatch"));
  EXPECT_NE(again.json()["error"].value("message", "").find("resumes at byte 1000 of 3000"), std::string::npos)
      << again.body;
  EXPECT_TRUE(is_error(c.send("PUT", path + "?offset=0", file), 409, "offset_mismatch"));
  json st = c.get(path).json();
  ASSERT_TRUE(st["partial"].is_object()) << st.dump();
  EXPECT_EQ(st["partial"]["received_bytes"], 1000);

  // The right start resumes; a body without range starts the file again.
  Reply rest = c.send("PUT", path, file.substr(1000), {{"Content-Range", range(1000, file.size() - 1, file.size())}});
  EXPECT_EQ(rest.status, 201) << rest.body;
  EXPECT_EQ(c.send("PUT", path, file.substr(0, 10), {{"Content-Range", range(0, 9, 20)}}).status, 202);
  Reply whole = c.send("PUT", path, std::string(500, 'b'));
  EXPECT_EQ(whole.status, 201) << whole.body;
  st = c.get(path).json();
  EXPECT_TRUE(st["partial"].is_null()) << st.dump();
  EXPECT_EQ(st["complete"]["total_bytes"], 500);

  // Without a stored partial, `bytes 0-…` starts the upload.
  const std::string gnss = "/v1/flights/" + std::to_string(fid) + "/gnss";
  EXPECT_EQ(c.send("PUT", gnss, "xyz", {{"Content-Range", range(0, 2, 3)}}).status, 201);
}

TEST_F(HttpContract, ARevokedTokenIsRefusedOnItsNextRequest) {
  Client a(port, admin);
  Reply made = a.post("/v1/tokens", {{"role", "crew"}, {"org", "org-r"}, {"label", "to revoke"}});
  ASSERT_EQ(made.status, 201) << made.body;
  const std::int64_t id = made.json().value("id", std::int64_t{0});
  ASSERT_GT(id, 0) << made.body;
  Client victim(port, made.json().value("token", ""));
  ASSERT_EQ(victim.get("/v1/campaigns").status, 200);  // the token is now cached

  // Only admins revoke; a crew or viewer token gets 403 and changes nothing.
  Client crew_client(port, crew);
  EXPECT_TRUE(is_error(crew_client.send("DELETE", "/v1/tokens/" + std::to_string(id)), 403, "forbidden"));
  EXPECT_EQ(victim.get("/v1/campaigns").status, 200);

  // The admin's listing shows it (without the secret), valid until revoked.
  auto listed = [&]() -> json {
    Reply l = a.get("/v1/tokens");
    EXPECT_EQ(l.status, 200) << l.body;
    EXPECT_EQ(l.body.find(made.json().value("token", "")), std::string::npos) << "secret listed";
    const json all = l.json();  // kept alive: a range-for over a temporary's member dangles
    for (const json& t : all["tokens"])
      if (t.value("id", std::int64_t{0}) == id) return t;
    return json();
  };
  json before = listed();
  EXPECT_EQ(before.value("org", ""), "org-r") << before.dump();
  EXPECT_EQ(before.value("label", ""), "to revoke");
  EXPECT_TRUE(before["revoked_at"].is_null()) << before.dump();
  EXPECT_TRUE(is_error(crew_client.get("/v1/tokens"), 403, "forbidden"));

  Reply gone = a.send("DELETE", "/v1/tokens/" + std::to_string(id));
  EXPECT_EQ(gone.status, 204) << gone.body;
  EXPECT_TRUE(gone.body.empty()) << gone.body;
  EXPECT_TRUE(is_error(victim.get("/v1/campaigns"), 401, "unauthorized"));
  EXPECT_TRUE(is_error(victim.get("/v1/jobs/1"), 401, "unauthorized"));  // the in-memory path too
  {
    auto c = pool->acquire();
    EXPECT_EQ(c->exec("SELECT revoked_at IS NOT NULL FROM tokens WHERE id = $1", db::Params().int64(id)).text(0, 0),
              "t");
  }
  EXPECT_TRUE(listed()["revoked_at"].is_string());
  // Unknown, already revoked and malformed ids are 404.
  EXPECT_TRUE(is_error(a.send("DELETE", "/v1/tokens/" + std::to_string(id)), 404, "not_found"));
  EXPECT_TRUE(is_error(a.send("DELETE", "/v1/tokens/987654321"), 404, "not_found"));
  EXPECT_TRUE(is_error(a.send("DELETE", "/v1/tokens/x"), 404, "not_found"));
  EXPECT_EQ(a.get("/v1/campaigns").status, 200);  // the admin's own token is untouched
}

TEST_F(HttpContract, ATokenRevokedInTheDatabaseIsRefusedOnceItsCacheEntryExpires) {
  // `strapgrav token revoke` writes the database only; a server that cached
  // the token refuses it after ServiceOptions::token_cache_s (README).
  api::ServiceOptions o;
  o.token_cache_s = 0.2;
  api::Service quick(*pool, o, api::Validators{});
  server::HttpOptions h;
  h.port = 0;
  server::HttpServer s(quick, h);
  s.start();
  api::IssuedToken t;
  {
    auto c = pool->acquire();
    t = api::issue_token(*c, api::Role::Viewer, "org-r", "cli revoke");
  }
  Client v(s.port(), t.secret);
  ASSERT_EQ(v.get("/v1/campaigns").status, 200);
  {
    auto c = pool->acquire();
    ASSERT_TRUE(db::revoke_token(*c, t.id));
  }
  bool refused = false;  // polled for up to 60 s: the 0.2-s cache, with room for a loaded CI
  for (auto t0 = std::chrono::steady_clock::now(); !refused && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60);) {
    refused = v.get("/v1/campaigns").status == 401;
    if (!refused) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_TRUE(refused);
  s.stop();
}

TEST_F(HttpContract, AFlightReferenceTakesTheHorizontalDisturbanceAndIsOptional) {
  Client c(port, crew);
  const std::int64_t cid = make_campaign(c);
  const json ref = {{"lat_deg", 50.1}, {"lon_deg", 8.6}, {"h_m", 110.0}, {"dg_mgal", 12.5},
                    {"dgn_mgal", 3.25}, {"dge_mgal", -4.5}};
  Reply r = post_flight(c, cid, {{"name", "F"}, {"date", "2024-06-01"}, {"reference", {ref}}});
  ASSERT_EQ(r.status, 201) << r.body;
  const std::int64_t with_ref = r.json().value("id", std::int64_t{0});
  json shown = c.get("/v1/flights/" + std::to_string(with_ref)).json()["reference"];
  ASSERT_EQ(shown.size(), 1u) << shown.dump();
  EXPECT_EQ(shown[0].value("dgn_mgal", 0.0), 3.25);
  EXPECT_EQ(shown[0].value("dge_mgal", 0.0), -4.5);

  // The processing config's range (±2000 mGal), naming the field.
  json bad = ref;
  bad["dge_mgal"] = 2000.5;
  r = post_flight(c, cid, {{"name", "F"}, {"date", "2024-06-01"}, {"reference", {bad}}});
  EXPECT_TRUE(is_error(r, 400, "bad_request"));
  EXPECT_EQ(r.field(), "reference[0].dge_mgal");

  // No reference at all: an empty list.
  r = post_flight(c, cid, {{"name", "G"}, {"date", "2024-06-02"}});
  ASSERT_EQ(r.status, 201) << r.body;
  const std::int64_t without = r.json().value("id", std::int64_t{0});
  EXPECT_EQ(c.get("/v1/flights/" + std::to_string(without)).json()["reference"], json::array());

  // The job's config carries them to the processing.
  auto k = pool->acquire();
  db::ClaimedJob job;
  job.config_json = "{}";
  job.flight_id = with_ref;
  const json cfg = server::effective_job_config(*k, job);
  ASSERT_EQ(cfg["reference"].size(), 1u) << cfg.dump();
  EXPECT_EQ(cfg["reference"][0].value("dgn_mgal", 0.0), 3.25);
  EXPECT_EQ(cfg["reference"][0].value("dge_mgal", 0.0), -4.5);
  EXPECT_EQ(cfg["reference"][0].value("dg_mgal", 0.0), 12.5);
  job.flight_id = without;
  EXPECT_EQ(server::effective_job_config(*k, job)["reference"], json::array());
}

// A flight's GNSS CSV layout (issue 12, a GrafNav / Waypoint export) goes to
// its jobs' config, unless the job's config gives its own keys.
TEST_F(HttpContract, AFlightsGnssLayoutReachesItsJobs) {
  Client c(port, crew);
  const std::int64_t cid = make_campaign(c);
  const json layout = {{"columns", {{"time_s", "GPSTime"}, {"h_m", "H-Ell"}}}, {"delimiter", "tab"}};
  Reply r = post_flight(c, cid, {{"name", "F"}, {"date", "2024-06-01"}, {"gnss", layout}});
  ASSERT_EQ(r.status, 201) << r.body;
  const std::int64_t fid = r.json().value("id", std::int64_t{0});
  EXPECT_EQ(c.get("/v1/flights/" + std::to_string(fid)).json()["gnss"], layout);

  auto k = pool->acquire();
  db::ClaimedJob job;
  job.flight_id = fid;
  job.config_json = "{}";
  json cfg = server::effective_job_config(*k, job);
  EXPECT_EQ(cfg["gnss"], layout) << cfg.dump();
  job.config_json = R"({"gnss":{"delimiter":";","use_velocity":false}})";
  cfg = server::effective_job_config(*k, job);
  EXPECT_EQ(cfg["gnss"]["delimiter"], ";");
  EXPECT_EQ(cfg["gnss"]["use_velocity"], false);
  EXPECT_EQ(cfg["gnss"]["columns"], layout["columns"]);

  // A flight without one: the job's config is left alone.
  r = post_flight(c, cid, {{"name", "G"}, {"date", "2024-06-02"}});
  ASSERT_EQ(r.status, 201) << r.body;
  job.flight_id = r.json().value("id", std::int64_t{0});
  job.config_json = "{}";
  EXPECT_FALSE(server::effective_job_config(*k, job).contains("gnss"));
  EXPECT_EQ(c.get("/v1/flights/" + std::to_string(*job.flight_id)).json()["gnss"], json::object());

  // A layout the reader could not use is refused naming the field.
  r = post_flight(c, cid, {{"name", "H"}, {"date", "2024-06-02"}, {"gnss", {{"columns", {{"tme_s", "T"}}}}}});
  EXPECT_TRUE(is_error(r, 400, "bad_request"));
  EXPECT_EQ(r.field(), "gnss.columns.tme_s") << r.body;
  r = post_flight(c, cid, {{"name", "H"}, {"date", "2024-06-02"}, {"gnss", {{"delimiter", "#"}}}});
  EXPECT_TRUE(is_error(r, 400, "bad_request"));
  EXPECT_EQ(r.field(), "gnss.delimiter") << r.body;
}

STRAPGRAV_PG_TEST_MAIN()
