// The supervisor of the embedded server (db/postgres_supervisor.hpp) with a
// pretend server: it restarts a dead one, tries again after a failed start,
// and leaves a live one alone (issue 13, defect 6).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "db/postgres_supervisor.hpp"

using namespace std::chrono_literals;
using strapgrav::db::PostgresSupervisor;
using strapgrav::db::SupervisorHooks;

namespace {

/// Waits (event-driven, generous limit for a loaded machine) until `cond` holds.
template <class Cond>
bool eventually(Cond cond, std::chrono::milliseconds limit = 20s) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!cond()) {
    if (std::chrono::steady_clock::now() - t0 > limit) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

}  // namespace

TEST(PostgresSupervisor, RestartsADeadServerAfterFailedStartsAndLeavesALiveOneAlone) {
  std::atomic<bool> alive{true};
  std::atomic<int> starts{0};
  std::atomic<int> refuse{2};  // the first two starts fail (old backends still attached)
  std::mutex m;
  std::vector<std::string> events;
  SupervisorHooks h;
  h.alive = [&] { return alive.load(); };
  h.restart = [&] {
    ++starts;
    if (refuse-- > 0) throw std::runtime_error("pre-existing shared memory block is still in use");
    alive = true;
  };
  h.event = [&](const std::string& e) {
    std::lock_guard lk(m);
    events.push_back(e);
  };
  PostgresSupervisor s(h, 10ms, 40ms);
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(starts.load(), 0);  // alive: nothing to do
  alive = false;
  ASSERT_TRUE(eventually([&] { return s.restarts() == 1; }));
  EXPECT_EQ(starts.load(), 3);
  EXPECT_TRUE(alive.load());
  EXPECT_GT(s.last_recovery_s(), 0.0);
  {
    std::lock_guard lk(m);
    ASSERT_EQ(events.size(), 4u);  // died, two failed starts, running again
    EXPECT_NE(events[1].find("start attempt 1 failed: pre-existing shared memory"), std::string::npos) << events[1];
    EXPECT_NE(events[3].find("running again"), std::string::npos) << events[3];
    EXPECT_NE(events[3].find("attempt 3"), std::string::npos) << events[3];
  }
  // A second death is noticed too.
  alive = false;
  ASSERT_TRUE(eventually([&] { return s.restarts() == 2; }));
  s.stop();
  alive = false;
  std::this_thread::sleep_for(60ms);
  EXPECT_EQ(s.restarts(), 2);  // stopped: no restart behind a deliberate stop
}

TEST(PostgresSupervisor, StopEndsARestartLoopThatNeverSucceeds) {
  std::atomic<int> starts{0};
  SupervisorHooks h;
  h.alive = [] { return false; };
  h.restart = [&] {
    ++starts;
    throw std::runtime_error("no");
  };
  auto s = std::make_unique<PostgresSupervisor>(h, 5ms, 20ms);
  ASSERT_TRUE(eventually([&] { return starts.load() >= 2; }));
  const auto t0 = std::chrono::steady_clock::now();
  s.reset();  // joins
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
  EXPECT_GE(starts.load(), 2);
}
