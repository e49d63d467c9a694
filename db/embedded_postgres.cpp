#include "db/embedded_postgres.hpp"

#include <fcntl.h>
#include <grp.h>
#include <pwd.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "db/connection.hpp"
#include "db/postmaster_pid.hpp"

namespace fs = std::filesystem;

namespace strapgrav::db {

namespace {

constexpr const char* kSuperuser = "strapgrav";
constexpr int kPort = 5432;  // only names the socket file; no TCP listener

std::string last_line(const std::string& s) {
  std::string t = s;
  while (!t.empty() && (t.back() == '\n' || t.back() == ' ')) t.pop_back();
  auto p = t.rfind('\n');
  return p == std::string::npos ? t : t.substr(p + 1);
}

struct Account {
  uid_t uid;
  gid_t gid;
};

Account lookup_user(const std::string& name) {
  passwd* pw = ::getpwnam(name.c_str());
  if (!pw)
    throw std::runtime_error("embedded database: running as root needs the system user '" +
                             name + "' (install the postgresql package) to run PostgreSQL");
  return {pw->pw_uid, pw->pw_gid};
}

/**
 * glibc's malloc settings for the server's processes. A backend receives
 * each 1-MiB upload chunk as a bind message and copies it into a bytea datum;
 * with glibc's defaults both blocks are mmap'ed and unmapped again (or
 * trimmed from the heap top) on every chunk, so each chunk is written into
 * fresh pages: 256 page faults per MiB and copy, which on the 2-core VM was
 * half of the backend's time and held uploads to 50-57 MB/s. With blocks up
 * to 32 MiB (glibc's maximum mmap threshold) served from the heap and up to
 * 64 MiB of free heap kept, the pages are reused: 110-113 MB/s (README
 * "Benchmarks"). See glibc's manual, "Memory Allocation Tunables". A
 * GLIBC_TUNABLES already in our environment is left as it is.
 */
constexpr const char* kServerTunables =
    "GLIBC_TUNABLES=glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=67108864";

/// Our environment, with kServerTunables added unless GLIBC_TUNABLES is set.
std::vector<std::string> server_environment() {
  std::vector<std::string> env;
  bool has_tunables = false;
  for (char** e = environ; e && *e; ++e) {
    env.emplace_back(*e);
    if (env.back().rfind("GLIBC_TUNABLES=", 0) == 0) has_tunables = true;
  }
  if (!has_tunables) env.emplace_back(kServerTunables);
  return env;
}

void chown_tree(const fs::path& p, Account a) {
  if (::lchown(p.c_str(), a.uid, a.gid) != 0)
    throw std::runtime_error("embedded database: cannot chown " + p.string() + ": " +
                             std::strerror(errno));
  if (fs::is_directory(p) && !fs::is_symlink(p))
    for (const auto& e : fs::recursive_directory_iterator(p))
      if (::lchown(e.path().c_str(), a.uid, a.gid) != 0)
        throw std::runtime_error("embedded database: cannot chown " + e.path().string() + ": " +
                                 std::strerror(errno));
}

}  // namespace

fs::path EmbeddedPostgres::find_bin_dir() {
  if (const char* env = std::getenv("STRAPGRAV_PG_BIN"); env && *env) return env;
  fs::path root = "/usr/lib/postgresql";
  int best = -1;
  fs::path found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(root, ec)) {
    const std::string name = e.path().filename().string();
    char* end = nullptr;
    long v = std::strtol(name.c_str(), &end, 10);
    if (end && *end == '\0' && v > best && fs::exists(e.path() / "bin" / "initdb")) {
      best = static_cast<int>(v);
      found = e.path() / "bin";
    }
  }
  if (found.empty())
    throw std::runtime_error(
        "embedded database: no PostgreSQL server binaries in /usr/lib/postgresql/*/bin "
        "(install the postgresql package, set STRAPGRAV_PG_BIN, or use --db URL)");
  return found;
}

std::string EmbeddedPostgres::conninfo_for(const fs::path& data_dir, const std::string& database) {
  fs::path pg = fs::absolute(data_dir) / "pg";
  return "host=" + pg.string() + " port=" + std::to_string(kPort) + " user=" + kSuperuser +
         " dbname=" + database + " connect_timeout=10";
}

EmbeddedPostgres::EmbeddedPostgres(EmbeddedOptions options) : opt_(std::move(options)) {
  if (opt_.data_dir.empty()) throw std::runtime_error("embedded database: no data directory");
  opt_.data_dir = fs::absolute(opt_.data_dir).lexically_normal();
  if (opt_.bin_dir.empty()) opt_.bin_dir = find_bin_dir();
  if (opt_.run_as.empty()) opt_.run_as = "postgres";
  pgdata_ = opt_.data_dir / "pg";
  const std::string socket = (pgdata_ / (".s.PGSQL." + std::to_string(kPort))).string();
  if (socket.size() >= 107)
    throw std::runtime_error("embedded database: data directory path too long for a Unix socket (" +
                             socket + "); choose a shorter --data");
  if (pgdata_.string().find_first_of("' \\\n") != std::string::npos)
    throw std::runtime_error("embedded database: data directory must not contain quotes, "
                             "spaces or backslashes: " + pgdata_.string());
  prepare_directory();
  // Ownership (see the header): whoever holds the lock stops the cluster.
  lock_fd_ = ::open((opt_.data_dir / "pg.owner.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
  const bool owner = lock_fd_ >= 0 && ::flock(lock_fd_, LOCK_EX | LOCK_NB) == 0;
  if (!owner && lock_fd_ >= 0) {
    ::close(lock_fd_);
    lock_fd_ = -1;
  }
  try {
    launch(owner);
  } catch (...) {
    if (lock_fd_ >= 0) ::close(lock_fd_);
    throw;
  }
}

void EmbeddedPostgres::launch(bool owner) {
  if (!fs::exists(pgdata_ / "PG_VERSION")) {
    if (!owner)
      throw std::runtime_error("embedded database: " + pgdata_.string() +
                               " is being initialised by another process; try again");
    initdb();
  }
  // A postmaster that was killed (a zombie pg_ctl status calls running) left
  // lock files that PostgreSQL would refuse to start over.
  if (owner && !postmaster_running(pgdata_)) remove_stale_lock_files(pgdata_, pgdata_, kPort);
  if (!running()) {
    start();
  } else if (owner) {
    started_here_ = true;  // left running by a process that died: ours to stop
  }
  try {
    create_database();
  } catch (...) {
    stop();
    throw;
  }
  if (owner) supervise();
}

void EmbeddedPostgres::supervise() {
  if (!opt_.supervise || !started_here_) return;
  SupervisorHooks hooks;
  hooks.alive = [this] { return postmaster_running(pgdata_); };
  hooks.restart = [this] { restart_after_death(); };
  hooks.event = [this](const std::string& m) {
    if (opt_.on_event) opt_.on_event("embedded PostgreSQL in " + pgdata_.string() + ": " + m);
  };
  supervisor_ = std::make_unique<PostgresSupervisor>(std::move(hooks), opt_.supervise_period);
}

void EmbeddedPostgres::restart_after_death() {
  std::lock_guard lk(start_m_);
  if (!started_here_ || postmaster_running(pgdata_)) return;  // stopped meanwhile, or back already
  remove_stale_lock_files(pgdata_, pgdata_, kPort);
  start();
}


EmbeddedPostgres::~EmbeddedPostgres() {
  try {
    stop();
  } catch (...) {
    // Destructors must not throw; the next start reuses or recovers the cluster.
  }
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

std::string EmbeddedPostgres::conninfo() const {
  return conninfo_for(opt_.data_dir, opt_.database);
}

int EmbeddedPostgres::run(const std::vector<std::string>& args, std::string* output,
                          bool detach) const {
  std::vector<std::string> argv;
  if (::geteuid() == 0) {
    argv = {"/usr/sbin/runuser", "-u", opt_.run_as, "--"};
    if (!fs::exists(argv[0])) argv[0] = "/sbin/runuser";
  }
  argv.insert(argv.end(), args.begin(), args.end());
  // Built before fork(): the child only calls async-signal-safe functions.
  std::vector<std::string> env = server_environment();
  std::vector<char*> cargv;
  for (auto& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  std::vector<char*> cenv;
  for (auto& e : env) cenv.push_back(e.data());
  cenv.push_back(nullptr);
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("embedded database: pipe: ") + std::strerror(errno));
  pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw std::runtime_error(std::string("embedded database: fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // Child: own session (a terminal's Ctrl-C must not reach postgres
    // directly: strapgrav stops it in order), output to the pipe.
    if (detach) ::setsid();
    ::dup2(fds[1], 1);
    ::dup2(fds[1], 2);
    int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, 0);
    (void)!::chdir("/");
    ::execve(cargv[0], cargv.data(), cenv.data());
    const char* msg = "exec failed\n";
    (void)!::write(2, msg, std::strlen(msg));
    ::_exit(127);
  }
  ::close(fds[1]);
  std::string out;
  char buf[4096];
  for (;;) {
    ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n > 0) {
      out.append(buf, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    break;
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (output) *output = out;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

void EmbeddedPostgres::prepare_directory() {
  std::error_code ec;
  fs::create_directories(opt_.data_dir, ec);
  if (ec)
    throw std::runtime_error("embedded database: cannot create " + opt_.data_dir.string() + ": " +
                             ec.message());
  const bool root = ::geteuid() == 0;
  if (root) {
    // The postgres user must be able to reach <data>/pg: every ancestor needs
    // search permission for others; <data> itself is ours to adjust.
    struct stat st {};
    if (::stat(opt_.data_dir.c_str(), &st) == 0 && !(st.st_mode & S_IXOTH))
      ::chmod(opt_.data_dir.c_str(), (st.st_mode & 07777) | S_IXOTH);
    for (fs::path p = opt_.data_dir.parent_path(); !p.empty() && p != p.root_path();
         p = p.parent_path()) {
      if (::stat(p.c_str(), &st) == 0 && !(st.st_mode & S_IXOTH))
        throw std::runtime_error("embedded database: the '" + opt_.run_as + "' user cannot reach " +
                                 pgdata_.string() + " because " + p.string() +
                                 " is not searchable by others; choose another --data");
    }
  }
  if (!fs::exists(pgdata_)) {
    fs::create_directory(pgdata_, ec);
    if (ec)
      throw std::runtime_error("embedded database: cannot create " + pgdata_.string() + ": " +
                               ec.message());
  }
  ::chmod(pgdata_.c_str(), 0700);
  if (root) {
    Account a = lookup_user(opt_.run_as);
    struct stat st {};
    if (::stat(pgdata_.c_str(), &st) == 0 && st.st_uid != a.uid) chown_tree(pgdata_, a);
  }
}

void EmbeddedPostgres::initdb() {
  std::vector<std::string> args = {(opt_.bin_dir / "initdb").string(), "-D", pgdata_.string(),
                                   "-U", kSuperuser, "--auth=trust", "-E", "UTF8",
                                   "--no-locale"};
  if (!opt_.durable) args.push_back("--no-sync");
  std::string out;
  if (run(args, &out) != 0)
    throw std::runtime_error("embedded database: initdb in " + pgdata_.string() +
                             " failed: " + last_line(out));
  initialised_here_ = true;
  // Settings of the embedded cluster: Unix socket in PGDATA only, no TCP.
  std::ofstream conf(pgdata_ / "postgresql.conf", std::ios::app);
  conf << "\n# --- strapgrav embedded cluster ---\n"
       << "listen_addresses = ''\n"
       << "unix_socket_directories = '" << pgdata_.string() << "'\n"
       << "unix_socket_permissions = 0700\n"
       << "port = " << kPort << "\n"
       << "max_connections = 200\n"
       << "logging_collector = off\n";
  if (!opt_.durable)
    conf << "fsync = off\nsynchronous_commit = off\nfull_page_writes = off\n";
  if (!conf) throw std::runtime_error("embedded database: cannot write postgresql.conf");
  conf.close();
  if (::geteuid() == 0) chown_tree(pgdata_ / "postgresql.conf", lookup_user(opt_.run_as));
}

int EmbeddedPostgres::major_version() const {
  std::ifstream in(pgdata_ / "PG_VERSION");
  int v = 0;
  return in >> v ? v : 0;
}

bool EmbeddedPostgres::running() const {
  std::string out;
  return run({(opt_.bin_dir / "pg_ctl").string(), "-D", pgdata_.string(), "status"}, &out) == 0;
}

void EmbeddedPostgres::start() {
  std::string out;
  const fs::path log = pgdata_ / "server.log";
  std::vector<std::string> args = {(opt_.bin_dir / "pg_ctl").string(), "-D", pgdata_.string(), "-l",
                                   log.string(), "-w", "-t", std::to_string(opt_.start_timeout.count())};
  // Crash recovery first syncs the data directory; file by file (the default)
  // that took 4.7 s of a 6.6-s restart on the loaded 2-core machine, syncfs
  // (one call per file system, PostgreSQL >= 14: runtime-config-error-handling)
  // brought the restart to 0.6-1.1 s.
  if (opt_.durable && major_version() >= 14) {
    args.push_back("-o");
    args.push_back("-c recovery_init_sync_method=syncfs");
  }
  args.push_back("start");
  int rc = run(args, &out, true);
  if (rc != 0) {
    std::string tail;
    std::ifstream in(log);
    for (std::string line; std::getline(in, line);)
      if (!line.empty()) tail = line;
    throw std::runtime_error("embedded database: postgres did not start in " + pgdata_.string() +
                             ": " + last_line(out) + (tail.empty() ? "" : " (log: " + tail + ")"));
  }
  started_here_ = true;
}

void EmbeddedPostgres::create_database() {
  Connection c(conninfo_for(opt_.data_dir, "postgres"));
  Result r = c.exec("SELECT 1 FROM pg_database WHERE datname = $1", Params().text(opt_.database));
  if (r.rows() == 0) {
    try {
      c.exec("CREATE DATABASE " + quote_identifier(opt_.database));
    } catch (const DbError& e) {
      if (e.sqlstate() != "42P04") throw;  // created concurrently by another process
    }
  }
}

void EmbeddedPostgres::stop() {
  supervisor_.reset();  // no restart behind the stop
  std::lock_guard lk(start_m_);
  if (!started_here_) return;
  started_here_ = false;
  std::string out;
  int rc = run({(opt_.bin_dir / "pg_ctl").string(), "-D", pgdata_.string(), "-m", "fast", "-w",
                "-t", "60", "stop"},
               &out);
  if (rc != 0 && running())
    throw std::runtime_error("embedded database: pg_ctl stop failed: " + last_line(out));
}

}  // namespace strapgrav::db
