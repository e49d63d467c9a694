/**
 * @file embedded_postgres.hpp
 * @brief The embedded default database: a private PostgreSQL cluster in the
 *        service's data directory, reachable only through a Unix socket.
 *
 * On first use the launcher runs initdb in `<data>/pg`; afterwards it reuses
 * the cluster. The server listens on no TCP address (`listen_addresses = ''`)
 * and puts its socket in `<data>/pg` (mode 0700), so only the owner (and
 * root) can connect, with trust authentication. PostgreSQL refuses to run as
 * root: when strapgrav runs as root, initdb, pg_ctl and postgres run as the
 * unprivileged system user `postgres` (Debian's), which owns `<data>/pg`.
 *
 * Ownership: the first launcher of a data directory takes an exclusive
 * lock (`<data>/pg.owner.lock`, flock) and stops the cluster with
 * `pg_ctl stop -m fast` in stop() or its destructor — also a cluster left
 * running by a process that was killed. A launcher that finds the lock
 * taken (e.g. `token create` while `serve` runs) reuses the running
 * cluster and leaves it running.
 *
 * Supervision (issue 13, defect 6): the owner watches the postmaster
 * (db/postgres_supervisor.hpp, every EmbeddedOptions::supervise_period)
 * and, when it died (killed, crashed), removes the lock files it left and
 * starts it again with `pg_ctl start`; PostgreSQL replays its WAL. The
 * service's pools notice the dropped connections and reconnect.
 */
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "db/postgres_supervisor.hpp"

namespace strapgrav::db {

/// How to launch the embedded cluster.
struct EmbeddedOptions {
  std::filesystem::path data_dir;          ///< service data directory; the cluster is data_dir/"pg"
  std::string database = "strapgrav";      ///< database created on first start
  std::filesystem::path bin_dir;           ///< PostgreSQL binaries; empty: $STRAPGRAV_PG_BIN or newest /usr/lib/postgresql/N/bin
  std::string run_as;                      ///< system user when running as root; empty: "postgres"
  bool durable = true;                     ///< false: initdb --no-sync and fsync=off (tests only)
  std::chrono::seconds start_timeout{60};  ///< pg_ctl -t
  bool supervise = true;                   ///< the owner restarts a postmaster that died (see the file comment)
  std::chrono::milliseconds supervise_period{250};  ///< how often the owner looks at the postmaster
  /// Messages of the supervisor (died, restarted, a start that failed); may be empty.
  std::function<void(const std::string&)> on_event;
};

/// A running embedded PostgreSQL cluster (see the file comment).
class EmbeddedPostgres {
 public:
  /// Initialises (if needed) and starts (if not running) the cluster; throws std::runtime_error.
  explicit EmbeddedPostgres(EmbeddedOptions options);
  /// Stops the cluster if this object started it.
  ~EmbeddedPostgres();
  EmbeddedPostgres(const EmbeddedPostgres&) = delete;
  EmbeddedPostgres& operator=(const EmbeddedPostgres&) = delete;

  /// libpq conninfo of the service database (Unix socket).
  [[nodiscard]] std::string conninfo() const;
  /// Directory of the cluster (PGDATA, also the socket directory).
  [[nodiscard]] const std::filesystem::path& cluster_dir() const noexcept { return pgdata_; }
  /// True when this object owns the server and will stop it.
  [[nodiscard]] bool started_here() const noexcept { return started_here_; }
  /// True when this object ran initdb.
  [[nodiscard]] bool initialised_here() const noexcept { return initialised_here_; }
  /// Stops the server now (fast shutdown) if this object started it; idempotent.
  void stop();
  /// Times the supervisor started the server again after it died.
  [[nodiscard]] int restarts() const noexcept { return supervisor_ ? supervisor_->restarts() : 0; }

  /// The conninfo for a cluster in `data_dir` (whether running or not).
  static std::string conninfo_for(const std::filesystem::path& data_dir,
                                  const std::string& database = "strapgrav");
  /// The PostgreSQL binary directory that would be used (see EmbeddedOptions::bin_dir).
  static std::filesystem::path find_bin_dir();

 private:
  EmbeddedOptions opt_;
  std::filesystem::path pgdata_;
  bool started_here_ = false;
  bool initialised_here_ = false;
  int lock_fd_ = -1;
  std::mutex start_m_;  // one pg_ctl start or stop at a time (supervisor and stop())
  std::unique_ptr<PostgresSupervisor> supervisor_;

  int run(const std::vector<std::string>& args, std::string* output, bool detach = false) const;
  bool running() const;
  /// The cluster's major version (PG_VERSION), 0 when unknown.
  int major_version() const;
  void prepare_directory();
  void launch(bool owner);
  void initdb();
  void start();
  void create_database();
  /// The supervisor's restart: lock files of the dead server removed, then start().
  void restart_after_death();
  /// Starts the supervisor when this object owns the server and options ask for it.
  void supervise();
};

}  // namespace strapgrav::db
