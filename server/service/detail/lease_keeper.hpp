/**
 * @file lease_keeper.hpp
 * @brief The heartbeat of one running job (WorkerPool::run_job): a thread
 *        that renews the lease every heartbeat period, or at once when
 *        poked (a cancel notification), writes the progress and reads the
 *        cancel flag, and asks the runner to stop when the job was
 *        cancelled or the lease is lost.
 */
#pragma once

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "db/job_queue.hpp"
#include "server/service/job_runner.hpp"

namespace strapgrav::server::detail {

/// Keeps the lease of one attempt alive while its runner works (see the file comment).
class LeaseKeeper {
 public:
  /**
   * @param queue the queue the job was claimed from; @param fence its attempt
   * @param ctx the runner's context (progress read, stop requested here)
   * @param heartbeat_s heartbeat period; @param lease_s lease length
   * @param tag "job N attempt K", for the log
   */
  LeaseKeeper(db::JobQueue& queue, db::Fence fence, std::shared_ptr<JobContext> ctx, double heartbeat_s,
              double lease_s, std::string tag);
  /// Stops the thread (see stop()).
  ~LeaseKeeper();
  LeaseKeeper(const LeaseKeeper&) = delete;
  LeaseKeeper& operator=(const LeaseKeeper&) = delete;

  /// Starts the heartbeat thread.
  void start();
  /// Forces a heartbeat now (from any thread).
  void poke();
  /// Ends the heartbeat thread and waits for it; idempotent.
  void stop();

 private:
  db::JobQueue& queue_;
  const db::Fence fence_;
  const std::shared_ptr<JobContext> ctx_;
  const double heartbeat_s_;
  const double lease_s_;
  const std::string tag_;
  std::mutex m_;
  std::condition_variable cv_;
  bool done_ = false;
  bool poked_ = false;
  std::thread thread_;

  /// The heartbeat loop (the thread's body).
  void run();
  /**
   * One heartbeat, given until `deadline` (the end of the lease as this
   * worker counts it): its outcome, or the statement's exception; when the
   * deadline passes first (the statement hangs in a cut network), the job
   * is stopped (lease lost) and std::nullopt returned once the statement
   * ended.
   */
  std::optional<db::Heartbeat> beat_before(std::chrono::steady_clock::time_point deadline);
};

}  // namespace strapgrav::server::detail
