// `strapgrav worker`: a worker pool only, against a shared database.
#include <filesystem>
#include <signal.h>

#include <memory>

#include "db/pool.hpp"
#include "server/cli/commands.hpp"
#include "server/service/memory_trimmer.hpp"
#include "server/service/service_database.hpp"
#include "server/service/service_log.hpp"
#include "server/service/process_runner.hpp"
#include "server/service/worker_pool.hpp"

namespace strapgrav::cli {

void add_worker(CLI::App& app, Registry& reg) {
  struct Opts {
    std::string db;
    std::string data;
    int workers = 2;
    double lease_s = 60;
    double heartbeat_s = 10;
    double grace_s = 30;
    bool quiet = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = app.add_subcommand("worker", "Process queued jobs from the database (any machine that reaches it)");
  c->add_option("--db", o->db, "PostgreSQL URL or conninfo")->envname("STRAPGRAV_DB");
  c->add_option("--data", o->data, "use the embedded database of this data directory instead of --db")
      ->envname("STRAPGRAV_DATA");
  c->add_option("--workers", o->workers, "concurrent jobs")->envname("STRAPGRAV_WORKERS")
      ->check(CLI::Range(1, 256))->capture_default_str();
  c->add_option("--lease-s", o->lease_s, "job lease, seconds")->check(CLI::PositiveNumber)->capture_default_str();
  add_former_name(c, "--lease", o->lease_s);
  c->add_option("--heartbeat-s", o->heartbeat_s, "heartbeat period, seconds (< lease/2)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  add_former_name(c, "--heartbeat", o->heartbeat_s);
  c->add_option("--grace-s", o->grace_s, "on SIGTERM, seconds running jobs may finish before they are handed back")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  add_former_name(c, "--grace", o->grace_s);
  c->add_flag("--quiet", o->quiet, "log errors only");
  reg.push_back({c, [o]() {
    if (o->db.empty() && o->data.empty())
      throw std::invalid_argument("worker: give --db URL (or STRAPGRAV_DB), or --data DIR for the embedded database");
    server::set_log_quiet(o->quiet);
    // Signals are taken by sigwait below, not by a handler: block them first,
    // so that every thread started afterwards inherits the mask.
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGINT);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    server::ServiceDatabase database(o->db, o->data);
    server::log_line("info", "database: " + database.describe());
    db::Pool pool(database.conninfo(), static_cast<std::size_t>(2 * o->workers + 2));
    server::WorkerOptions w;
    w.workers = o->workers;
    w.lease_s = o->lease_s;
    w.heartbeat_s = o->heartbeat_s;
    if (!o->data.empty()) w.work_root = std::filesystem::path(o->data) / "work";
    w.shutdown_grace = std::chrono::milliseconds(static_cast<long>(o->grace_s * 1000));
    const server::MemoryTrimmer trimmer;  // inputs are fetched in 1-MiB chunks, job after job
    server::WorkerPool workers(pool, w, server::make_process_runner());
    workers.start();
    int sig = 0;
    sigwait(&set, &sig);
    server::log_line("info", std::string("received ") + (sig == SIGTERM ? "SIGTERM" : "SIGINT") + ": stopping");
    workers.stop();
    return 0;
  }});
}

}  // namespace strapgrav::cli
