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
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "db/job_queue.hpp"
#include "db/pool.hpp"
#include "db/results.hpp"

namespace strapgrav::server {

/// Why a running job was asked to stop.
enum class StopReason {
  None,       ///< keep going
  Cancelled,  ///< a user cancelled the job
  LeaseLost,  ///< the lease was lost (another worker may have the job): write nothing
  Shutdown,   ///< the worker is stopping: the job is handed back
};

/// Thrown by a runner that stopped because JobContext::stop_requested() became true.
class JobStopped : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Thrown by a runner for a failure that retrying cannot fix (bad input).
class PermanentJobError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a runner sees of its job.
class JobContext {
 public:
  /// @param job the claimed job; @param pool database; @param work_dir private scratch directory
  JobContext(db::ClaimedJob job, db::Pool& pool, std::filesystem::path work_dir);
  /// The claimed job (fencing token, flight, config, calibration).
  [[nodiscard]] const db::ClaimedJob& job() const noexcept { return job_; }
  /// Database connections (for reading inputs; never for writing results).
  [[nodiscard]] db::Pool& pool() const noexcept { return pool_; }
  /// A scratch directory of this attempt, removed when the attempt ends.
  [[nodiscard]] const std::filesystem::path& work_dir() const noexcept { return dir_; }
  /// Records progress; written to the database with the next heartbeat.
  void progress(const std::string& stage, double fraction);
  /// True once the job should stop (cancel, lease lost, shutdown).
  [[nodiscard]] bool stop_requested() const noexcept { return reason_.load() != StopReason::None; }
  /// Throws JobStopped when stop_requested().
  void check_stop() const;
  /// The reason to stop (None while running normally).
  [[nodiscard]] StopReason stop_reason() const noexcept { return reason_.load(); }
  /// Asks the runner to stop (the first reason wins).
  void request_stop(StopReason r) noexcept;
  /// Current stage and fraction (for the heartbeat).
  std::pair<std::string, double> snapshot() const;

 private:
  db::ClaimedJob job_;
  db::Pool& pool_;
  std::filesystem::path dir_;
  std::atomic<StopReason> reason_{StopReason::None};
  mutable std::mutex m_;
  std::string stage_ = "starting";
  double fraction_ = 0;
};

/// Runs one job; returns its results or throws (JobStopped, PermanentJobError, anything else: retryable).
using JobRunner = std::function<db::JobResults(JobContext&)>;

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
  std::filesystem::path work_root;              ///< scratch root (default: system temp)
  std::chrono::milliseconds shutdown_grace{30000};  ///< running jobs may finish within this on stop
};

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

  void work_loop(int slot);
  void listen_loop();
  void run_job(const db::ClaimedJob& job);
};

}  // namespace strapgrav::server
