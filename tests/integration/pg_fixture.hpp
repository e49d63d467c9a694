/**
 * @file pg_fixture.hpp
 * @brief A private PostgreSQL for one integration-test executable, started
 *        through the embedded launcher in a temporary directory and stopped
 *        (and removed) at the end. CI machines run no database service.
 */
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <filesystem>
#include <memory>
#include <string>

#include "db/connection.hpp"
#include "db/embedded_postgres.hpp"
#include "db/migrations.hpp"

namespace strapgrav::testing {

/// gtest environment owning the test cluster.
class PgEnvironment : public ::testing::Environment {
 public:
  /// The running environment (set by SetUp).
  static PgEnvironment*& instance() {
    static PgEnvironment* p = nullptr;
    return p;
  }
  /// libpq conninfo of the test database.
  static std::string conninfo() { return instance()->pg_->conninfo(); }
  /// The temporary directory (cluster in dir()/pg).
  static const std::filesystem::path& dir() { return instance()->dir_; }

  void SetUp() override {
    char tmpl[] = "/tmp/sgtest-XXXXXX";
    char* d = ::mkdtemp(tmpl);
    ASSERT_NE(d, nullptr);
    dir_ = d;
    ::chmod(d, 0755);
    db::EmbeddedOptions o;
    o.data_dir = dir_;
    o.durable = false;
    pg_ = std::make_unique<db::EmbeddedPostgres>(o);
    db::Connection c(pg_->conninfo());
    db::migrate(c);
    instance() = this;
  }
  void TearDown() override {
    pg_.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

 private:
  std::filesystem::path dir_;
  std::unique_ptr<db::EmbeddedPostgres> pg_;
};

/// Empties every application table (ids restart), for test isolation.
inline void truncate_all(db::Connection& c) {
  c.exec(
      "TRUNCATE tokens, campaigns, flights, uploads, upload_chunks, calibrations, jobs,"
      " job_events, result_sets, gravity_rows, closures, lines RESTART IDENTITY CASCADE");
}

}  // namespace strapgrav::testing

/// Registers the environment; put once in each test executable's main file.
#define STRAPGRAV_PG_TEST_MAIN()                                                       \
  int main(int argc, char** argv) {                                                    \
    ::testing::InitGoogleTest(&argc, argv);                                            \
    ::testing::AddGlobalTestEnvironment(new strapgrav::testing::PgEnvironment);        \
    return RUN_ALL_TESTS();                                                            \
  }
