// Routes of tokens: POST/GET /v1/tokens and DELETE /v1/tokens/{tid} (admin); and
// issue_token, which the route and `strapgrav token create` share.
#include "api/service.hpp"

#include "api/crypto.hpp"
#include "api/detail/route_helpers.hpp"
#include "db/tokens.hpp"
#include "engine/formats/json_reader.hpp"

namespace strapgrav::api {

using nlohmann::json;
using namespace detail;

IssuedToken issue_token(db::Connection& c, Role role, const std::string& org, const std::string& label) {
  if (org.empty()) throw ApiError(400, "bad_request", "org: must not be empty", "org");
  // Shared with `strapgrav token create`: the same limits on either path.
  (void)limited_name("org", org);
  (void)limited_name("label", label);
  IssuedToken t;
  t.secret = random_token();
  t.id = db::insert_token(c, sha256_hex(t.secret), to_string(role), org, label);
  return t;
}

std::string create_token(db::Connection& c, Role role, const std::string& org,
                         const std::string& label) {
  return issue_token(c, role, org, label).secret;
}

void Service::add_token_routes() {
  db::Pool& pool = pool_;

  router_.add({"POST", "/v1/tokens", Access::Admin, BodyKind::Json, "create a token (admin)",
               [&pool](Request& r) {
                 json j = parse_body(r);
                 JsonObject o(j, "");
                 std::string role_name = o.string_or("role", "", {"viewer", "crew", "admin"});
                 if (role_name.empty()) o.fail("role", "missing required field");
                 std::string org = o.string_or("org", "default");
                 std::string label = o.string_or("label", "");
                 o.finish();
                 auto c = pool.acquire();
                 IssuedToken t = issue_token(*c, *parse_role(role_name), org, label);
                 return created({{"id", t.id}, {"token", t.secret}, {"role", role_name}, {"org", org}});
               },
               {}});
  router_.add({"GET", "/v1/tokens", Access::Admin, BodyKind::None,
               "list every token, revoked ones included (admin; never the secrets)",
               [&pool](Request&) {
                 auto c = pool.acquire();
                 json arr = json::array();
                 for (const db::TokenListing& t : db::list_tokens(*c))
                   arr.push_back({{"id", t.token.id}, {"role", t.token.role}, {"org", t.token.org},
                                  {"label", t.token.label}, {"created_at", t.created_at},
                                  {"revoked_at", t.revoked_at.empty() ? json(nullptr) : json(t.revoked_at)}});
                 return ok({{"tokens", arr}});
               },
               {}});
  // Admins manage every organization's tokens (DESIGN.md "Service"), so any
  // admin may revoke any token, their own included. This service forgets the
  // token at once; other API servers on the same database within
  // ServiceOptions::token_cache_s.
  router_.add({"DELETE", "/v1/tokens/{tid}", Access::Admin, BodyKind::None, "revoke a token (admin)",
               [&pool, this](Request& r) {
                 const std::int64_t id = id_param(r, "tid", "token");
                 bool revoked = false;
                 {
                   auto c = pool.acquire();
                   revoked = db::revoke_token(*c, id);
                 }
                 if (!revoked) throw ApiError(404, "not_found", "no unrevoked token " + std::to_string(id));
                 forget_token(id);
                 Response res;
                 res.status = 204;
                 return res;
               },
               {}});
}

}  // namespace strapgrav::api
