#include "db/postgres_supervisor.hpp"

#include <algorithm>
#include <cstdio>
#include <exception>

namespace strapgrav::db {

using namespace std::chrono;

PostgresSupervisor::PostgresSupervisor(SupervisorHooks hooks, milliseconds period, milliseconds max_backoff)
    : hooks_(std::move(hooks)), period_(period), max_backoff_(std::max(max_backoff, period)) {
  thread_ = std::thread([this] { run(); });
}

PostgresSupervisor::~PostgresSupervisor() { stop(); }

void PostgresSupervisor::stop() {
  {
    std::lock_guard lk(m_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

double PostgresSupervisor::last_recovery_s() const {
  std::lock_guard lk(m_);
  return last_recovery_s_;
}

bool PostgresSupervisor::sleep(milliseconds d) {
  std::unique_lock lk(m_);
  return !cv_.wait_for(lk, d, [&] { return stopping_; });
}

void PostgresSupervisor::tell(const std::string& message) const {
  if (hooks_.event) hooks_.event(message);
}

void PostgresSupervisor::run() {
  while (sleep(period_)) {
    bool alive = true;
    try {
      alive = hooks_.alive();
    } catch (const std::exception&) {
      alive = true;  // cannot tell: look again next period rather than start a second server
    }
    if (!alive && !recover()) return;
  }
}

bool PostgresSupervisor::recover() {
  tell("the server is not running; starting it again (PostgreSQL recovers from its write-ahead log)");
  const auto t0 = steady_clock::now();
  milliseconds backoff = period_;
  for (int attempt = 1;; ++attempt) {
    try {
      hooks_.restart();
      const double took = duration<double>(steady_clock::now() - t0).count();
      {
        std::lock_guard lk(m_);
        last_recovery_s_ = took;
      }
      ++restarts_;
      char text[96];
      std::snprintf(text, sizeof text, "running again after %.2f s (attempt %d)", took, attempt);
      tell(text);
      return true;
    } catch (const std::exception& e) {
      tell(std::string("start attempt ") + std::to_string(attempt) + " failed: " + e.what() +
           "; trying again in " + std::to_string(backoff.count()) + " ms");
    }
    if (!sleep(backoff)) return false;
    backoff = std::min(max_backoff_, backoff * 2);
  }
}

}  // namespace strapgrav::db
