#include "db/postmaster_pid.hpp"

#include <fstream>
#include <string>

namespace fs = std::filesystem;

namespace strapgrav::db {

namespace {

/// The PID on the first line of a PostgreSQL lock file.
std::optional<pid_t> pid_in(const fs::path& lock_file) {
  std::ifstream in(lock_file);
  long pid = 0;
  if (!(in >> pid) || pid <= 0) return std::nullopt;
  return static_cast<pid_t>(pid);
}

}  // namespace

std::optional<pid_t> postmaster_pid(const fs::path& pgdata) { return pid_in(pgdata / "postmaster.pid"); }

bool process_running(pid_t pid) {
  // /proc/PID/stat: "PID (COMM) STATE …"; COMM may hold spaces and ')' so
  // the state follows the last ')'. Z zombie, X dead (proc(5)).
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat;
  if (!std::getline(in, stat)) return false;
  const auto close = stat.rfind(')');
  if (close == std::string::npos || close + 2 >= stat.size()) return false;
  const char state = stat[close + 2];
  return state != 'Z' && state != 'X' && state != 'x';
}

bool postmaster_running(const fs::path& pgdata) {
  const std::optional<pid_t> pid = postmaster_pid(pgdata);
  return pid && process_running(*pid);
}

bool remove_stale_lock_files(const fs::path& pgdata, const fs::path& socket_dir, int port) {
  bool removed = false;
  for (const fs::path& f : {pgdata / "postmaster.pid",
                            socket_dir / (".s.PGSQL." + std::to_string(port) + ".lock")}) {
    const std::optional<pid_t> pid = pid_in(f);
    std::error_code ec;
    if (pid && !process_running(*pid) && fs::remove(f, ec)) removed = true;
  }
  return removed;
}

}  // namespace strapgrav::db
