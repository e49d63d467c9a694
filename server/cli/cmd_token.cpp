// `strapgrav token create`: makes an API token, prints it once (last line);
// `strapgrav token revoke ID`: revokes one (refused by every server on the
// database within its token cache time, 5 s by default).
#include <iostream>
#include <memory>

#include "api/service.hpp"
#include "db/connection.hpp"
#include "db/tokens.hpp"
#include "server/cli/commands.hpp"
#include "server/service/service_database.hpp"

namespace strapgrav::cli {

void add_token(CLI::App& app, Registry& reg) {
  struct Opts {
    std::string role;
    std::string org = "default";
    std::string label;
    std::string db;
    std::string data;
    std::int64_t revoke_id = 0;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* t = app.add_subcommand("token", "Manage API tokens");
  t->require_subcommand(1);
  CLI::App* c = t->add_subcommand("create", "Create a token; prints it once, on the last line");
  c->add_option("--role", o->role, "crew (upload, process), viewer (read) or admin (everything)")
      ->required()->check(CLI::IsMember({"crew", "viewer", "admin"}));
  c->add_option("--org", o->org, "organization the token belongs to")->capture_default_str();
  c->add_option("--label", o->label, "free text stored with the token (who has it)");
  auto* dbo = c->add_option("--db", o->db, "PostgreSQL URL or conninfo")->envname("STRAPGRAV_DB");
  c->add_option("--data", o->data, "data directory of the embedded database (default ./strapgrav-data)")
      ->excludes(dbo);
  CLI::App* r = t->add_subcommand("revoke", "Revoke a token by its id (printed by create; API servers refuse it within 5 s)");
  r->add_option("id", o->revoke_id, "token id")->required()->check(CLI::PositiveNumber);
  auto* rdbo = r->add_option("--db", o->db, "PostgreSQL URL or conninfo")->envname("STRAPGRAV_DB");
  r->add_option("--data", o->data, "data directory of the embedded database (default ./strapgrav-data)")
      ->excludes(rdbo);
  reg.push_back({t, [o, r]() {
    server::ServiceDatabase database(o->db, o->data.empty() ? server::default_data_dir() : std::filesystem::path(o->data));
    db::Connection conn(database.conninfo());
    if (r->parsed()) {
      if (!db::revoke_token(conn, o->revoke_id)) {
        std::cerr << "strapgrav token revoke: no unrevoked token " << o->revoke_id << "\n";
        return 1;
      }
      std::cerr << "token " << o->revoke_id << " revoked\n";
      return 0;
    }
    api::IssuedToken issued = api::issue_token(conn, *api::parse_role(o->role), o->org, o->label);
    std::cerr << "token id " << issued.id << " for role " << o->role << ", organization " << o->org
              << " (shown once; store it now; revoke with `strapgrav token revoke " << issued.id << "`):\n";
    std::cout << issued.secret << std::endl;
    return 0;
  }});
}

}  // namespace strapgrav::cli
