#include "db/job_queue.hpp"

#include "db/storable_text.hpp"

#include <thread>

namespace strapgrav::db {

namespace {

// Condition under which a worker's fencing token still holds.
constexpr const char* kFence =
    " id = $1 AND attempt = $2 AND state = 'running' AND lease_expires > now() ";

// Retry delay after the n-th failure (n = failures before it, from 0):
// min(cap, base * 2^n), scaled by a jitter factor in [0.5, 1).
constexpr const char* kBackoff =
    " now() + make_interval(secs => least($CAP::float8, $BASE::float8 * power(2, least(failures, 30)))"
    " * (0.5 + random() * 0.5)) ";

std::string with_backoff(std::string sql, const QueueOptions& o) {
  std::string b = kBackoff;
  auto put = [&](const std::string& key, double v) {
    for (auto p = b.find(key); p != std::string::npos; p = b.find(key))
      b.replace(p, key.size(), std::to_string(v));
  };
  put("$CAP", o.backoff_cap_s);
  put("$BASE", o.backoff_base_s);
  for (auto p = sql.find("BACKOFF"); p != std::string::npos; p = sql.find("BACKOFF"))
    sql.replace(p, 7, b);
  return sql;
}

// Messages and stages come from child processes and may quote file bytes:
// stored as storable_text (db/storable_text.hpp) so that recording a failure
// cannot itself fail.
void add_event(Connection& c, std::int64_t job, int attempt, const std::string& kind,
               const std::string& message) {
  c.exec("INSERT INTO job_events (job_id, attempt, kind, message) VALUES ($1, $2, $3, $4)",
         Params().int64(job).int64(attempt).text(kind).text(storable_text(message)));
}

constexpr const char* kStatusColumns =
    "id, flight_id, org, kind, state, progress, stage, error, attempt, failures, max_attempts,"
    " cancel_requested, to_char(created_at AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"'),"
    " to_char(started_at AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"'),"
    " to_char(finished_at AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"'), lease_owner";

/// The job state in row `i`, column `col` (the `jobs.state` text).
JobState state_at(const Result& r, int i, int col) {
  const std::string name = r.text(i, col);
  const std::optional<JobState> s = parse_job_state(name);
  if (!s) throw DbError("jobs.state: unknown job state '" + name + "'");
  return *s;
}

JobStatus read_status(const Result& r, int i) {
  JobStatus s;
  s.id = r.int64(i, 0);
  if (!r.is_null(i, 1)) s.flight_id = r.int64(i, 1);
  s.org = r.text(i, 2);
  s.kind = r.text(i, 3);
  s.state = state_at(r, i, 4);
  s.progress = r.real(i, 5);
  s.stage = r.text(i, 6);
  s.error = r.optional_text(i, 7);
  s.attempt = static_cast<int>(r.int64(i, 8));
  s.failures = static_cast<int>(r.int64(i, 9));
  s.max_attempts = static_cast<int>(r.int64(i, 10));
  s.cancel_requested = r.boolean(i, 11);
  s.created_at = r.text(i, 12);
  s.started_at = r.optional_text(i, 13);
  s.finished_at = r.optional_text(i, 14);
  s.lease_owner = r.optional_text(i, 15);
  return s;
}

}  // namespace

JobQueue::JobQueue(Pool& pool, QueueOptions options) : pool_(pool), opt_(options) {}

std::int64_t JobQueue::enqueue(Connection& c, const JobSpec& s) {
  Result r = c.exec(
      "INSERT INTO jobs (flight_id, org, kind, config, calibration_id, max_attempts)"
      " VALUES ($1, $2, $3, $4::jsonb, $5, $6) RETURNING id",
      Params()
          .optional_int64(s.flight_id)
          .text(s.org)
          .text(s.kind)
          .text(s.config_json)
          .optional_int64(s.calibration_id)
          .int64(s.max_attempts < 1 ? 1 : s.max_attempts));
  std::int64_t id = r.int64(0, 0);
  add_event(c, id, 0, "queued", "");
  c.exec("SELECT pg_notify($1, 'queued')", Params().text(kJobChannel));
  return id;
}

std::int64_t JobQueue::enqueue(const JobSpec& s) {
  auto c = pool_.acquire();
  Transaction tx(*c);
  std::int64_t id = enqueue(*c, s);
  tx.commit();
  return id;
}

std::optional<ClaimedJob> JobQueue::claim(const std::string& owner) {
  auto c = pool_.acquire();
  Result r = c->exec(
      "WITH next AS ("
      "  SELECT id FROM jobs"
      "  WHERE state = 'queued' AND run_after <= now() AND NOT cancel_requested"
      "  ORDER BY run_after, id"
      "  FOR UPDATE SKIP LOCKED LIMIT 1),"
      " claimed AS ("
      "  UPDATE jobs j SET state = 'running', attempt = j.attempt + 1, lease_owner = $1,"
      "   lease_expires = now() + make_interval(secs => $2::float8), started_at = now(),"
      "   updated_at = now(), progress = 0, stage = 'starting'"
      "  FROM next WHERE j.id = next.id"
      "  RETURNING j.id, j.attempt, j.flight_id, j.org, j.kind, j.config::text, j.calibration_id,"
      "   j.failures, j.max_attempts),"
      " ev AS (INSERT INTO job_events (job_id, attempt, kind, message)"
      "  SELECT id, attempt, 'claimed', $1 FROM claimed)"
      " SELECT * FROM claimed",
      Params().text(owner).real(opt_.lease_s));
  if (r.rows() == 0) return std::nullopt;
  ClaimedJob j;
  j.fence = {r.int64(0, 0), static_cast<int>(r.int64(0, 1))};
  if (!r.is_null(0, 2)) j.flight_id = r.int64(0, 2);
  j.org = r.text(0, 3);
  j.kind = r.text(0, 4);
  j.config_json = r.text(0, 5);
  if (!r.is_null(0, 6)) j.calibration_id = r.int64(0, 6);
  j.failures = static_cast<int>(r.int64(0, 7));
  j.max_attempts = static_cast<int>(r.int64(0, 8));
  return j;
}

Heartbeat JobQueue::heartbeat(const Fence& f, double progress, const std::string& stage) {
  auto c = pool_.acquire();
  Result r = c->exec(std::string("UPDATE jobs SET lease_expires = now() + make_interval(secs => $3::float8),"
                                 " progress = greatest(0, least(1, $4::float8)), stage = $5, updated_at = now()"
                                 " WHERE") + kFence + "RETURNING cancel_requested",
                     Params().int64(f.job_id).int64(f.attempt).real(opt_.lease_s).real(progress).text(storable_text(stage)));
  if (r.rows() == 0) return Heartbeat::LeaseLost;
  return r.boolean(0, 0) ? Heartbeat::CancelRequested : Heartbeat::Ok;
}

Completion JobQueue::complete(const Fence& f, const std::function<void(Connection&)>& store) {
  auto c = pool_.acquire();
  Transaction tx(*c);
  // The fenced update takes the row lock first: a concurrent rescuer waits
  // for this transaction, and sees the final state.
  Result r = c->exec(std::string("UPDATE jobs SET state = 'succeeded', progress = 1, stage = 'done',"
                                 " error = NULL, finished_at = now(), updated_at = now(),"
                                 " lease_owner = NULL, lease_expires = NULL"
                                 " WHERE") + kFence + "AND NOT cancel_requested RETURNING id",
                     Params().int64(f.job_id).int64(f.attempt));
  if (r.rows() == 0) {
    tx.rollback();
    Result s = c->exec(std::string("SELECT cancel_requested FROM jobs WHERE") + kFence,
                       Params().int64(f.job_id).int64(f.attempt));
    return s.rows() == 1 && s.boolean(0, 0) ? Completion::Cancelled : Completion::LeaseLost;
  }
  if (store) store(*c);
  add_event(*c, f.job_id, f.attempt, "succeeded", "");
  tx.commit();
  return Completion::Succeeded;
}

std::optional<JobState> JobQueue::fail(const Fence& f, const std::string& message, bool retryable) {
  auto c = pool_.acquire();
  Transaction tx(*c);
  Result r = c->exec(
      with_backoff(std::string("UPDATE jobs SET failures = failures + 1,"
                               " state = CASE WHEN cancel_requested THEN 'cancelled'"
                               "   WHEN $3 AND failures + 1 < max_attempts THEN 'queued' ELSE 'failed' END,"
                               " run_after = CASE WHEN $3 AND failures + 1 < max_attempts THEN BACKOFF ELSE run_after END,"
                               " finished_at = CASE WHEN $3 AND failures + 1 < max_attempts AND NOT cancel_requested"
                               "   THEN NULL ELSE now() END,"
                               " error = $4, lease_owner = NULL, lease_expires = NULL, updated_at = now()"
                               " WHERE") + kFence + "RETURNING state",
                   opt_),
      Params().int64(f.job_id).int64(f.attempt).boolean(retryable).text(storable_text(message)));
  if (r.rows() == 0) return std::nullopt;
  const JobState state = state_at(r, 0, 0);
  add_event(*c, f.job_id, f.attempt, state == JobState::Queued ? "retry" : to_string(state), message);
  tx.commit();
  return state;
}

bool JobQueue::finish_cancelled(const Fence& f) {
  auto c = pool_.acquire();
  Transaction tx(*c);
  Result r = c->exec(std::string("UPDATE jobs SET state = 'cancelled', finished_at = now(), updated_at = now(),"
                                 " lease_owner = NULL, lease_expires = NULL, cancel_requested = true"
                                 " WHERE") + kFence + "RETURNING id",
                     Params().int64(f.job_id).int64(f.attempt));
  if (r.rows() == 0) return false;
  add_event(*c, f.job_id, f.attempt, "cancelled", "stopped by the worker");
  tx.commit();
  return true;
}

bool JobQueue::release(const Fence& f) {
  auto c = pool_.acquire();
  Transaction tx(*c);
  Result r = c->exec(std::string("UPDATE jobs SET state = CASE WHEN cancel_requested THEN 'cancelled' ELSE 'queued' END,"
                                 " finished_at = CASE WHEN cancel_requested THEN now() ELSE NULL END,"
                                 " run_after = now(), lease_owner = NULL, lease_expires = NULL,"
                                 " stage = 'queued', progress = 0, updated_at = now()"
                                 " WHERE") + kFence + "RETURNING state",
                     Params().int64(f.job_id).int64(f.attempt));
  if (r.rows() == 0) return false;
  add_event(*c, f.job_id, f.attempt, "released", "handed back by a stopping worker");
  c->exec("SELECT pg_notify($1, 'queued')", Params().text(kJobChannel));
  tx.commit();
  return true;
}

std::optional<JobState> JobQueue::cancel(std::int64_t job_id) {
  auto c = pool_.acquire();
  Transaction tx(*c);
  Result r = c->exec(
      "UPDATE jobs SET"
      " cancel_requested = cancel_requested OR state IN ('queued', 'running'),"
      " state = CASE WHEN state = 'queued' THEN 'cancelled' ELSE state END,"
      " finished_at = CASE WHEN state = 'queued' THEN now() ELSE finished_at END,"
      " updated_at = now()"
      " WHERE id = $1 RETURNING state, attempt",
      Params().int64(job_id));
  if (r.rows() == 0) return std::nullopt;
  const JobState state = state_at(r, 0, 0);
  int attempt = static_cast<int>(r.int64(0, 1));
  if (state == JobState::Cancelled || state == JobState::Running)
    add_event(*c, job_id, attempt, state == JobState::Running ? "cancel" : "cancelled",
              "cancel requested");
  if (state == JobState::Running)
    c->exec("SELECT pg_notify($1, 'cancel:' || $2)", Params().text(kJobChannel).int64(job_id));
  tx.commit();
  return state;
}

int JobQueue::rescue_expired() {
  auto c = pool_.acquire();
  Transaction tx(*c);
  Result r = c->exec(with_backoff(
      "WITH expired AS ("
      "  SELECT id FROM jobs WHERE state = 'running' AND lease_expires < now()"
      "  FOR UPDATE SKIP LOCKED),"
      " upd AS ("
      "  UPDATE jobs j SET"
      "   failures = j.failures + CASE WHEN j.cancel_requested THEN 0 ELSE 1 END,"
      "   state = CASE WHEN j.cancel_requested THEN 'cancelled'"
      "     WHEN j.failures + 1 >= j.max_attempts THEN 'failed' ELSE 'queued' END,"
      "   error = CASE WHEN j.cancel_requested THEN j.error"
      "     ELSE 'lease of attempt ' || j.attempt || ' expired (worker ' || coalesce(j.lease_owner, '?') || ')' END,"
      "   run_after = CASE WHEN j.cancel_requested OR j.failures + 1 >= j.max_attempts THEN j.run_after"
      "     ELSE BACKOFF END,"
      "   finished_at = CASE WHEN j.cancel_requested OR j.failures + 1 >= j.max_attempts THEN now() ELSE NULL END,"
      "   lease_owner = NULL, lease_expires = NULL, updated_at = now()"
      "  FROM expired WHERE j.id = expired.id"
      "  RETURNING j.id, j.attempt, j.state, j.error)"
      " INSERT INTO job_events (job_id, attempt, kind, message)"
      " SELECT id, attempt, 'rescued', state || ': ' || coalesce(error, '') FROM upd"
      " RETURNING job_id",
      opt_));
  int n = r.rows();
  if (n > 0) c->exec("SELECT pg_notify($1, 'queued')", Params().text(kJobChannel));
  tx.commit();
  return n;
}

std::optional<JobStatus> JobQueue::status(std::int64_t job_id) {
  auto c = pool_.acquire();
  Result r = c->exec(std::string("SELECT ") + kStatusColumns + " FROM jobs WHERE id = $1",
                     Params().int64(job_id));
  if (r.rows() == 0) return std::nullopt;
  return read_status(r, 0);
}

std::vector<JobEvent> JobQueue::events(std::int64_t job_id, int limit) {
  auto c = pool_.acquire();
  Result r = c->exec(
      "SELECT to_char(at AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"'), attempt, kind, message"
      " FROM job_events WHERE job_id = $1 ORDER BY id LIMIT $2",
      Params().int64(job_id).int64(limit));
  std::vector<JobEvent> out;
  for (int i = 0; i < r.rows(); ++i)
    out.push_back({r.text(i, 0), static_cast<int>(r.int64(i, 1)), r.text(i, 2), r.text(i, 3)});
  return out;
}

void JobQueue::log(const Fence& f, const std::string& kind, const std::string& message) {
  auto c = pool_.acquire();
  add_event(*c, f.job_id, f.attempt, kind, message);
}

long JobQueue::count(JobState state) {
  auto c = pool_.acquire();
  return static_cast<long>(
      c->exec("SELECT count(*) FROM jobs WHERE state = $1", Params().text(to_string(state))).int64(0, 0));
}

// ---------------------------------------------------------------- JobWaiter

JobWaiter::JobWaiter(std::string conninfo) : conninfo_(std::move(conninfo)) { connect(); }

void JobWaiter::connect() {
  conn_ = std::make_unique<Connection>(conninfo_);
  conn_->listen(kJobChannel);
}

std::vector<std::string> JobWaiter::wait(std::chrono::milliseconds timeout) {
  std::vector<std::string> out;
  try {
    if (!conn_) connect();
    for (auto& n : conn_->wait_notifications(timeout)) out.push_back(std::move(n.payload));
  } catch (const DbError&) {
    // Lost the LISTEN connection: drop it, wait out the time-out, and let the
    // caller poll; the next call reconnects.
    conn_.reset();
    std::this_thread::sleep_for(timeout);
  }
  return out;
}

}  // namespace strapgrav::db
