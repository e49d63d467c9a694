// `strapgrav serve`: the HTTP API and a worker pool in one process, on the
// embedded PostgreSQL (default) or an external one (--db / STRAPGRAV_DB).
#include <fstream>
#include <iostream>
#include <memory>

#include "api/engine_validators.hpp"
#include "api/service.hpp"
#include "db/pool.hpp"
#include "server/cli/commands.hpp"
#include "server/service/http_server.hpp"
#include "server/service/memory_trimmer.hpp"
#include "server/service/service_database.hpp"
#include "server/service/service_log.hpp"
#include "server/service/process_runner.hpp"
#include "server/service/worker_pool.hpp"

namespace strapgrav::cli {

namespace {

/// Splits "host:port" (IPv6 as "[::1]:8080").
void split_listen(const std::string& s, std::string& host, unsigned short& port) {
  auto colon = s.rfind(':');
  if (colon == std::string::npos) throw std::invalid_argument("--listen: expected HOST:PORT, got '" + s + "'");
  host = s.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  const std::string p = s.substr(colon + 1);
  int v = -1;
  try {
    v = std::stoi(p);
  } catch (...) {
  }
  if (v < 0 || v > 65535) throw std::invalid_argument("--listen: bad port '" + p + "'");
  port = static_cast<unsigned short>(v);
}

}  // namespace

void add_serve(CLI::App& app, Registry& reg) {
  struct Opts {
    std::string listen = "127.0.0.1:8080";
    std::string data;
    std::string db;
    int workers = 2;
    double max_upload_mb = 4096;
    std::size_t max_connections = 256;
    double lease_s = 60;
    double heartbeat_s = 10;
    double timeout_s = 30;
    int http_threads = 4;
    bool quiet = false;
    std::string port_file;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = app.add_subcommand("serve", "Run the HTTP API and a worker pool (embedded PostgreSQL unless --db)");
  c->add_option("--listen", o->listen, "HOST:PORT to listen on (port 0: any free port)")
      ->envname("STRAPGRAV_LISTEN")->capture_default_str();
  c->add_option("--data", o->data, "data directory (embedded database in DIR/pg; default ./strapgrav-data)")
      ->envname("STRAPGRAV_DATA");
  c->add_option("--db", o->db, "PostgreSQL URL or conninfo of an external server")->envname("STRAPGRAV_DB");
  c->add_option("--workers", o->workers, "worker threads processing jobs in this process (0: none)")
      ->envname("STRAPGRAV_WORKERS")->check(CLI::Range(0, 256))->capture_default_str();
  c->add_option("--max-upload-mb", o->max_upload_mb, "largest raw file accepted, MiB")
      ->envname("STRAPGRAV_MAX_UPLOAD_MB")->check(CLI::PositiveNumber)->capture_default_str();
  c->add_option("--max-connections", o->max_connections, "open HTTP connections (503 above)")
      ->envname("STRAPGRAV_MAX_CONNECTIONS")->capture_default_str();
  c->add_option("--timeout-s", o->timeout_s, "seconds for a request head or each body read")
      ->envname("STRAPGRAV_TIMEOUT")->check(CLI::PositiveNumber)->capture_default_str();
  add_former_name(c, "--timeout", o->timeout_s);
  c->add_option("--http-threads", o->http_threads, "threads running request handlers")
      ->check(CLI::Range(1, 256))->capture_default_str();
  c->add_option("--lease-s", o->lease_s, "job lease, seconds")->check(CLI::PositiveNumber)->capture_default_str();
  add_former_name(c, "--lease", o->lease_s);
  c->add_option("--heartbeat-s", o->heartbeat_s, "job heartbeat period, seconds (< lease/2)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  add_former_name(c, "--heartbeat", o->heartbeat_s);
  c->add_option("--port-file", o->port_file, "write the bound port to this file once listening");
  c->add_flag("--quiet", o->quiet, "log errors only");
  reg.push_back({c, [o]() {
    server::set_log_quiet(o->quiet);
    server::HttpOptions h;
    split_listen(o->listen, h.address, h.port);
    h.max_connections = o->max_connections;
    h.header_timeout = h.body_timeout = std::chrono::milliseconds(static_cast<long>(o->timeout_s * 1000));
    h.handler_threads = o->http_threads;
    const std::filesystem::path data_dir = o->data.empty() ? server::default_data_dir() : std::filesystem::path(o->data);
    server::ServiceDatabase database(o->db, data_dir);
    server::log_line("info", "database: " + database.describe());
    db::Pool pool(database.conninfo(), static_cast<std::size_t>(o->http_threads + 2 * o->workers + 4));
    api::ServiceOptions so;
    so.max_upload_bytes = static_cast<std::uint64_t>(o->max_upload_mb * 1024.0 * 1024.0);
    // Uploads, job configs and calibration documents are checked by the
    // engine's readers when they arrive.
    api::Service service(pool, so, api::engine_validators());
    server::HttpServer http(service, h);
    http.start();
    const server::MemoryTrimmer trimmer;  // a steady resident set under a steady load
    std::unique_ptr<server::WorkerPool> workers;
    if (o->workers > 0) {
      server::WorkerOptions w;
      w.workers = o->workers;
      w.lease_s = o->lease_s;
      w.heartbeat_s = o->heartbeat_s;
      w.work_root = data_dir / "work";  // job scratch beside the data it came from, cleaned at start
      workers = std::make_unique<server::WorkerPool>(pool, w, server::make_process_runner());
      workers->start();
    }
    server::log_line("info", "listening on http://" + h.address + ":" + std::to_string(http.port()));
    if (!o->port_file.empty()) {
      std::ofstream(o->port_file) << http.port() << "\n";
    }
    http.wait_for_signal();
    http.stop();
    if (workers) workers->stop();
    server::log_line("info", "stopped");
    return 0;
  }});
}

}  // namespace strapgrav::cli
