// Database failures told in our own words (issue 13, defect 5): two
// simultaneous PUTs of one file, a request after the service's connections
// were lost, a query on a connection the server dropped. The answer names
// no constraint, statement or libpq text; the log line keeps the statement
// name and SQLSTATE, never the query text or its values.
#include <signal.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "api/crypto.hpp"
#include "api/service.hpp"
#include "db/connection.hpp"
#include "db/pool.hpp"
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

/// Texts of the database's own that must never reach a response body.
const char* const kServerTexts[] = {"uploads_one_partial", "duplicate key", "Key (", "DETAIL", "INSERT",
                                    "SELECT", "UPDATE", "DELETE", "$1", "SQLSTATE", "FATAL",
                                    "server closed", "terminating connection", "connection to server",
                                    "not currently accepting", ".s.PGSQL", "socket"};
/// Texts that must never reach the log: query text and values (why a connect
/// failed, in libpq's last words, may: it names neither).
const char* const kQueryTexts[] = {"uploads_one_partial", "Key (", "DETAIL", "INSERT INTO", "SELECT ",
                                   "FROM uploads", "$1", "terminating connection"};

/// Waits (event-driven, generous limit for a loaded 2-core machine) until `cond` holds.
template <class Cond>
bool eventually(Cond cond, std::chrono::milliseconds limit = 30s) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!cond()) {
    if (std::chrono::steady_clock::now() - t0 > limit) return false;
    std::this_thread::sleep_for(20ms);
  }
  return true;
}

void expect_no_server_text(const std::string& body) {
  for (const char* t : kServerTexts) EXPECT_EQ(body.find(t), std::string::npos) << "'" << t << "' in " << body;
}

void expect_no_query_text(const std::string& log) {
  for (const char* t : kQueryTexts) EXPECT_EQ(log.find(t), std::string::npos) << "'" << t << "' in the log:\n" << log;
}

class DbFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    svc = std::make_unique<strapgrav::testing::InProcessService>(api::Validators{});
    crew = svc->token(api::Role::Crew, "org", "crew");
  }
  void TearDown() override {
    svc.reset();
    server::set_log_quiet(true);
  }
  std::int64_t make_flight(Client& c) {
    Reply k = c.post("/v1/campaigns", {{"name", "survey"}, {"imu", {{"model", "m"}, {"serial", "s"}}},
                                       {"lever_arm_m", {0.0, 0.0, 0.0}}});
    EXPECT_EQ(k.status, 201) << k.body;
    Reply f = c.post("/v1/campaigns/" + std::to_string(k.json().value("id", 0)) + "/flights",
                     {{"name", "F1"}, {"date", "2024-06-01"}, {"reference", json::array()}});
    EXPECT_EQ(f.status, 201) << f.body;
    return f.json().value("id", std::int64_t{0});
  }
  /// A connection of the test's own to the service database.
  static std::unique_ptr<db::Connection> connect() { return std::make_unique<db::Connection>(PgEnvironment::conninfo()); }

  std::unique_ptr<strapgrav::testing::InProcessService> svc;
  std::string crew;
};

}  // namespace

// Two PUTs of one flight's IMU file at the same moment: the second's partial
// upload collides in the unique index with the first's. The test holds the
// first one's row in an open transaction, so that the service's INSERT waits
// on it exactly as a concurrent PUT's would, then lets it commit.
TEST_F(DbFaults, TwoSimultaneousPutsOfOneFileAre409InOurWords) {
  Client c(svc->port, crew);
  const std::int64_t fid = make_flight(c);
  auto first = connect();
  db::Transaction tx(*first);
  first->exec("INSERT INTO uploads (flight_id, kind, state, total_bytes) VALUES ($1, 'imu', 'partial', 100)",
              db::Params().int64(fid));
  server::set_log_quiet(false);  // the 409's log line is at info level
  ::testing::internal::CaptureStderr();
  Reply second;
  std::thread put([&] { second = Client(svc->port, crew).send("PUT", "/v1/flights/" + std::to_string(fid) + "/imu", "time_s\n1\n"); });
  auto watcher = connect();
  const bool waiting = eventually([&] {
    return watcher->exec("SELECT count(*) FROM pg_stat_activity WHERE wait_event_type = 'Lock'"
                         " AND query LIKE 'INSERT INTO uploads%'").int64(0, 0) == 1;
  });
  tx.commit();  // the first upload is now in progress: the second's INSERT fails
  put.join();
  const std::string log = ::testing::internal::GetCapturedStderr();
  ASSERT_TRUE(waiting) << "the second PUT never waited on the first's row";
  EXPECT_EQ(second.status, 409) << second.body;
  EXPECT_EQ(second.code(), "conflict");
  const std::string message = second.json()["error"].value("message", "");
  EXPECT_EQ(message.rfind("upload already in progress for flight " + std::to_string(fid) + " (imu file)", 0), 0u) << message;
  expect_no_server_text(second.body);
  // The log keeps the statement name and the SQLSTATE, never its text or values.
  EXPECT_NE(log.find("409 PUT /v1/flights/" + std::to_string(fid) + "/imu"), std::string::npos) << log;
  EXPECT_NE(log.find("insert uploads"), std::string::npos) << log;
  EXPECT_NE(log.find("SQLSTATE 23505"), std::string::npos) << log;
  expect_no_query_text(log);
}

// A PUT overtaken mid-body by a second PUT of the same file (which restarts
// the file and so removes the first one's rows): the first is 409 in our
// words, the second's file is complete with its SHA-256.
TEST_F(DbFaults, APutOvertakenByAnotherIs409AndTheLaterFileIsComplete) {
  Client c(svc->port, crew);
  const std::int64_t fid = make_flight(c);
  const std::string path = "/v1/flights/" + std::to_string(fid) + "/imu";
  const std::string body_a(3u << 20, 'a');
  auto a = Client::raw(svc->port);
  const std::string head = "PUT " + path + " HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + crew +
                           "\r\nContent-Length: " + std::to_string(body_a.size()) + "\r\n\r\n";
  boost::asio::write(a.socket(), boost::asio::buffer(head));
  boost::asio::write(a.socket(), boost::asio::buffer(body_a.data(), (3u << 20) / 2));
  auto watcher = connect();
  ASSERT_TRUE(eventually([&] {
    return watcher->exec("SELECT coalesce(max(received_bytes), 0) FROM uploads WHERE state = 'partial' AND flight_id = $1",
                         db::Params().int64(fid)).int64(0, 0) >= (1 << 20);
  })) << "the first PUT's first chunk was never stored";
  const std::string body_b = "time_s\n1\n2\n";
  Reply b = c.send("PUT", path, body_b);
  EXPECT_EQ(b.status, 201) << b.body;
  boost::system::error_code ec;
  boost::asio::write(a.socket(), boost::asio::buffer(body_a.data() + (3u << 20) / 2, body_a.size() - (3u << 20) / 2), ec);
  Reply ra = Client::read_reply(a);
  EXPECT_EQ(ra.status, 409) << ra.body;
  EXPECT_EQ(ra.json()["error"].value("message", "").rfind("upload already in progress for flight " + std::to_string(fid), 0), 0u)
      << ra.body;
  expect_no_server_text(ra.body);
  const json state = c.get(path).json();
  EXPECT_EQ(state["complete"]["sha256"], api::sha256_hex(body_b)) << state.dump();
  EXPECT_EQ(state["complete"]["total_bytes"], body_b.size()) << state.dump();
}

// The service's connections are cut (pg_terminate_backend) while the
// database refuses new ones (ALLOW_CONNECTIONS false): a request is 503
// "database unavailable" with Retry-After and without libpq's text; once the
// database takes connections again the pool reconnects by itself.
TEST_F(DbFaults, ARequestAfterTheConnectionIsLostIs503WithoutLibpqText) {
  Client c(svc->port, crew);
  ASSERT_EQ(c.get("/v1/campaigns").status, 200);  // token cached, a pooled connection open
  db::Connection admin(db::EmbeddedPostgres::conninfo_for(PgEnvironment::dir(), "postgres"));
  admin.exec("ALTER DATABASE strapgrav ALLOW_CONNECTIONS false");
  admin.exec("SELECT pg_terminate_backend(pid) FROM pg_stat_activity WHERE datname = 'strapgrav'");
  ASSERT_TRUE(eventually([&] {
    return admin.exec("SELECT count(*) FROM pg_stat_activity WHERE datname = 'strapgrav'").int64(0, 0) == 0;
  }));
  ::testing::internal::CaptureStderr();
  const Reply r = c.get("/v1/campaigns");
  const std::string log = ::testing::internal::GetCapturedStderr();
  admin.exec("ALTER DATABASE strapgrav ALLOW_CONNECTIONS true");
  EXPECT_EQ(r.status, 503) << r.body;
  EXPECT_EQ(r.code(), "unavailable");
  EXPECT_EQ(r.json()["error"].value("message", ""), "database unavailable; try again shortly");
  EXPECT_EQ(r.headers.count("retry-after"), 1u);
  expect_no_server_text(r.body);
  EXPECT_NE(log.find("503 GET /v1/campaigns"), std::string::npos) << log;
  EXPECT_NE(log.find("database: connect: cannot connect to the server (SQLSTATE 08001)"), std::string::npos) << log;
  expect_no_query_text(log);
  // Back without a restart of the service (the pool's backoff is at most 1 s).
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(eventually([&] { return c.get("/v1/campaigns").status == 200; }, 20s));
  std::cout << "[ measure ] pool reconnected "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
            << " s after the database took connections again\n";
}

// A query on a connection whose backend the server ended: connection-class
// SQLSTATE (libpq's own "server closed the connection" has none: 08006),
// no libpq text in what(), 503 as a response, and the pool does not lend
// the connection again.
TEST_F(DbFaults, AQueryOnADroppedConnectionIsConnectionLostAndNotReused) {
  db::Pool pool(PgEnvironment::conninfo(), 2);
  std::int64_t pid = 0;
  {
    auto h = pool.acquire();
    pid = h->exec("SELECT pg_backend_pid()").int64(0, 0);
    auto killer = connect();
    killer->exec("SELECT pg_terminate_backend($1)", db::Params().int64(pid));
    ASSERT_TRUE(eventually([&] {
      return killer->exec("SELECT count(*) FROM pg_stat_activity WHERE pid = $1", db::Params().int64(pid)).int64(0, 0) == 0;
    }));
    try {
      h->exec("SELECT id FROM uploads WHERE flight_id = $1", db::Params().int64(424242));
      FAIL() << "a query on a dropped connection succeeded";
    } catch (const db::DbError& e) {
      EXPECT_TRUE(e.connection_lost()) << e.what() << " " << e.sqlstate();
      EXPECT_EQ(e.statement(), "select uploads");
      const std::string what = e.what();
      for (const char* t : {"server closed", "terminating", "FATAL", "424242", "WHERE"})
        EXPECT_EQ(what.find(t), std::string::npos) << what;
      const api::Response r = api::database_error_response(e);
      EXPECT_EQ(r.status, 503);
      expect_no_server_text(r.body);
    }
  }
  auto again = pool.acquire();
  EXPECT_NE(again->exec("SELECT pg_backend_pid()").int64(0, 0), pid);
}

int main(int argc, char** argv) {
  ::signal(SIGPIPE, SIG_IGN);  // a raw client writing to a closed connection
  ::testing::InitGoogleTest(&argc, argv);
  ::testing::AddGlobalTestEnvironment(new strapgrav::testing::PgEnvironment);
  return RUN_ALL_TESTS();
}
