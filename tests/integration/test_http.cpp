// The HTTP API end to end on loopback: the Beast server and the worker pool
// in-process, on a real PostgreSQL started by the launcher (the fixture:
// http_fixture.hpp): access control, request validation, limits, jobs and
// their results, connections. Uploads: test_http_uploads.cpp.
#include "tests/integration/http_fixture.hpp"

using namespace strapgrav;
using namespace std::chrono_literals;
using nlohmann::json;
using strapgrav::testing::Client;
using strapgrav::testing::Http;
using strapgrav::testing::PgEnvironment;
using strapgrav::testing::Reply;
using strapgrav::testing::kUploadLimit;
using strapgrav::testing::pseudo_random;

TEST_F(Http, HealthzNeedsNoToken) {
  Client c(port);
  Reply r = c.get("/healthz");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.json(), json({{"status", "ok"}, {"db", "ok"}}));
  EXPECT_EQ(c.get("/nowhere").status, 404);
  EXPECT_EQ(c.send("DELETE", "/healthz").status, 405);
}

TEST_F(Http, EveryRouteChecksTokenRoleAndOrganization) {
  Client a(port, crew_a);
  std::int64_t cid = make_campaign(a);
  std::int64_t fid = make_flight(a, cid);
  ASSERT_EQ(upload(a, fid, "imu", "time_s,dvx\n1,2\n").status, 201);
  ASSERT_EQ(upload(a, fid, "gnss", "time_s,lat\n1,2\n").status, 201);
  Reply cal = a.post("/v1/calibrations", {{"method", "thermal"}, {"imu_serial", "S1"}, {"document", {{"version", 1}}}});
  ASSERT_EQ(cal.status, 201) << cal.body;
  Reply job = a.post("/v1/flights/" + std::to_string(fid) + "/jobs", {{"config", {{"test_duration_s", 0.05}}}});
  ASSERT_EQ(job.status, 202) << job.body;
  std::int64_t jid = job.json()["job_id"];
  ASSERT_EQ(wait_job(a, jid, "succeeded").value("state", ""), "succeeded");

  auto target = [&](std::string p) {
    auto put = [&](const std::string& key, std::int64_t v) {
      auto pos = p.find(key);
      if (pos != std::string::npos) p.replace(pos, key.size(), std::to_string(v));
    };
    put("{cid}", cid);
    put("{fid}", fid);
    put("{jid}", jid);
    put("{kid}", cal.json()["id"]);
    return p;
  };
  int checked = 0;
  for (const api::Route& r : service->router().routes()) {
    if (r.access == api::Access::Public) continue;
    const std::string t = target(r.pattern);
    const std::string body = r.body == api::BodyKind::Json ? "{}" : "";
    Client anon(port);
    SCOPED_TRACE(r.method + " " + t);
    Reply none = anon.send(r.method, t, body);
    EXPECT_EQ(none.status, 401);
    EXPECT_EQ(none.code(), "unauthorized");
    EXPECT_EQ(anon.send(r.method, t, body, {}, std::string("sgt_wrong")).status, 401);
    EXPECT_EQ(anon.send(r.method, t, body, {{"Authorization", "Basic eDp5"}}, std::string()).status, 401);
    if (r.access != api::Access::Read) {
      EXPECT_EQ(anon.send(r.method, t, body, {}, viewer_a).status, 403);
    }
    if (r.access == api::Access::Admin) {
      EXPECT_EQ(anon.send(r.method, t, body, {}, crew_a).status, 403);
    }
    if (r.pattern.find('{') != std::string::npos && r.access != api::Access::Admin) {
      // Another organization's token: the resource does not exist for it.
      // (Admin routes are not scoped by organization: a non-admin gets 403 above.)
      const std::string& other = r.access == api::Access::Read ? viewer_b : crew_b;
      Reply foreign = anon.send(r.method, t, body, {}, other);
      EXPECT_EQ(foreign.status, 404) << foreign.body;
      if (r.method == "GET") {
        Reply own = anon.send(r.method, t, body, {}, viewer_a);
        EXPECT_EQ(own.status, 200) << own.body;
        Reply adm = anon.send(r.method, t, body, {}, admin);
        EXPECT_EQ(adm.status, 200) << adm.body;
      }
    }
    ++checked;
  }
  EXPECT_GE(checked, 20);
  // Listing shows only the caller's organization (admins see all).
  Client b(port, crew_b);
  EXPECT_TRUE(b.get("/v1/campaigns").json()["campaigns"].empty() ||
              b.get("/v1/campaigns").json()["campaigns"][0]["org"] == "org-b");
  bool admin_sees_a = false;
  Reply all = Client(port, admin).get("/v1/campaigns");
  ASSERT_EQ(all.status, 200) << all.body;
  const json listed = all.json();
  for (const auto& k : listed["campaigns"])
    admin_sees_a = admin_sees_a || k["id"] == cid;
  EXPECT_TRUE(admin_sees_a) << all.body << " cid " << cid;
  // Admins create tokens through the API too.
  Reply tok = Client(port, admin).post("/v1/tokens", {{"role", "viewer"}, {"org", "org-a"}});
  ASSERT_EQ(tok.status, 201);
  EXPECT_EQ(Client(port, tok.json()["token"]).get("/v1/campaigns/" + std::to_string(cid)).status, 200);
}

TEST_F(Http, MalformedJsonAndUnknownFieldsAre400WithTheFieldNamed) {
  Client a(port, crew_a);
  auto post_raw = [&](const std::string& t, const std::string& body) {
    return a.send("POST", t, body, {{"Content-Type", "application/json"}});
  };
  Reply r = post_raw("/v1/campaigns", "{\"name\": \"x\", ");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(r.field(), "body");
  EXPECT_NE(r.json()["error"]["message"].get<std::string>().find("invalid JSON"), std::string::npos);
  json good = {{"name", "c"}, {"imu", {{"model", "m"}, {"serial", "s"}}}, {"lever_arm_m", {0, 0, 0}}};
  auto with = [&](const std::function<void(json&)>& f) {
    json j = good;
    f(j);
    return a.post("/v1/campaigns", j);
  };
  EXPECT_EQ(with([](json& j) { j["colour"] = "red"; }).field(), "colour");
  EXPECT_EQ(with([](json& j) { j["imu"]["foo"] = 1; }).field(), "imu.foo");
  EXPECT_EQ(with([](json& j) { j["lever_arm_m"] = {1, 2}; }).field(), "lever_arm_m");
  EXPECT_EQ(with([](json& j) { j.erase("name"); }).field(), "name");
  EXPECT_EQ(with([](json& j) { j["imu"]["serial"] = 7; }).field(), "imu.serial");
  EXPECT_EQ(with([](json& j) { j["imu"]["serial"] = 7; }).status, 400);
  EXPECT_EQ(post_raw("/v1/campaigns", "[1,2]").status, 400);
  EXPECT_EQ(post_raw("/v1/campaigns", "").field(), "body");

  std::int64_t cid = make_campaign(a);
  const std::string flights = "/v1/campaigns/" + std::to_string(cid) + "/flights";
  json f = {{"name", "F"}, {"date", "2024-02-29"}, {"reference", {{{"lat_deg", 1}, {"lon_deg", 2}, {"h_m", 3}, {"dg_mgal", 0}}}}};
  EXPECT_EQ(a.post(flights, f).status, 201);
  f["date"] = "2024-13-01";
  EXPECT_EQ(a.post(flights, f).field(), "date");
  f["date"] = "2023-02-29";
  EXPECT_EQ(a.post(flights, f).field(), "date");
  f["date"] = "2024-01-01";
  f["reference"][0]["x"] = 1;
  EXPECT_EQ(a.post(flights, f).field(), "reference[0].x");
  f["reference"][0].erase("x");
  f["reference"][0]["g_mgal"] = 981000;
  EXPECT_EQ(a.post(flights, f).field(), "reference[0].g_mgal");
  f["reference"][0].erase("g_mgal");
  f["reference"][0]["lat_deg"] = 91;
  EXPECT_EQ(a.post(flights, f).field(), "reference[0].lat_deg");

  std::int64_t fid = make_flight(a, cid);
  const std::string jobs = "/v1/flights/" + std::to_string(fid) + "/jobs";
  EXPECT_EQ(a.post(jobs, {{"priority", 1}}).field(), "priority");
  EXPECT_EQ(a.post(jobs, {{"calibration_id", "x"}}).field(), "calibration_id");
  EXPECT_EQ(a.post(jobs, {{"config", 3}}).field(), "config");
  Reply missing = a.post(jobs, json::object());
  EXPECT_EQ(missing.status, 409);
  EXPECT_EQ(missing.code(), "missing_input");
  EXPECT_EQ(a.post("/v1/calibrations", {{"method", "magic"}, {"imu_serial", "s"}, {"document", json::object()}}).field(),
            "method");
}

TEST_F(Http, OversizeBodiesAre413WithoutBeingRead) {
  Client a(port, crew_a);
  std::int64_t fid = make_flight(a, make_campaign(a));
  // JSON route, 50 MiB announced, waiting for 100-continue: refused at once.
  {
    auto s = raw_request("POST /v1/campaigns HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + crew_a +
                         "\r\nContent-Type: application/json\r\nContent-Length: 52428800\r\n"
                         "Expect: 100-continue\r\n\r\n");
    Reply r = Client::read_reply(s);
    EXPECT_EQ(r.status, 413);
    EXPECT_EQ(r.code(), "payload_too_large");
  }
  // Upload of 64 MiB over a 16 MiB limit, body already flowing: 413 after the head.
  {
    const std::string head = "PUT /v1/flights/" + std::to_string(fid) + "/imu HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " +
                             crew_a + "\r\nContent-Length: 67108864\r\n\r\n";
    // The rest of the body is never sent: a reply at all (a server reading
    // the body would time out and close without one) proves it was not read.
    auto s = raw_request(head, std::string(256 * 1024, 'x'));
    Reply r = Client::read_reply(s);
    EXPECT_EQ(r.status, 413) << r.body;
    EXPECT_EQ(r.headers["connection"], "close");
  }
  // Nothing was stored.
  EXPECT_EQ(scalar("SELECT count(*) FROM uploads WHERE flight_id = " + std::to_string(fid)), 0);
  // Without Content-Length an upload is refused (411).
  {
    auto s = raw_request("PUT /v1/flights/" + std::to_string(fid) + "/imu HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " +
                         crew_a + "\r\nTransfer-Encoding: chunked\r\n\r\n");
    EXPECT_EQ(Client::read_reply(s).status, 411);
  }
  // Oversize request head.
  {
    auto s = raw_request("GET /healthz HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(20000, 'a') + "\r\n\r\n");
    EXPECT_EQ(Client::read_reply(s).status, 431);
  }
}

TEST_F(Http, JobRunsAndResultsAreServedAsJsonAndCsv) {
  Client a(port, crew_a);
  std::int64_t cid = make_campaign(a);
  std::int64_t fid = make_flight(a, cid, "2024-03-05");
  const std::string imu = pseudo_random(1 << 20, 5);
  ASSERT_EQ(upload(a, fid, "imu", imu).status, 201);
  ASSERT_EQ(upload(a, fid, "gnss", "time_s\n").status, 201);
  const std::string f = "/v1/flights/" + std::to_string(fid);
  EXPECT_EQ(a.get(f + "/gravity").status, 404);
  // (The stage and progress of a running job are checked on the long job of
  // CancelStopsARunningJobBeforeItsNextHeartbeat: a short job's "integrating"
  // window is a race with the heartbeat.)
  Reply q = a.post(f + "/jobs", {{"config", {{"test_duration_s", 0.3}, {"rows", 40}}}, {"calibration_id", nullptr}});
  ASSERT_EQ(q.status, 202) << q.body;
  std::int64_t jid = q.json()["job_id"];
  json done = wait_job(a, jid, "succeeded");
  ASSERT_EQ(done["state"], "succeeded") << done.dump();
  EXPECT_EQ(done["progress"], 1.0);
  EXPECT_TRUE(done["error"].is_null());

  json g = a.get(f + "/gravity").json();
  EXPECT_EQ(g["job_id"], jid);
  EXPECT_EQ(g["rows"].size(), 40u);
  EXPECT_EQ(g["columns"][4], "line");
  EXPECT_DOUBLE_EQ(g["rows"][3][0].get<double>(), 1001.5);
  EXPECT_EQ(g["rows"][0][4], "L1");
  EXPECT_TRUE(g["rows"][39][4].is_null());
  Reply csv = a.get(f + "/gravity?format=csv");
  EXPECT_EQ(csv.status, 200);
  EXPECT_EQ(csv.headers["content-type"], "text/csv");
  EXPECT_EQ(csv.body.substr(0, csv.body.find('\n')),
            "time_s,lat_deg,lon_deg,h_m,line,dgn_mgal,dge_mgal,dgd_mgal,sdgn_mgal,sdge_mgal,sdgd_mgal");
  EXPECT_NE(csv.body.find("\n1001.5,50.00003,10,1500.25,L1,0.30000000000000004,-0.2,12.53,1,1,0.5\n"), std::string::npos)
      << csv.body.substr(0, 400);
  EXPECT_EQ(std::count(csv.body.begin(), csv.body.end(), '\n'), 41);
  EXPECT_EQ(a.get(f + "/gravity?format=xml").field(), "format");

  json closure = a.get(f + "/closure").json();
  EXPECT_EQ(closure["closure_mgal"], 0.5);
  EXPECT_EQ(closure["imu_bytes"], imu.size());  // the runner read the stored upload
  EXPECT_EQ(a.get(f + "/lines").json()["lines"][0]["id"], "L1");
  json table = a.get("/v1/campaigns/" + std::to_string(cid) + "/closures").json();
  ASSERT_EQ(table["closures"].size(), 1u);
  EXPECT_EQ(table["closures"][0]["day_of_year"], 65);
  EXPECT_EQ(table["closures"][0]["closure_mgal"], 0.5);
  EXPECT_TRUE(table["closures"][0]["closure_thermal_mgal"].is_null());
  EXPECT_EQ(table["closures"][0]["sensor_temp_max_c"], 31.0);
  EXPECT_EQ(table["closures"][0]["job_id"], jid);
  EXPECT_TRUE(table["closures"][0]["thermal_job_id"].is_null());

  // A job with a calibration fills the thermal column; the plain one stays.
  // Its product spans several pages of the streamed download.
  Reply cal = a.post("/v1/calibrations", {{"method", "lut"}, {"imu_serial", "S1"}, {"document", {{"version", 1}}}});
  ASSERT_EQ(cal.status, 201) << cal.body;
  const int big = 9001;
  Reply q2 = a.post(f + "/jobs", {{"config", {{"test_duration_s", 0.05}, {"rows", big}, {"closure_mgal", 0.25}}},
                                  {"calibration_id", cal.json()["id"]}});
  ASSERT_EQ(q2.status, 202) << q2.body;
  std::int64_t jid2 = q2.json()["job_id"];
  ASSERT_EQ(wait_job(a, jid2, "succeeded").value("state", ""), "succeeded");
  table = a.get("/v1/campaigns/" + std::to_string(cid) + "/closures").json();
  ASSERT_EQ(table["closures"].size(), 1u);
  const json& row = table["closures"][0];
  EXPECT_EQ(row["closure_mgal"], 0.5);
  EXPECT_EQ(row["closure_thermal_mgal"], 0.25);
  EXPECT_EQ(row["drift_thermal_mgal_per_h"], 0.5);
  EXPECT_EQ(row["job_id"], jid);
  EXPECT_EQ(row["thermal_job_id"], jid2);
  EXPECT_EQ(row["calibration_id"], cal.json()["id"]);
  EXPECT_EQ(row["calibration_method"], "lut");
  EXPECT_EQ(row["duration_h"], 1.0);
  Reply big_csv = a.get(f + "/gravity?format=csv");
  ASSERT_EQ(big_csv.status, 200);
  EXPECT_EQ(big_csv.headers["transfer-encoding"], "chunked");
  EXPECT_EQ(big_csv.headers["x-job-id"], std::to_string(jid2));
  EXPECT_EQ(std::count(big_csv.body.begin(), big_csv.body.end(), '\n'), big + 1);
  EXPECT_NE(big_csv.body.find("\n5499.5,"), std::string::npos);  // row 8999, third page
  Reply big_json = a.get(f + "/gravity");
  ASSERT_EQ(big_json.status, 200);
  EXPECT_EQ(big_json.headers["transfer-encoding"], "chunked");
  json gj = big_json.json();
  ASSERT_EQ(gj["rows"].size(), static_cast<std::size_t>(big)) << big_json.body.substr(0, 200);
  EXPECT_EQ(gj["job_id"], jid2);
  bool ordered = true;
  for (int i = 0; i < big; ++i) ordered = ordered && gj["rows"][i][0].get<double>() == 1000.0 + i * 0.5;
  EXPECT_TRUE(ordered);
  EXPECT_TRUE(gj["rows"][big - 1][4].is_null());
  EXPECT_EQ(gj["rows"][0][4], "L1");
  // An earlier job's product by ?job=; another job or flight is refused.
  json first_product = a.get(f + "/gravity?job=" + std::to_string(jid)).json();
  EXPECT_EQ(first_product["job_id"], jid);
  EXPECT_EQ(first_product["rows"].size(), 40u);
  EXPECT_EQ(a.get(f + "/gravity?job=999999").status, 404);
  EXPECT_EQ(a.get(f + "/gravity?job=999999").field(), "job");
  EXPECT_EQ(a.get(f + "/gravity?job=abc").status, 404);
  // The connection stays usable after a streamed response (keep-alive).
  EXPECT_EQ(a.get(f + "/closure").json()["closure_mgal"], 0.25);

  json events = a.get("/v1/jobs/" + std::to_string(jid) + "/events").json()["events"];
  ASSERT_GE(events.size(), 3u);
  EXPECT_EQ(events[0]["kind"], "queued");
  EXPECT_EQ(events[1]["kind"], "claimed");
  EXPECT_EQ(events.back()["kind"], "succeeded");
  EXPECT_EQ(a.get(f + "/jobs").json()["jobs"][1]["job_id"], jid);
  EXPECT_EQ(a.get(f).json()["latest_result_job_id"], jid2);
}

// A cancel does not wait for the heartbeat (5 s): NOTIFY pokes it. Waited
// for with a generous limit; the latency is then read from the database's
// timestamps (the cancel request's event, the job's finished_at), so that
// only the service's own path is measured, not the test's polling.
TEST_F(Http, CancelStopsARunningJobBeforeItsNextHeartbeat) {
  Client a(port, crew_a);
  std::int64_t fid = make_flight(a, make_campaign(a));
  ASSERT_EQ(upload(a, fid, "imu", "time_s\n").status, 201);
  ASSERT_EQ(upload(a, fid, "gnss", "time_s\n").status, 201);
  Reply q = a.post("/v1/flights/" + std::to_string(fid) + "/jobs", {{"config", {{"test_duration_s", 600}}}});
  ASSERT_EQ(q.status, 202);
  std::int64_t jid = q.json()["job_id"];
  const std::string job = "/v1/jobs/" + std::to_string(jid);
  // The stage is written when it starts, progress with that write or the next heartbeat.
  json mid;
  EXPECT_TRUE(wait_until([&] {
    mid = a.get(job).json();
    return mid["state"] == "running" && mid["stage"] == "integrating" && mid["progress"].get<double>() > 0;
  })) << mid.dump();
  EXPECT_LT(mid["progress"].get<double>(), 1.0);
  Client viewer(port, viewer_a);
  EXPECT_EQ(viewer.send("POST", job + "/cancel").status, 403);
  // Polls are answered from a copy at most 0.2 s old, but a cancel through
  // the service is seen by the very next poll; other organizations still get 404.
  EXPECT_FALSE(a.get(job).json()["cancel_requested"].get<bool>());
  EXPECT_EQ(Client(port, viewer_b).get(job).status, 404);
  EXPECT_EQ(Client(port, "sgt_wrong").get(job).status, 401);
  Reply c = a.send("POST", job + "/cancel");
  EXPECT_EQ(c.status, 202);
  EXPECT_TRUE(a.get(job).json()["cancel_requested"].get<bool>());
  EXPECT_EQ(Client(port, viewer_b).get(job).status, 404);
  json j = wait_job(a, jid, "cancelled");
  EXPECT_EQ(j["state"], "cancelled");
  const std::string id = std::to_string(jid);
  const double took = db_seconds("SELECT finished_at FROM jobs WHERE id = " + id,
                                 "SELECT at FROM job_events WHERE kind = 'cancel' AND job_id = " + id);
  std::cout << "[ measure ] cancel of a running job took " << took << " s (database clock; heartbeat period 5 s)\n";
  EXPECT_GE(took, 0.0);
  EXPECT_LT(took, 5.0);  // less than a heartbeat period: the poke, not the periodic heartbeat
  EXPECT_EQ(scalar("SELECT count(*) FROM result_sets WHERE job_id = " + id), 0);
  // A queued job is cancelled at once.
  Reply q2 = a.post("/v1/flights/" + std::to_string(fid) + "/jobs", {{"config", {{"test_duration_s", 60}}}});
  Reply q3 = a.post("/v1/flights/" + std::to_string(fid) + "/jobs", {{"config", {{"test_duration_s", 60}}}});
  Reply q4 = a.post("/v1/flights/" + std::to_string(fid) + "/jobs", {{"config", {{"test_duration_s", 60}}}});
  for (const Reply* r : {&q2, &q3, &q4}) a.send("POST", "/v1/jobs/" + std::to_string(r->json()["job_id"].get<std::int64_t>()) + "/cancel");
  for (const Reply* r : {&q2, &q3, &q4})
    EXPECT_EQ(wait_job(a, r->json()["job_id"], "cancelled")["state"], "cancelled");
}

TEST_F(Http, KeepAliveAndHead) {
  Client a(port, viewer_a);
  for (int i = 0; i < 5; ++i) {
    Reply r = a.get("/healthz");
    EXPECT_EQ(r.status, 200);
    EXPECT_NE(r.headers["connection"], "close");
  }
  Reply h = a.send("HEAD", "/healthz");
  EXPECT_EQ(h.status, 200);
  EXPECT_TRUE(h.body.empty());
}

TEST_F(Http, ConnectionCapAndGracefulStop) {
  Client a(port, crew_a);
  std::int64_t fid = make_flight(a, make_campaign(a));
  server::HttpOptions h;
  h.port = 0;
  h.max_connections = 3;
  h.drain_timeout = 120s;  // far beyond the bound below: stop must end with the last request, not the time-out
  server::HttpServer small(*service, h);
  small.start();
  const unsigned short p = small.port();
  Client keep1(p), keep2(p);
  ASSERT_EQ(keep1.get("/healthz").status, 200);
  ASSERT_EQ(keep2.get("/healthz").status, 200);
  // A request in flight: an upload whose body is half sent.
  const std::string data = pseudo_random(2 << 20, 9);
  auto up = Client::raw(p);
  const std::string head = "PUT /v1/flights/" + std::to_string(fid) + "/imu HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " +
                           crew_a + "\r\nContent-Length: " + std::to_string(data.size()) + "\r\n\r\n";
  boost::asio::write(up.socket(), boost::asio::buffer(head + data.substr(0, data.size() / 2)));
  wait_until([&] { return small.connections() >= 3; });
  ASSERT_EQ(small.connections(), 3u);
  {
    auto s = Client::raw(p);
    Reply busy = Client::read_reply(s);
    EXPECT_EQ(busy.status, 503);
    EXPECT_EQ(busy.code(), "unavailable");
  }
  auto t0 = std::chrono::steady_clock::now();
  std::thread stopper([&] { small.stop(); });
  // Idle keep-alive connections are gone, the upload is still being served.
  wait_until([&] { return small.connections() <= 1; });
  EXPECT_EQ(small.connections(), 1u);
  boost::asio::write(up.socket(), boost::asio::buffer(data.substr(data.size() / 2)));
  Reply r = Client::read_reply(up);
  EXPECT_EQ(r.status, 201) << r.body;
  EXPECT_EQ(r.headers["connection"], "close");
  EXPECT_EQ(r.json()["sha256"], api::sha256_hex(data));
  stopper.join();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 60s);
  EXPECT_EQ(small.connections(), 0u);
  EXPECT_THROW(Client(p).get("/healthz"), std::exception);
}

STRAPGRAV_PG_TEST_MAIN()
