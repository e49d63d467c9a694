/**
 * @file tokens.hpp
 * @brief API tokens: only their SHA-256 is stored, with a role and an organization.
 */
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "db/connection.hpp"

namespace strapgrav::db {

/// A stored token (never the secret itself).
struct TokenRecord {
  std::int64_t id = 0;  ///< token id
  std::string role;     ///< crew | viewer | admin
  std::string org;      ///< organization
  std::string label;    ///< free text given at creation
};

/// Stores a token by the hex SHA-256 of its secret; returns the id.
std::int64_t insert_token(Connection& c, const std::string& sha256_hex, const std::string& role,
                          const std::string& org, const std::string& label);

/// Finds an unrevoked token by the hex SHA-256 of its secret.
std::optional<TokenRecord> find_token(Connection& c, const std::string& sha256_hex);

/// A token as an admin's listing shows it (never the secret or its hash).
struct TokenListing {
  TokenRecord token;       ///< id, role, organization, label
  std::string created_at;  ///< ISO 8601 UTC
  std::string revoked_at;  ///< ISO 8601 UTC; empty while the token is valid
};

/// Every token, revoked ones included, by id.
std::vector<TokenListing> list_tokens(Connection& c);

/// Revokes a token; returns false when there is no such unrevoked token.
bool revoke_token(Connection& c, std::int64_t id);

}  // namespace strapgrav::db
