#include "server/service/service_database.hpp"

#include <cstdlib>
#include <regex>

#include "db/connection.hpp"
#include "db/migrations.hpp"
#include "db/uploads.hpp"
#include "server/service/service_log.hpp"

namespace strapgrav::server {

std::filesystem::path default_data_dir() {
  if (const char* e = std::getenv("STRAPGRAV_DATA"); e && *e) return e;
  return std::filesystem::current_path() / "strapgrav-data";
}

ServiceDatabase::ServiceDatabase(const std::string& url, const std::filesystem::path& data_dir,
                                 bool migrate) {
  if (url.empty()) {
    db::EmbeddedOptions o;
    o.data_dir = data_dir.empty() ? default_data_dir() : data_dir;
    // The supervisor's messages (the postmaster died, started again) belong in the service log.
    o.on_event = [](const std::string& m) { log_line("warn", m); };
    embedded_ = std::make_unique<db::EmbeddedPostgres>(o);
    conninfo_ = embedded_->conninfo();
  } else {
    conninfo_ = url;
  }
  if (migrate) {
    db::Connection c(conninfo_);
    db::migrate(c);
    db::purge_all_superseded(c);  // left by a process that died before its purge
  }
}

std::string ServiceDatabase::describe() const {
  if (embedded_) return "embedded PostgreSQL in " + embedded_->cluster_dir().string();
  // Hide a password in URLs (postgresql://user:secret@host/db) and conninfo (password=…).
  std::string s = std::regex_replace(conninfo_, std::regex(R"(://([^:/@]+):[^@]*@)"), "://$1:***@");
  return std::regex_replace(s, std::regex(R"(password=\S+)"), "password=***");
}

}  // namespace strapgrav::server
