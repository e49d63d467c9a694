/**
 * @file process_sample.hpp
 * @brief What a soak test watches of a running process, read from /proc
 *        (proc(5)): its resident set (VmRSS of /proc/PID/status) and its
 *        open file descriptors (the entries of /proc/PID/fd).
 */
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace strapgrav::testing {

/// VmRSS of process `pid` in KiB (-1 when it cannot be read: the process is gone).
inline long rss_kib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));  // "VmRSS:   12345 kB"
  return -1;
}

/// Open file descriptors of process `pid` (-1 when they cannot be listed).
inline long open_fds(pid_t pid) {
  std::error_code ec;
  std::filesystem::directory_iterator it("/proc/" + std::to_string(pid) + "/fd", ec);
  if (ec) return -1;
  long n = 0;
  for (; it != std::filesystem::directory_iterator(); it.increment(ec)) {
    if (ec) return -1;
    ++n;
  }
  return n;
}

}  // namespace strapgrav::testing
