/**
 * @file job_runner.hpp
 * @brief What the worker pool and a job runner agree on: the JobContext a
 *        runner sees of its claimed job (scratch directory, progress, stop
 *        requests), the JobRunner signature, and the errors by which a
 *        runner reports that it stopped or that retrying cannot help.
 */
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>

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
  /// Records progress (a fraction below one already recorded keeps the
  /// higher: progress never goes backwards within an attempt); written to
  /// the database with the next heartbeat,
  /// and at once when the stage changes (the stage listener), so that a
  /// short job's stages are seen though the heartbeat is 10 s.
  void progress(const std::string& stage, double fraction);
  /// Called (outside the context's lock) whenever progress() changes the
  /// stage; empty: none. Set by the worker pool to poke its heartbeat.
  void on_stage_change(std::function<void()> listener);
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
  std::function<void()> stage_listener_;
};

/// Runs one job; returns its results or throws (JobStopped, PermanentJobError, anything else: retryable).
using JobRunner = std::function<db::JobResults(JobContext&)>;

}  // namespace strapgrav::server
