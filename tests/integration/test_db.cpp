// The libpq layer, pool, migrations and the embedded launcher against a real
// PostgreSQL started by the launcher itself.
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <iostream>
#include <sstream>
#include <iterator>
#include <thread>

#include "db/catalog.hpp"
#include "db/connection.hpp"
#include "db/embedded_postgres.hpp"
#include "db/migrations.hpp"
#include "db/pool.hpp"
#include "db/uploads.hpp"
#include "tests/integration/pg_fixture.hpp"

using namespace strapgrav;
using strapgrav::testing::PgEnvironment;

TEST(Db, MigrationsAreVersionedAndIdempotent) {
  db::Connection c(PgEnvironment::conninfo());
  EXPECT_EQ(db::schema_version(c), db::migrations().back().version);
  EXPECT_EQ(db::migrate(c), 0);
  db::Result r = c.exec("SELECT count(*) FROM schema_migrations");
  EXPECT_EQ(r.int64(0, 0), static_cast<std::int64_t>(db::migrations().size()));
}

TEST(Db, ParamsResultsAndErrors) {
  db::Connection c(PgEnvironment::conninfo());
  db::Result r = c.exec("SELECT $1::bigint + 1, $2::float8 * 2, $3::text, $4::text IS NULL, $5::bool",
                        db::Params().int64(41).real(0.25).text("ä'\"x").null().boolean(true));
  EXPECT_EQ(r.int64(0, 0), 42);
  EXPECT_DOUBLE_EQ(r.real(0, 1), 0.5);
  EXPECT_EQ(r.text(0, 2), "ä'\"x");
  EXPECT_TRUE(r.boolean(0, 3));
  EXPECT_TRUE(r.boolean(0, 4));
  try {
    c.exec("SELECT * FROM no_such_table");
    FAIL() << "no error";
  } catch (const db::DbError& e) {
    EXPECT_EQ(e.sqlstate(), "42P01");
    EXPECT_NE(std::string(e.what()).find("no_such_table"), std::string::npos);
  }
  EXPECT_TRUE(c.idle_ok());
}

TEST(Db, BinaryRoundTripAndCopyIn) {
  db::Connection c(PgEnvironment::conninfo());
  c.exec("CREATE TEMP TABLE t (k integer, v text, b bytea)");
  std::string blob(1 << 20, '\0');
  for (std::size_t i = 0; i < blob.size(); ++i) blob[i] = static_cast<char>(i * 7 + 3);
  c.exec("INSERT INTO t VALUES (0, 'blob', $1)", db::Params().binary(blob.data(), blob.size()));
  db::Result b = c.exec_binary("SELECT b FROM t WHERE k = 0", db::Params());
  EXPECT_EQ(b.view(0, 0), blob);
  {
    db::CopyIn copy(c, "COPY t (k, v) FROM STDIN");
    for (int i = 1; i <= 1000; ++i)
      copy.write(std::to_string(i) + "\t" + db::copy_escape("row\t" + std::to_string(i)) + "\n");
    EXPECT_EQ(copy.finish(), 1000);
  }
  db::Result r = c.exec("SELECT count(*), max(v) FILTER (WHERE k = 7) FROM t WHERE k > 0");
  EXPECT_EQ(r.int64(0, 0), 1000);
  EXPECT_EQ(r.text(0, 1), "row\t7");
  {
    // An abandoned COPY is aborted and leaves the connection usable.
    db::CopyIn copy(c, "COPY t (k, v) FROM STDIN");
    copy.write("5000\tx\n");
  }
  EXPECT_EQ(c.exec("SELECT count(*) FROM t WHERE k = 5000").int64(0, 0), 0);
  {
    db::CopyIn copy(c, "COPY t (k, v) FROM STDIN");
    copy.write("not-a-number\tx\n");
    EXPECT_THROW(copy.finish(), db::DbError);
  }
  EXPECT_TRUE(c.idle_ok());
}

TEST(Db, TransactionRollsBackUnlessCommitted) {
  db::Connection c(PgEnvironment::conninfo());
  c.exec("CREATE TEMP TABLE tx (k integer)");
  {
    db::Transaction tx(c);
    c.exec("INSERT INTO tx VALUES (1)");
  }
  {
    db::Transaction tx(c);
    c.exec("INSERT INTO tx VALUES (2)");
    tx.commit();
  }
  EXPECT_EQ(c.exec("SELECT string_agg(k::text, ',') FROM tx").text(0, 0), "2");
}

TEST(Db, PoolIsBoundedAndDiscardsBrokenConnections) {
  db::Pool pool(PgEnvironment::conninfo(), 2, std::chrono::milliseconds(200));
  {
    auto a = pool.acquire();
    auto b = pool.acquire();
    EXPECT_EQ(pool.open_count(), 2u);
    try {
      auto c = pool.acquire();
      FAIL() << "pool not bounded";
    } catch (const db::DbError& e) {
      EXPECT_EQ(e.sqlstate(), "53300");
    }
    // Left inside a transaction: not reused.
    b->exec("BEGIN");
  }
  EXPECT_EQ(pool.open_count(), 1u);
  // A waiter gets the connection as soon as it is returned.
  auto a = std::make_unique<db::Pool::Handle>(pool.acquire());
  auto b = std::make_unique<db::Pool::Handle>(pool.acquire());
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    a.reset();
  });
  auto c = pool.acquire();
  EXPECT_EQ((*c).exec("SELECT 1").int64(0, 0), 1);
  t.join();
}

/// Minor page faults of a process so far (/proc/PID/stat, field 10).
long minor_faults(const std::string& pid) {
  std::ifstream in("/proc/" + pid + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::istringstream fields(stat.substr(stat.rfind(')') + 2));  // after "pid (comm) "
  std::string f;
  for (int i = 3; i < 10 && fields >> f; ++i) {
  }
  long faults = -1;
  fields >> faults;
  return faults;
}

// The embedded server's backends keep upload-sized blocks in their heap
// (glibc malloc tunables in its environment; see embedded_postgres.cpp).
// With glibc's defaults each 1-MiB bind message and its copies go through
// fresh pages (measured: 23584 minor faults for these 32 messages, against 0
// with the settings), and uploads ran at 60 MB/s instead of 110-160 MB/s
// (test_http_bench).
TEST(Db, EmbeddedServerReusesItsPagesForChunkSizedMessages) {
  if (std::getenv("GLIBC_TUNABLES")) GTEST_SKIP() << "GLIBC_TUNABLES is set here: the server inherits it as it is";
  db::Connection c(PgEnvironment::conninfo());
  const std::string pid = c.exec("SELECT pg_backend_pid()::text").text(0, 0);
  const std::string chunk(1 << 20, 'x');
  auto send = [&](int n) {
    for (int i = 0; i < n; ++i)
      EXPECT_EQ(c.exec("SELECT length($1::bytea)", db::Params().binary(chunk.data(), chunk.size())).int64(0, 0),
                1 << 20);
  };
  send(4);  // warm-up: the first blocks are new to the backend either way
  const long before = minor_faults(pid);
  if (before < 0) GTEST_SKIP() << "cannot read /proc/" << pid << "/stat";
  send(32);
  const long faults = minor_faults(pid) - before;
  std::cout << "[ measure ] backend minor faults for 32 one-MiB messages: " << faults << "\n";
  EXPECT_LT(faults, 32 * 256 / 4);
}

TEST(Db, EmbeddedClusterIsReusedAndStopsCleanly) {
  char tmpl[] = "/tmp/sgpg-XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  std::filesystem::path dir = tmpl;
  ::chmod(tmpl, 0755);
  db::EmbeddedOptions o;
  o.data_dir = dir;
  o.durable = false;
  {
    db::EmbeddedPostgres pg(o);
    EXPECT_TRUE(pg.initialised_here());
    EXPECT_TRUE(pg.started_here());
    db::Connection c(pg.conninfo());
    c.exec("CREATE TABLE keep (v text)");
    c.exec("INSERT INTO keep VALUES ('still here')");
    // No TCP listener: only the Unix socket in <data>/pg.
    EXPECT_EQ(c.exec("SHOW listen_addresses").text(0, 0), "");
    EXPECT_TRUE(std::filesystem::exists(dir / "pg" / ".s.PGSQL.5432"));
    {
      // A second launcher on a running cluster reuses it and leaves it running.
      db::EmbeddedPostgres again(o);
      EXPECT_FALSE(again.started_here());
    }
    db::Connection c2(pg.conninfo());
    EXPECT_EQ(c2.exec("SELECT v FROM keep").text(0, 0), "still here");
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "pg" / "postmaster.pid"));
  {
    db::EmbeddedPostgres pg(o);
    EXPECT_FALSE(pg.initialised_here());
    EXPECT_TRUE(pg.started_here());
    db::Connection c(pg.conninfo());
    EXPECT_EQ(c.exec("SELECT v FROM keep").text(0, 0), "still here");
    if (::geteuid() == 0) {
      // The server runs as the unprivileged postgres user, never as root.
      EXPECT_NE(c.exec("SELECT current_setting('data_directory')").text(0, 0), "");
      struct stat st {};
      ASSERT_EQ(::stat((dir / "pg" / "PG_VERSION").c_str(), &st), 0);
      EXPECT_NE(st.st_uid, 0u);
    }
  }
  // A cluster left running by a launcher that was killed is adopted (and
  // stopped) by the next owner.
  pid_t child = ::fork();
  if (child == 0) {
    db::EmbeddedPostgres orphan(o);
    ::kill(::getpid(), SIGKILL);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_TRUE(std::filesystem::exists(dir / "pg" / "postmaster.pid"));
  {
    db::EmbeddedPostgres adopt(o);
    EXPECT_TRUE(adopt.started_here());
    db::Connection c(adopt.conninfo());
    EXPECT_EQ(c.exec("SELECT v FROM keep").text(0, 0), "still here");
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "pg" / "postmaster.pid"));
  std::filesystem::remove_all(dir);
}

// libpq keeps a connection's buffers at the largest message it carried: bulk
// work goes to the connections that did bulk work before, ordinary work to
// the others, so the buffers stay with few connections (test_soak, issue 13).
TEST(Db, PoolLendsBulkWorkTheConnectionsThatDidItBefore) {
  db::Pool pool(PgEnvironment::conninfo(), 3);
  const db::Connection* bulk = nullptr;
  const db::Connection* ordinary = nullptr;
  {
    auto b = pool.acquire(db::Pool::Use::Bulk);
    auto o = pool.acquire();
    bulk = &*b;
    ordinary = &*o;
    EXPECT_NE(bulk, ordinary);
  }  // o returned first, b last: plain LIFO would lend b to the next ordinary request
  for (int round = 0; round < 3; ++round) {
    {
      auto o = pool.acquire();
      EXPECT_EQ(&*o, ordinary) << round;
    }
    auto b = pool.acquire(db::Pool::Use::Bulk);
    EXPECT_EQ(&*b, bulk) << round;
  }
  // With only the other kind idle, a new connection while below the bound,
  // then the other kind.
  {
    auto b = pool.acquire(db::Pool::Use::Bulk);
    auto b2 = pool.acquire(db::Pool::Use::Bulk);
    EXPECT_NE(&*b2, ordinary);
    EXPECT_EQ(pool.open_count(), 3u);
    auto b3 = pool.acquire(db::Pool::Use::Bulk);
    EXPECT_EQ(&*b3, ordinary);
  }
  EXPECT_EQ(pool.open_count(), 3u);
}

// Connections idle for max_idle are closed when another one comes back: the
// pool follows the recent concurrency, not its highest.
TEST(Db, PoolClosesConnectionsIdleForMaxIdle) {
  db::Pool pool(PgEnvironment::conninfo(), 4, std::chrono::seconds(10), std::chrono::milliseconds(300));
  {
    auto a = pool.acquire();
    auto b = pool.acquire(db::Pool::Use::Bulk);
    auto c = pool.acquire();
  }
  EXPECT_EQ(pool.open_count(), 3u);
  { auto a = pool.acquire(); }  // returned within max_idle: nothing closed
  EXPECT_EQ(pool.open_count(), 3u);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  { auto a = pool.acquire(); }  // the two others were idle longer
  EXPECT_EQ(pool.open_count(), 1u);
  auto again = pool.acquire(db::Pool::Use::Bulk);
  EXPECT_EQ(again->exec("SELECT 1").int64(0, 0), 1);
}

namespace {

/// Stores `file` as the complete `kind` upload of `flight` in chunks of `chunk_bytes`; returns its id.
std::int64_t store_upload(db::Connection& c, std::int64_t flight, const std::string& kind, const std::string& file,
                          std::size_t chunk_bytes) {
  db::UploadInfo u = db::begin_upload(c, flight, kind, static_cast<std::int64_t>(file.size()));
  const std::string no_sha(64, '0');  // the chunks' SHA-256 is the HTTP layer's business
  int seq = 0;
  for (std::size_t at = 0; at < file.size(); at += chunk_bytes, ++seq) {
    const std::size_t n = std::min(chunk_bytes, file.size() - at);
    db::append_chunk(c, u, seq, static_cast<std::int64_t>(at), file.data() + at, n, no_sha);
    u.received_bytes += static_cast<std::int64_t>(n);
  }
  db::complete_upload(c, u.id, no_sha);
  return u.id;
}

}  // namespace

// A job fetching its inputs while the flight's file is replaced (a new
// upload completed and the old one purged) got the old file cut at the
// chunk it had reached (issue 13, found by test_soak: jobs failed on
// "imu.csv:47489: missing value"). read_complete_upload reads from one
// snapshot: the old file whole.
TEST(Db, ACompleteUploadIsReadWholeWhileItIsReplaced) {
  db::Connection c(PgEnvironment::conninfo());
  db::Connection other(PgEnvironment::conninfo());
  db::Campaign k;
  k.org = "o";
  k.name = "k";
  k.imu_model = k.imu_serial = "m";
  db::Flight f;
  f.campaign_id = db::create_campaign(c, k);
  f.org = "o";
  f.name = "f";
  f.date = "2024-01-01";
  f.reference_json = "[]";
  const std::int64_t flight = db::create_flight(c, f);
  std::string old_file, new_file;
  for (int i = 0; i < 4000; ++i) old_file += "old row " + std::to_string(i) + "\n";
  for (int i = 0; i < 4000; ++i) new_file += "new row " + std::to_string(i) + "\n";
  const std::int64_t old_id = store_upload(c, flight, "imu", old_file, 8192);

  std::string read;
  int chunks = 0;
  auto u = db::read_complete_upload(c, flight, "imu", [&](std::string_view chunk) {
    if (chunks++ == 0) {  // replaced and purged after the first chunk, as the upload route does it
      store_upload(other, flight, "imu", new_file, 8192);
      EXPECT_EQ(db::purge_superseded(other, flight, "imu"), 1);
    }
    read.append(chunk);
  });
  ASSERT_TRUE(u.has_value());
  EXPECT_EQ(u->id, old_id);
  EXPECT_GT(chunks, 1);
  EXPECT_EQ(read.size(), old_file.size());
  EXPECT_TRUE(read == old_file);
  // The next read is the new file; a flight without one has none.
  read.clear();
  db::read_complete_upload(c, flight, "imu", [&](std::string_view chunk) { read.append(chunk); });
  EXPECT_TRUE(read == new_file);
  EXPECT_FALSE(db::read_complete_upload(c, flight, "gnss", [](std::string_view) {}).has_value());
  // Chunks missing from a complete upload are an error, not a shorter file.
  c.exec("DELETE FROM upload_chunks WHERE upload_id = (SELECT id FROM uploads WHERE flight_id = $1 AND kind = 'imu'"
         " AND state = 'complete') AND seq = 2",
         db::Params().int64(flight));
  EXPECT_THROW(db::read_complete_upload(c, flight, "imu", [](std::string_view) {}), db::DbError);
}

STRAPGRAV_PG_TEST_MAIN()
