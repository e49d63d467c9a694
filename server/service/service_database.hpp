/**
 * @file service_database.hpp
 * @brief Opens the service database: an external server (--db URL or
 *        STRAPGRAV_DB) or the embedded cluster in the data directory, and
 *        applies the schema migrations.
 */
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "db/embedded_postgres.hpp"

namespace strapgrav::server {

/// Default data directory: $STRAPGRAV_DATA or ./strapgrav-data.
std::filesystem::path default_data_dir();

/// The database the service runs on (owns the embedded cluster, if used).
class ServiceDatabase {
 public:
  /**
   * @param url conninfo/URL of an external server; empty: the embedded cluster in `data_dir`
   * @param data_dir data directory of the embedded cluster
   * @param migrate apply the schema migrations
   */
  ServiceDatabase(const std::string& url, const std::filesystem::path& data_dir, bool migrate = true);
  /// libpq conninfo to connect with.
  [[nodiscard]] const std::string& conninfo() const noexcept { return conninfo_; }
  /// True when the embedded cluster is used.
  [[nodiscard]] bool embedded() const noexcept { return embedded_ != nullptr; }
  /// Where the database is, for humans (URL without password, or the cluster directory).
  [[nodiscard]] std::string describe() const;

 private:
  std::unique_ptr<db::EmbeddedPostgres> embedded_;
  std::string conninfo_;
};

}  // namespace strapgrav::server
