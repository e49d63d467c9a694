// A worker process for the integration tests: the product WorkerPool with
// the test runner. Usage: sg_test_worker CONNINFO LEASE_S HEARTBEAT_S RUNS_FILE
// Runs until SIGTERM/SIGINT (then stops gracefully) or SIGKILL.
#include <signal.h>

#include <iostream>

#include "db/pool.hpp"
#include "server/service/worker_pool.hpp"
#include "tests/integration/test_runner.hpp"

int main(int argc, char** argv) {
  if (argc != 5) {
    std::cerr << "usage: sg_test_worker CONNINFO LEASE_S HEARTBEAT_S RUNS_FILE\n";
    return 2;
  }
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  strapgrav::db::Pool pool(argv[1], 8);
  strapgrav::server::WorkerOptions o;
  o.workers = 1;
  o.lease_s = std::stod(argv[2]);
  o.heartbeat_s = std::stod(argv[3]);
  o.poll_s = 0.2;
  o.rescue_s = 0.2;
  o.backoff_base_s = 0.05;
  o.backoff_cap_s = 0.1;
  o.shutdown_grace = std::chrono::milliseconds(200);
  strapgrav::server::WorkerPool workers(pool, o, strapgrav::testing::make_test_runner(argv[4]));
  workers.start();
  std::cout << "ready" << std::endl;
  int sig = 0;
  sigwait(&set, &sig);
  workers.stop();
  return 0;
}
