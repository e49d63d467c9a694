/**
 * @file child_process.hpp
 * @brief Processes of the fault-injection tests: start one with its output
 *        in a log file, wait for it (bounded), wait for a port file or a
 *        line, read a file whole, and run a PostgreSQL tool (pg_ctl) as the
 *        system user `postgres` when the tests run as root (as the embedded
 *        launcher does).
 */
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace strapgrav::testing {

/// Starts `argv` with stdout and stderr appended to `log`; returns its pid.
inline pid_t spawn_logged(const std::vector<std::string>& argv, const std::filesystem::path& log) {
  pid_t pid = ::fork();
  if (pid == 0) {
    int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    int devnull = ::open("/dev/null", O_RDONLY);
    ::dup2(devnull, 0);
    std::vector<char*> a;
    for (auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    ::execv(a[0], a.data());
    ::_exit(127);
  }
  return pid;
}

/// Runs `argv` (stdout and stderr inherited) to its end: its exit code, or 128 when it died of a signal.
inline int run_to_exit(const std::vector<std::string>& argv) {
  pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> a;
    for (auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    ::execv(a[0], a.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

/// Waits up to `limit` for `pid` to exit: its exit code, 128 + signal, or -1 (then SIGKILL'd).
inline int wait_exit(pid_t pid, std::chrono::seconds limit) {
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  while (std::chrono::steady_clock::now() - t0 < limit) {
    if (::waitpid(pid, &status, WNOHANG) == pid)
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return -1;
}

/// Polls `cond` every 20 ms until it holds or `limit` passed; returns whether it held.
inline bool eventually(const std::function<bool()>& cond, std::chrono::milliseconds limit) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!cond()) {
    if (std::chrono::steady_clock::now() - t0 > limit) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

/// The whole content of a file (empty when it cannot be read).
inline std::string read_whole(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Waits up to `limit` for a port number in `file` (`serve --port-file`); 0 when none came.
inline unsigned short wait_port(const std::filesystem::path& file, std::chrono::seconds limit) {
  unsigned short port = 0;
  eventually([&] {
    std::ifstream in(file);
    int p = 0;
    if (in >> p && p > 0) port = static_cast<unsigned short>(p);
    return port != 0;
  }, limit);
  return port;
}

/// Runs a PostgreSQL tool (as `postgres` when root, like the embedded launcher); its exit code.
inline int run_pg_tool(std::vector<std::string> argv, const std::filesystem::path& log) {
  if (::geteuid() == 0) {
    const std::string runuser = std::filesystem::exists("/usr/sbin/runuser") ? "/usr/sbin/runuser" : "/sbin/runuser";
    argv.insert(argv.begin(), {runuser, "-u", "postgres", "--"});
  }
  return wait_exit(spawn_logged(argv, log), std::chrono::seconds(120));
}

}  // namespace strapgrav::testing
