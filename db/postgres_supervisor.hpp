/**
 * @file postgres_supervisor.hpp
 * @brief A thread that watches a server process and restarts it when it
 *        died: the embedded launcher's answer to a postmaster killed under
 *        the service (issue 13, defect 6). Crash recovery (WAL replay) is
 *        PostgreSQL's own on that start; the pools reconnect by themselves.
 *
 * The check runs every `period` (a /proc read, no connection); a failed
 * restart (e.g. a backend of the killed server still holds the shared
 * memory) is tried again after a backoff doubling from `period` up to
 * `max_backoff`, until the server runs or the supervisor is stopped.
 */
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace strapgrav::db {

/// What the supervisor does; every hook is called on its thread.
struct SupervisorHooks {
  std::function<bool()> alive;                    ///< true while the server runs (cheap: called every period)
  std::function<void()> restart;                  ///< starts the server again; throws when it did not start
  std::function<void(const std::string&)> event;  ///< one-line messages ("… died; restarting", …); may be empty
};

/// The watching thread (see the file comment); stopped and joined by stop() or the destructor.
class PostgresSupervisor {
 public:
  /// Starts watching at once.
  PostgresSupervisor(SupervisorHooks hooks, std::chrono::milliseconds period,
                     std::chrono::milliseconds max_backoff = std::chrono::seconds(5));
  ~PostgresSupervisor();
  PostgresSupervisor(const PostgresSupervisor&) = delete;
  PostgresSupervisor& operator=(const PostgresSupervisor&) = delete;

  /// Stops watching (a restart under way finishes first); idempotent.
  void stop();
  /// Restarts that succeeded so far.
  [[nodiscard]] int restarts() const noexcept { return restarts_; }
  /// Seconds the last restart took, from noticing the death to the server running (0: none yet).
  [[nodiscard]] double last_recovery_s() const;

 private:
  SupervisorHooks hooks_;
  std::chrono::milliseconds period_;
  std::chrono::milliseconds max_backoff_;
  std::atomic<int> restarts_{0};
  mutable std::mutex m_;
  std::condition_variable cv_;
  bool stopping_ = false;
  double last_recovery_s_ = 0;
  std::thread thread_;

  void run();
  /// Restarts until it works or stop(); false when stopped first.
  bool recover();
  /// Waits `d` or until stop(); false when stopping.
  bool sleep(std::chrono::milliseconds d);
  void tell(const std::string& message) const;
};

}  // namespace strapgrav::db
