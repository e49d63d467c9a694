#include "db/tokens.hpp"

namespace strapgrav::db {

std::int64_t insert_token(Connection& c, const std::string& sha256_hex, const std::string& role,
                          const std::string& org, const std::string& label) {
  return c
      .exec("INSERT INTO tokens (hash, role, org, label) VALUES (decode($1, 'hex'), $2, $3, $4)"
            " RETURNING id",
            Params().text(sha256_hex).text(role).text(org).text(label))
      .int64(0, 0);
}

std::optional<TokenRecord> find_token(Connection& c, const std::string& sha256_hex) {
  Result r = c.exec(
      "SELECT id, role, org, label FROM tokens WHERE hash = decode($1, 'hex') AND revoked_at IS NULL",
      Params().text(sha256_hex));
  if (r.rows() == 0) return std::nullopt;
  return TokenRecord{r.int64(0, 0), r.text(0, 1), r.text(0, 2), r.text(0, 3)};
}

std::vector<TokenListing> list_tokens(Connection& c) {
  const char* utc = "'YYYY-MM-DD\"T\"HH24:MI:SS\"Z\"'";
  Result r = c.exec(std::string("SELECT id, role, org, label, to_char(created_at AT TIME ZONE 'UTC', ") + utc +
                    "), coalesce(to_char(revoked_at AT TIME ZONE 'UTC', " + utc + "), '') FROM tokens ORDER BY id");
  std::vector<TokenListing> out;
  for (int i = 0; i < r.rows(); ++i)
    out.push_back({{r.int64(i, 0), r.text(i, 1), r.text(i, 2), r.text(i, 3)}, r.text(i, 4), r.text(i, 5)});
  return out;
}

bool revoke_token(Connection& c, std::int64_t id) {
  return c.exec("UPDATE tokens SET revoked_at = now() WHERE id = $1 AND revoked_at IS NULL",
                Params().int64(id))
             .affected() == 1;
}

}  // namespace strapgrav::db
