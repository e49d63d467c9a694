/**
 * @file postmaster_pid.hpp
 * @brief Whether the postmaster of a cluster runs, from its lock file
 *        (`postmaster.pid`, first line: the PID) and /proc, and the removal of
 *        the lock files a killed postmaster left.
 *
 * Why not `pg_ctl status`: it asks kill(PID, 0), which also succeeds for a
 * zombie. A postmaster started by `pg_ctl start` is re-parented when pg_ctl
 * exits, and where the init process does not reap orphans (containers whose
 * PID 1 is not an init) a SIGKILL'd postmaster stays a zombie for ever:
 * pg_ctl calls it running, and PostgreSQL itself refuses to start over its
 * lock files ("lock file postmaster.pid already exists", the same kill()
 * test in miscinit.c CreateLockFile). /proc/PID/stat gives the state.
 */
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <optional>

namespace strapgrav::db {

/// The PID in `pgdata`/postmaster.pid, or nothing when the file is absent or unreadable.
std::optional<pid_t> postmaster_pid(const std::filesystem::path& pgdata);

/// True when process `pid` exists and is neither a zombie nor dead (/proc/PID/stat state).
bool process_running(pid_t pid);

/// True when the postmaster named by `pgdata`/postmaster.pid runs.
bool postmaster_running(const std::filesystem::path& pgdata);

/**
 * @brief Removes postmaster.pid and the socket lock file
 *        (`socket_dir`/.s.PGSQL.PORT.lock) when the PID they name no longer
 *        runs; returns true if it removed any. Only the cluster's owner may
 *        call this (EmbeddedPostgres holds the owner lock); PostgreSQL's own
 *        interlock on the shared memory of the old server still refuses a
 *        start while any of its backends lives.
 */
bool remove_stale_lock_files(const std::filesystem::path& pgdata,
                             const std::filesystem::path& socket_dir, int port);

}  // namespace strapgrav::db
