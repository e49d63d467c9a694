// The HTTP API against hostile input (issue 13, items 2, 3, 4 and 8): bytes
// that are not UTF-8, numbers beyond double range, NUL in stored strings,
// names beyond their limit, duplicate JSON keys, and cancelling a finished
// job. Every answer must be a 4xx with a JSON error body that names the
// field, never a 500, and nothing may be stored from a refused request.
#include <chrono>
#include <optional>

#include "api/file_validator.hpp"
#include "api/service.hpp"
#include "db/connection.hpp"
#include "db/job_queue.hpp"
#include "db/pool.hpp"
#include "engine/core/error.hpp"
#include "server/service/http_server.hpp"
#include "server/service/service_log.hpp"
#include "tests/integration/http_client.hpp"
#include "tests/integration/in_process_service.hpp"
#include "tests/integration/pg_fixture.hpp"

using namespace strapgrav;
using namespace std::chrono_literals;
using nlohmann::json;
using strapgrav::testing::Client;
using strapgrav::testing::PgEnvironment;
using strapgrav::testing::Reply;

namespace {

/// The documented length limit of names, serials, organizations and labels (README "Limits").
constexpr std::size_t kNameLimit = 200;

class HttpHardening : public ::testing::Test {
 protected:
  static inline strapgrav::testing::InProcessService* svc = nullptr;
  static inline db::Pool* pool = nullptr;
  static inline std::string crew, admin;
  static inline unsigned short port = 0;

  static void SetUpTestSuite() {
    api::Validators v;
    // The engine's readers check IMU files (their messages quote the bad
    // cell); a GNSS file starting "BOOM" makes the check itself fail (500).
    const api::FileValidator engine = api::engine_file_validator();
    v.file = [engine](std::istream& in, const api::UploadedFile& file) {
      if (file.kind == "gnss" && in.peek() == 'B') throw std::runtime_error("validator broke");
      engine(in, file);
    };
    svc = new strapgrav::testing::InProcessService(v);
    pool = svc->pool.get();
    port = svc->port;
    crew = svc->token(api::Role::Crew, "org-a", "crew a");
    admin = svc->token(api::Role::Admin, "ops", "admin");
  }

  static void TearDownTestSuite() {
    delete svc;
    svc = nullptr;
  }

  static json campaign_body() {
    return {{"name", "survey"}, {"imu", {{"model", "iNAV-FMS"}, {"serial", "S1"}}},
            {"lever_arm_m", {0.1, 0.0, -1.2}}};
  }
  static std::int64_t make_campaign(Client& c) {
    Reply r = c.post("/v1/campaigns", campaign_body());
    EXPECT_EQ(r.status, 201) << r.body;
    return r.json().value("id", std::int64_t{0});
  }
  static std::int64_t make_flight(Client& c, std::int64_t cid) {
    Reply r = c.post("/v1/campaigns/" + std::to_string(cid) + "/flights",
                     {{"name", "F1"}, {"date", "2024-06-01"},
                      {"reference", {{{"lat_deg", 50.1}, {"lon_deg", 8.6}, {"h_m", 110.0}, {"g_mgal", 981000.0}}}}});
    EXPECT_EQ(r.status, 201) << r.body;
    return r.json().value("id", std::int64_t{0});
  }
  /// POST of a hand-written body (bytes the JSON library would not write).
  static Reply post_raw(Client& c, const std::string& target, const std::string& body) {
    return c.send("POST", target, body, {{"Content-Type", "application/json"}});
  }
  static std::int64_t scalar(const std::string& sql) {
    auto c = pool->acquire();
    return c->exec(sql).int64(0, 0);
  }
};

/// The reply is an error of `status` with a JSON body (valid UTF-8) and a message.
::testing::AssertionResult is_error(const Reply& r, int status) {
  if (r.status != status)
    return ::testing::AssertionFailure() << "status " << r.status << " (want " << status << "): " << r.body;
  const json j = r.json();
  if (!j.is_object() || !j.contains("error") || j["error"].value("message", "").empty())
    return ::testing::AssertionFailure() << "no JSON error body with a message: " << r.body;
  return ::testing::AssertionSuccess();
}

}  // namespace

TEST_F(HttpHardening, BytesThatAreNotUtf8InTheTargetAre404) {
  Client c(port, crew);
  const std::int64_t fid = make_flight(c, make_campaign(c));
  EXPECT_TRUE(is_error(c.get("/v1/%ff"), 404));
  EXPECT_TRUE(is_error(c.get("/v1/flights/%ff%fe"), 404));
  const Reply q = c.get("/v1/flights/" + std::to_string(fid) + "/gravity?job=%ff");
  EXPECT_TRUE(is_error(q, 404));
  EXPECT_EQ(q.field(), "job");
}

TEST_F(HttpHardening, BytesThatAreNotUtf8InAJsonBodyAre400) {
  Client c(port, crew);
  const std::int64_t before = scalar("SELECT count(*) FROM campaigns");
  std::string body = campaign_body().dump();
  const std::string value = body;
  body.replace(body.find("survey"), 6, "surv\xff" "ey");
  EXPECT_TRUE(is_error(post_raw(c, "/v1/campaigns", body), 400));
  std::string key = value;
  key.replace(key.find("\"name\""), 6, "\"n\xff\"");
  EXPECT_TRUE(is_error(post_raw(c, "/v1/campaigns", key), 400));
  EXPECT_EQ(scalar("SELECT count(*) FROM campaigns"), before);
}

TEST_F(HttpHardening, AnImuCellThatIsNotUtf8Is422) {
  Client c(port, crew);
  const std::int64_t fid = make_flight(c, make_campaign(c));
  const std::string imu =
      "time_s,dvx_mps,dvy_mps,dvz_mps,dthx_rad,dthy_rad,dthz_rad,temp_c\n"
      "0.01,0,0,-0.098,0,0,0,20\n"
      "0.02,0,\xff\xfe,-0.098,0,0,0,20\n";
  const Reply r = c.send("PUT", "/v1/flights/" + std::to_string(fid) + "/imu", imu);
  EXPECT_TRUE(is_error(r, 422));
  EXPECT_EQ(r.code(), "invalid_file");
  EXPECT_EQ(scalar("SELECT count(*) FROM uploads WHERE flight_id = " + std::to_string(fid) +
                   " AND state = 'complete'"), 0);
}

TEST_F(HttpHardening, EveryInternalErrorIsLogged) {
  Client c(port, crew);
  const std::int64_t fid = make_flight(c, make_campaign(c));
  ::testing::internal::CaptureStderr();
  const Reply r = c.send("PUT", "/v1/flights/" + std::to_string(fid) + "/gnss", "BOOM\n");
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_TRUE(is_error(r, 500));
  EXPECT_NE(log.find("500"), std::string::npos) << log;
  EXPECT_NE(log.find("/v1/flights/" + std::to_string(fid) + "/gnss"), std::string::npos) << log;
  EXPECT_NE(log.find("validator broke"), std::string::npos) << log;
}

TEST_F(HttpHardening, ANumberBeyondDoubleRangeIs400NamingTheField) {
  Client c(port, crew);
  const Reply r = post_raw(c, "/v1/campaigns",
                           R"({"name":"x","imu":{"model":"m","serial":"s"},"lever_arm_m":[0,1e999,0]})");
  EXPECT_TRUE(is_error(r, 400));
  EXPECT_EQ(r.field(), "lever_arm_m[1]");
  const Reply neg = post_raw(c, "/v1/campaigns", R"({"imu":{"model":"m","serial":-1e999}})");
  EXPECT_TRUE(is_error(neg, 400));
  EXPECT_EQ(neg.field(), "imu.serial");
}

TEST_F(HttpHardening, NulInAStoredStringIs400NamingTheField) {
  Client c(port, crew);
  const std::int64_t campaigns = scalar("SELECT count(*) FROM campaigns");
  std::string name = campaign_body().dump();
  name.replace(name.find("survey"), 6, "sur\\u0000vey");
  Reply r = post_raw(c, "/v1/campaigns", name);
  EXPECT_TRUE(is_error(r, 400));
  EXPECT_EQ(r.field(), "name");
  std::string serial = campaign_body().dump();
  serial.replace(serial.find("\"S1\""), 4, "\"S1\\u0000x\"");
  r = post_raw(c, "/v1/campaigns", serial);
  EXPECT_TRUE(is_error(r, 400));
  EXPECT_EQ(r.field(), "imu.serial");
  EXPECT_EQ(scalar("SELECT count(*) FROM campaigns"), campaigns);

  // The organization of a token: "org-a\0evil" must not become a token of org-a.
  Client a(port, admin);
  const std::int64_t tokens = scalar("SELECT count(*) FROM tokens");
  r = post_raw(a, "/v1/tokens", R"({"role":"viewer","org":"org-a\u0000evil"})");
  EXPECT_TRUE(is_error(r, 400));
  EXPECT_EQ(r.field(), "org");
  r = post_raw(a, "/v1/tokens", R"({"role":"viewer","label":"x\u0000"})");
  EXPECT_TRUE(is_error(r, 400));
  EXPECT_EQ(r.field(), "label");
  EXPECT_EQ(scalar("SELECT count(*) FROM tokens"), tokens);
}

TEST_F(HttpHardening, NamesBeyondTheirLimitAre400NamingTheField) {
  Client c(port, crew);
  json k = campaign_body();
  k["name"] = std::string(kNameLimit, 'n');
  EXPECT_EQ(c.post("/v1/campaigns", k).status, 201);  // at the limit
  k["name"] = std::string(kNameLimit + 1, 'n');
  Reply r = c.post("/v1/campaigns", k);
  EXPECT_TRUE(is_error(r, 400));
  EXPECT_EQ(r.field(), "name");
  k = campaign_body();
  k["imu"]["model"] = std::string(kNameLimit + 1, 'm');
  r = c.post("/v1/campaigns", k);
  EXPECT_TRUE(is_error(r, 400));
  EXPECT_EQ(r.field(), "imu.model");
  const std::int64_t cid = make_campaign(c);
  r = c.post("/v1/campaigns/" + std::to_string(cid) + "/flights",
             {{"name", std::string(kNameLimit + 1, 'f')}, {"date", "2024-06-01"}, {"reference", json::array()}});
  EXPECT_TRUE(is_error(r, 400));
  EXPECT_EQ(r.field(), "name");

  Client a(port, admin);
  r = a.post("/v1/tokens", {{"role", "viewer"}, {"org", std::string(kNameLimit + 1, 'o')}});
  EXPECT_TRUE(is_error(r, 400));
  EXPECT_EQ(r.field(), "org");
  r = a.post("/v1/tokens", {{"role", "viewer"}, {"label", std::string(kNameLimit + 1, 'l')}});
  EXPECT_TRUE(is_error(r, 400));
  EXPECT_EQ(r.field(), "label");
}

TEST_F(HttpHardening, DuplicateKeysAre400NamingTheKey) {
  Client c(port, crew);
  const std::int64_t before = scalar("SELECT count(*) FROM campaigns");
  Reply r = post_raw(c, "/v1/campaigns",
                     R"({"name":"a","imu":{"model":"m","serial":"s"},"lever_arm_m":[0,0,0],"name":"b"})");
  EXPECT_TRUE(is_error(r, 400));
  EXPECT_EQ(r.field(), "name");
  EXPECT_NE(r.body.find("duplicate"), std::string::npos) << r.body;
  r = post_raw(c, "/v1/campaigns",
               R"({"name":"a","imu":{"model":"m","serial":"s","serial":"t"},"lever_arm_m":[0,0,0]})");
  EXPECT_TRUE(is_error(r, 400));
  EXPECT_EQ(r.field(), "imu.serial");
  EXPECT_EQ(scalar("SELECT count(*) FROM campaigns"), before);
  // The same key in two different objects is no duplicate.
  r = post_raw(c, "/v1/campaigns", R"({"name":"a","imu":{"model":"m","serial":"s","name":"x"},"lever_arm_m":[0,0,0]})");
  EXPECT_EQ(r.field(), "imu.name") << r.body;  // refused as unknown, not as duplicate
  EXPECT_EQ(r.body.find("duplicate"), std::string::npos) << r.body;
}

TEST_F(HttpHardening, CancelOfAFinishedJobIs409) {
  Client c(port, crew);
  const std::int64_t fid = make_flight(c, make_campaign(c));
  db::JobSpec spec;
  spec.flight_id = fid;
  spec.org = "org-a";
  spec.config_json = "{}";
  db::JobQueue q(*pool);
  for (const char* finished : {"succeeded", "failed", "cancelled"}) {
    const std::int64_t jid = q.enqueue(spec);
    {
      auto k = pool->acquire();
      k->exec("UPDATE jobs SET state = $1, finished_at = now() WHERE id = $2",
              db::Params().text(finished).int64(jid));
    }
    const Reply r = c.send("POST", "/v1/jobs/" + std::to_string(jid) + "/cancel");
    EXPECT_TRUE(is_error(r, 409)) << finished;
    EXPECT_EQ(r.code(), "job_finished");
    EXPECT_EQ(c.get("/v1/jobs/" + std::to_string(jid)).json().value("state", ""), finished);
  }
  // A queued job is still cancelled (202), and a second cancel is then 409.
  const std::int64_t jid = q.enqueue(spec);
  EXPECT_EQ(c.send("POST", "/v1/jobs/" + std::to_string(jid) + "/cancel").status, 202);
  EXPECT_TRUE(is_error(c.send("POST", "/v1/jobs/" + std::to_string(jid) + "/cancel"), 409));
}

TEST_F(HttpHardening, AJobErrorQuotingRawBytesIsStoredAndServed) {
  Client c(port, crew);
  const std::int64_t fid = make_flight(c, make_campaign(c));
  db::JobSpec spec;
  spec.flight_id = fid;
  spec.org = "org-a";
  spec.config_json = "{}";
  db::JobQueue q(*pool);
  const std::int64_t jid = q.enqueue(spec);
  std::optional<db::ClaimedJob> job = q.claim("test");
  ASSERT_TRUE(job);
  ASSERT_EQ(job->fence.job_id, jid);
  // A UTF-8 database refuses \xff (22021) and libpq cuts at NUL: the job could not be failed.
  const char stage[] = "stage \xff\0 x";
  EXPECT_EQ(q.heartbeat(job->fence, 0.5, std::string(stage, sizeof stage - 1)), db::Heartbeat::Ok);
  const char raw[] = "imu.csv:3: 20 \xC2\xB0" "C, not a number: '\xff\xfe\0tail'";  // a valid "°" stays
  const std::string message(raw, sizeof raw - 1);
  EXPECT_EQ(q.fail(job->fence, message, false), db::JobState::Failed);
  const Reply r = c.get("/v1/jobs/" + std::to_string(jid));
  ASSERT_EQ(r.status, 200) << r.body;
  const json j = r.json();
  EXPECT_EQ(j.value("state", ""), "failed");
  EXPECT_EQ(j.value("error", ""), "imu.csv:3: 20 \xC2\xB0" "C, not a number: '\xEF\xBF\xBD\xEF\xBF\xBD\xEF\xBF\xBDtail'");
}

// A GNSS CSV export with its own column names and separator is validated at
// upload with the flight's layout (issue 12), and refused without it,
// saying what the file is.
TEST_F(HttpHardening, AGnssExportIsValidatedWithItsFlightsLayout) {
  Client c(port, crew);
  const std::int64_t cid = make_campaign(c);
  const json layout = {{"columns", {{"time_s", "GPSTime"}, {"lat_deg", "Latitude"}, {"lon_deg", "Longitude"}, {"h_m", "H-Ell"}}},
                       {"delimiter", ";"}};
  Reply made = c.post("/v1/campaigns/" + std::to_string(cid) + "/flights",
                      {{"name", "F1"}, {"date", "2024-06-01"}, {"gnss", layout}});
  ASSERT_EQ(made.status, 201) << made.body;
  const std::string mapped = "/v1/flights/" + std::to_string(made.json().value("id", std::int64_t{0}));
  const std::string plain = "/v1/flights/" + std::to_string(make_flight(c, cid));
  const std::string export_text =
      "GPSTime;Latitude;Longitude;H-Ell\n"
      "345600;50.1;8.6;300.0\n"
      "345601;50.1001;8.6;300.5\n";
  Reply r = c.send("PUT", mapped + "/gnss", export_text);
  EXPECT_EQ(r.status / 100, 2) << r.body;
  EXPECT_EQ(c.get(mapped + "/gnss").json()["complete"]["total_bytes"], export_text.size());
  r = c.send("PUT", plain + "/gnss", export_text);
  EXPECT_TRUE(is_error(r, 422));
  EXPECT_NE(r.body.find("not a GNSS file of a known format"), std::string::npos) << r.body;
  EXPECT_NE(r.body.find("';'-separated"), std::string::npos) << r.body;
  // The layout is the reader's: a file without a mapped column is refused naming where the name came from.
  r = c.send("PUT", mapped + "/gnss", "GPSTime;Latitude;Longitude;Height\n345600;50.1;8.6;300\n");
  EXPECT_TRUE(is_error(r, 422));
  EXPECT_NE(r.body.find("'H-Ell'"), std::string::npos) << r.body;
}

STRAPGRAV_PG_TEST_MAIN()
