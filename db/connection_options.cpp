#include "db/connection_options.hpp"

#include <libpq-fe.h>

#include <algorithm>

namespace strapgrav::db {

std::vector<ConnParam> with_network_timeouts(const std::string& conninfo) {
  char* error = nullptr;
  PQconninfoOption* parsed = PQconninfoParse(conninfo.c_str(), &error);
  // libpq's message may quote the string (a password): it is not kept.
  if (error) PQfreemem(error);
  if (!parsed) return {};
  std::vector<ConnParam> out;
  // PQconninfoParse fills only the options the string sets ("no defaults are inserted").
  for (const PQconninfoOption* o = parsed; o->keyword; ++o)
    if (o->val) out.push_back({o->keyword, o->val});
  PQconninfoFree(parsed);
  const ConnParam defaults[] = {
      {"connect_timeout", std::to_string(kConnectTimeout_s)},
      {"keepalives", "1"},
      {"keepalives_idle", std::to_string(kKeepalivesIdle_s)},
      {"keepalives_interval", std::to_string(kKeepalivesInterval_s)},
      {"keepalives_count", std::to_string(kKeepalivesCount)},
      {"tcp_user_timeout", std::to_string(kTcpUserTimeout_ms)},
  };
  for (const ConnParam& d : defaults) {
    const bool set = std::any_of(out.begin(), out.end(), [&](const ConnParam& p) { return p.keyword == d.keyword; });
    if (!set) out.push_back(d);
  }
  return out;
}

}  // namespace strapgrav::db
