// The HTTP service in the test process on a fresh database: a pool, the API
// with the given validators, the HTTP server on a free loopback port. For the
// fixtures that test the HTTP contract without workers.
#pragma once

#include <memory>

#include "api/service.hpp"
#include "db/pool.hpp"
#include "server/service/http_server.hpp"
#include "server/service/service_log.hpp"
#include "tests/integration/pg_fixture.hpp"

namespace strapgrav::testing {

/// Pool, service and listener, started by the constructor, stopped by the destructor.
struct InProcessService {
  /// Empties every table first, so that each fixture starts from nothing.
  InProcessService(api::Validators validators, std::size_t connections = 8) {
    server::set_log_quiet(true);
    pool = std::make_unique<db::Pool>(PgEnvironment::conninfo(), connections);
    {
      auto c = pool->acquire();
      truncate_all(*c);
    }
    service = std::make_unique<api::Service>(*pool, api::ServiceOptions{}, std::move(validators));
    server::HttpOptions h;
    h.port = 0;
    http = std::make_unique<server::HttpServer>(*service, h);
    http->start();
    port = http->port();
  }
  ~InProcessService() { http->stop(); }
  InProcessService(const InProcessService&) = delete;
  InProcessService& operator=(const InProcessService&) = delete;

  /// A token of `role` in `org`.
  std::string token(api::Role role, const std::string& org, const std::string& label) const {
    auto c = pool->acquire();
    return api::create_token(*c, role, org, label);
  }

  std::unique_ptr<db::Pool> pool;            ///< the service's connections
  std::unique_ptr<api::Service> service;     ///< the API
  std::unique_ptr<server::HttpServer> http;  ///< its listener
  unsigned short port = 0;                   ///< where it listens
};

}  // namespace strapgrav::testing
