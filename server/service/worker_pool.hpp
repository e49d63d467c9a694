/**
 * @file worker_pool.hpp
 * @brief The worker pool: threads that claim jobs from the PostgreSQL queue,
 *        run them with a JobRunner, keep their leases alive by heartbeat and
 *        commit results with the fenced completion.
 *
 * Per process: N worker threads, one listener thread holding a dedicated
 * LISTEN connection (wakes idle workers on "queued", forces an immediate
 * heartbeat on "cancel:<id>") that also runs the rescuer periodically, and
 * one heartbeat thread per running job. Polling (poll interval) is the
 * fallback when notifications are missed.
 *
 * Stopping: the pool stops claiming, lets running jobs finish for the grace
 * period, then asks their runners to stop and hands the jobs back to the
 * queue (JobQueue::release) so another worker takes them at once.
 */
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "db/job_queue.hpp"
#include "db/pool.hpp"
#include "db/results.hpp"
#include "server/service/job_runner.hpp"

namespace strapgrav::server {

/// Timing and size of the pool.
struct WorkerOptions {
  int workers = 2;                              ///< concurrent jobs in this process
  double lease_s = 60;                          ///< lease length (a dead worker's job waits at most this)
  double heartbeat_s = 10;                      ///< heartbeat period (< lease_s / 3)
  double poll_s = 2;                            ///< idle polling period (fallback for NOTIFY)
  double rescue_s = 5;                          ///< rescuer period
  double backoff_base_s = 10;                   ///< first retry delay
  double backoff_cap_s = 600;                   ///< longest retry delay
  std::string name;                             ///< worker name (default host:pid)
  std::filesystem::path work_root;              ///< scratch root (serve: DATA/work; default: system temp/strapgrav-work)
  std::chrono::milliseconds shutdown_grace{30000};  ///< running jobs may finish within this on stop
};

/**
 * @brief Removes the job directories under `root` (named JOB-ATTEMPT-PID by
 *        the pool) whose process no longer runs: what a killed worker left
 *        behind (a job's copy of a 150-MB IMU file). Directories of live
 *        processes (other workers sharing the root) and anything not named
 *        so are kept.
 * @return the directories removed
 */
std::vector<std::filesystem::path> remove_stale_work_directories(const std::filesystem::path& root);

/// The worker pool (see the file comment).
class WorkerPool {
 public:
  /// @param pool database (needs workers × 2 + 2 connections); @param runner the job runner
  WorkerPool(db::Pool& pool, WorkerOptions options, JobRunner runner);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// Starts the threads; throws DbError when the LISTEN connection fails.
  void start();
  /// Stops (see the file comment); blocks until every thread ended; idempotent.
  void stop();
  /// Jobs running now.
  [[nodiscard]] int running() const;
  /// The worker name used as lease owner.
  [[nodiscard]] const std::string& name() const noexcept { return opt_.name; }

 private:
  db::Pool& pool_;
  WorkerOptions opt_;
  JobRunner runner_;
  db::JobQueue queue_;
  std::atomic<bool> stopping_{false};
  mutable std::mutex m_;
  std::condition_variable wake_;
  std::uint64_t wake_gen_ = 0;
  std::map<std::int64_t, std::shared_ptr<JobContext>> running_;
  std::map<std::int64_t, std::function<void()>> pokes_;
  std::vector<std::thread> threads_;
  std::thread listener_;
  bool started_ = false;
  bool stopped_ = false;

  /// What one run of the runner gave: its results, or the exception it threw.
  struct Attempt {
    db::JobResults results;     ///< the products (when no error)
    std::exception_ptr error;   ///< the runner's exception, if any
    bool permanent = false;     ///< the exception was a PermanentJobError
  };

  void work_loop(int slot);
  void listen_loop();
  /// One claimed job: scratch directory, heartbeat, the runner, the outcome.
  void run_job(const db::ClaimedJob& job);
  /// Runs the runner, catching what it throws.
  Attempt run_attempt(JobContext& ctx) const;
  /// Commits the outcome of an attempt: results, cancellation, hand-back or failure.
  void finish_attempt(const db::ClaimedJob& job, const JobContext& ctx, const Attempt& attempt,
                      const std::string& tag);
};

}  // namespace strapgrav::server
