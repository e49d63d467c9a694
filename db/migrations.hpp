/**
 * @file migrations.hpp
 * @brief Versioned schema migrations, applied in order at start.
 *
 * Applied versions are recorded in `schema_migrations`; migrate() takes a
 * transaction-scoped advisory lock so that several processes starting at
 * once (serve + workers) apply each migration exactly once.
 */
#pragma once

#include <string>
#include <vector>

#include "db/connection.hpp"

namespace strapgrav::db {

/// One schema change; never edited once released: add a new version instead.
struct Migration {
  int version;       ///< strictly increasing from 1
  std::string name;  ///< short description
  std::string sql;   ///< statements, run in one transaction
};

/// Every migration of this build, in version order.
const std::vector<Migration>& migrations();

/// Applies the missing migrations; returns how many were applied.
/// Throws DbError when the database is newer than this build.
int migrate(Connection& c);

/// Highest applied version (0 for an empty database).
int schema_version(Connection& c);

}  // namespace strapgrav::db
