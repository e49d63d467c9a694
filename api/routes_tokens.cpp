// Routes of tokens: POST /v1/tokens (admin); and create_token, which the
// route and `strapgrav token create` share.
#include "api/service.hpp"

#include "api/crypto.hpp"
#include "api/detail/route_helpers.hpp"
#include "db/tokens.hpp"
#include "engine/formats/json_reader.hpp"

namespace strapgrav::api {

using nlohmann::json;
using namespace detail;

std::string create_token(db::Connection& c, Role role, const std::string& org,
                         const std::string& label) {
  if (org.empty()) throw ApiError(400, "bad_request", "org: must not be empty", "org");
  // Shared with `strapgrav token create`: the same limits on either path.
  (void)limited_name("org", org);
  (void)limited_name("label", label);
  std::string secret = random_token();
  db::insert_token(c, sha256_hex(secret), to_string(role), org, label);
  return secret;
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
                 std::string secret = create_token(*c, *parse_role(role_name), org, label);
                 return created({{"token", secret}, {"role", role_name}, {"org", org}});
               },
               {}});
}

}  // namespace strapgrav::api
