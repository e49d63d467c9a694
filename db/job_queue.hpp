/**
 * @file job_queue.hpp
 * @brief The durable job queue in PostgreSQL.
 *
 * - claim(): a `FOR UPDATE SKIP LOCKED LIMIT 1` CTE takes the oldest ready
 *   job, increments its `attempt` and gives it a lease (`lease_expires`).
 *   `(id, attempt)` is the fencing token (Fence): every later write of that
 *   worker checks it together with `state = 'running'` and an unexpired lease.
 * - heartbeat(): renews the lease, records progress (stage, fraction) and
 *   reads the cancel flag; zero rows updated means the lease was lost.
 * - complete(): the fenced state change and the results commit in one
 *   transaction; a worker whose lease expired can never write results.
 * - rescue_expired(): jobs whose lease expired go back to the queue with a
 *   capped, jittered exponential backoff, or to `failed` after max_attempts.
 * - Every time is the database clock (now()); no transaction is held open
 *   while a job runs.
 * - enqueue() and cancel() send NOTIFY on channel kChannel ("queued",
 *   "cancel:<id>"); JobWaiter listens. Notifications are hints: workers also poll.
 */
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "db/connection.hpp"
#include "db/job_state.hpp"
#include "db/pool.hpp"

namespace strapgrav::db {

/// NOTIFY channel of the queue.
inline constexpr const char* kJobChannel = "strapgrav_jobs";

/// What to queue.
struct JobSpec {
  std::optional<std::int64_t> flight_id;       ///< flight processed (NULL for jobs without one)
  std::string org = "default";                 ///< organization owning the job
  std::string kind = "process";                ///< job kind (the runner dispatches on it)
  std::string config_json = "{}";              ///< processing configuration (JSON text)
  std::optional<std::int64_t> calibration_id;  ///< calibration to apply, if any
  int max_attempts = 3;                        ///< failed attempts before the job is failed
};

/// The fencing token of one attempt.
struct Fence {
  std::int64_t job_id = 0;  ///< job id
  int attempt = 0;          ///< attempt number given by claim()
};

/// A job claimed by a worker.
struct ClaimedJob {
  Fence fence;                                 ///< fencing token of this attempt
  std::optional<std::int64_t> flight_id;       ///< flight, if any
  std::string org;                             ///< organization
  std::string kind;                            ///< job kind
  std::string config_json;                     ///< configuration (JSON text)
  std::optional<std::int64_t> calibration_id;  ///< calibration, if any
  int failures = 0;                            ///< failed attempts before this one
  int max_attempts = 0;                        ///< bound on failed attempts
};

/// The visible state of a job.
struct JobStatus {
  std::int64_t id = 0;                    ///< job id
  std::optional<std::int64_t> flight_id;  ///< flight, if any
  std::string org;                        ///< organization
  std::string kind;                       ///< job kind
  JobState state = JobState::Queued;     ///< where the job is
  double progress = 0;                    ///< 0..1
  std::string stage;                      ///< current stage name
  std::optional<std::string> error;       ///< last error message
  int attempt = 0;                        ///< claims so far
  int failures = 0;                       ///< failed attempts so far
  int max_attempts = 0;                   ///< bound on failed attempts
  bool cancel_requested = false;          ///< cancel was asked
  std::string created_at;                 ///< ISO 8601 (database clock)
  std::optional<std::string> started_at;  ///< ISO 8601 of the latest claim
  std::optional<std::string> finished_at; ///< ISO 8601 of the final state
  std::optional<std::string> lease_owner; ///< worker holding the lease
};

/// One entry of a job's log.
struct JobEvent {
  std::string at;       ///< ISO 8601 (database clock)
  int attempt = 0;      ///< attempt it belongs to
  std::string kind;     ///< queued, claimed, progress, succeeded, failed, retry, rescued, cancelled, released, log
  std::string message;  ///< free text
};

/// Timing of leases and retries.
struct QueueOptions {
  double lease_s = 60;           ///< lease length given by claim() and heartbeat()
  double backoff_base_s = 5;     ///< first retry delay (before jitter)
  double backoff_cap_s = 600;    ///< longest retry delay
};

/// Result of a heartbeat.
enum class Heartbeat {
  Ok,               ///< lease renewed
  CancelRequested,  ///< lease renewed, but the job should stop: cancel was asked
  LeaseLost,        ///< zero rows updated: the job was taken away; stop, write nothing
};

/// Result of complete().
enum class Completion {
  Succeeded,  ///< results stored, job succeeded
  Cancelled,  ///< cancel was asked first: nothing stored (call finish_cancelled)
  LeaseLost,  ///< fencing refused: nothing stored
};

/// Queue operations; thread-safe (each call borrows a pool connection).
class JobQueue {
 public:
  /// @param pool connections; @param options lease and retry timing
  JobQueue(Pool& pool, QueueOptions options = {});

  /// Queues a job and notifies listeners; returns its id.
  std::int64_t enqueue(const JobSpec& spec);
  /// Queues a job inside the caller's transaction (NOTIFY is sent on commit).
  static std::int64_t enqueue(Connection& c, const JobSpec& spec);
  /// Claims the oldest ready job for `owner`, or nothing when none is ready.
  std::optional<ClaimedJob> claim(const std::string& owner);
  /// Renews the lease and writes progress; see Heartbeat.
  Heartbeat heartbeat(const Fence& f, double progress, const std::string& stage);
  /**
   * @brief Marks the attempt succeeded and runs `store(connection)` in the same
   *        transaction; both happen only if the fence still holds.
   * An exception from `store` rolls everything back and propagates.
   */
  Completion complete(const Fence& f, const std::function<void(Connection&)>& store);
  /**
   * @brief Records a failed attempt: re-queued with backoff when `retryable` and
   *        attempts remain, else failed (cancelled when cancel was asked).
   *        Returns the new state, or std::nullopt when the fence no longer holds.
   */
  std::optional<JobState> fail(const Fence& f, const std::string& message, bool retryable);
  /// Marks a running job cancelled (after the worker stopped); false if the fence fails.
  bool finish_cancelled(const Fence& f);
  /// Hands a running job back to the queue without counting a failure (shutdown).
  bool release(const Fence& f);
  /**
   * @brief Asks a job to stop: a queued job is cancelled at once, a running one
   *        gets its cancel flag (and a NOTIFY). Returns the state after the
   *        call, or std::nullopt when there is no such job.
   */
  std::optional<JobState> cancel(std::int64_t job_id);
  /// Returns expired leases to the queue (or failed/cancelled); returns how many.
  int rescue_expired();
  /// Current state of a job.
  std::optional<JobStatus> status(std::int64_t job_id);
  /// A job's log, oldest first (at most `limit` entries).
  std::vector<JobEvent> events(std::int64_t job_id, int limit = 1000);
  /// Appends to a job's log (not fenced: logs of stale attempts stay visible as such).
  void log(const Fence& f, const std::string& kind, const std::string& message);
  /// Number of jobs in a state (for metrics and tests).
  long count(JobState state);
  /// The options in force.
  [[nodiscard]] const QueueOptions& options() const noexcept { return opt_; }

 private:
  Pool& pool_;
  QueueOptions opt_;
};

/**
 * @brief A dedicated LISTEN connection on kJobChannel; reconnects after
 *        failures. Not thread-safe: one thread waits on it.
 */
class JobWaiter {
 public:
  /// Connects and LISTENs; throws DbError when the first connection fails.
  explicit JobWaiter(std::string conninfo);
  /**
   * @brief Waits up to `timeout` for notifications; returns their payloads
   *        (empty on time-out). After a lost connection it reconnects (the
   *        caller should poll then: notifications may have been missed).
   */
  std::vector<std::string> wait(std::chrono::milliseconds timeout);

 private:
  std::string conninfo_;
  std::unique_ptr<Connection> conn_;
  void connect();
};

}  // namespace strapgrav::db
