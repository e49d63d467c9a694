// The PostgreSQL job queue: exactly-once claiming, fencing, cancel, retry
// with backoff, rescue of expired leases, LISTEN/NOTIFY, claim throughput.
#include <atomic>
#include <chrono>
#include <functional>
#include <optional>
#include <iostream>
#include <mutex>
#include <set>
#include <thread>

#include "db/job_queue.hpp"
#include "db/pool.hpp"
#include "tests/integration/pg_fixture.hpp"

using namespace strapgrav;
using namespace std::chrono_literals;
using strapgrav::testing::PgEnvironment;

namespace {

class Queue : public ::testing::Test {
 protected:
  void SetUp() override {
    pool = std::make_unique<db::Pool>(PgEnvironment::conninfo(), 8);
    auto c = pool->acquire();
    strapgrav::testing::truncate_all(*c);
    c->exec("CREATE TABLE IF NOT EXISTS test_runs (job_id bigint, attempt int, worker text)");
    c->exec("TRUNCATE test_runs");
  }
  db::JobQueue make(double lease_s, double backoff_s = 0.2, double cap_s = 1.0) {
    db::QueueOptions o;
    o.lease_s = lease_s;
    o.backoff_base_s = backoff_s;
    o.backoff_cap_s = cap_s;
    return db::JobQueue(*pool, o);
  }
  std::int64_t scalar(const std::string& sql) {
    auto c = pool->acquire();
    return c->exec(sql).int64(0, 0);
  }
  /// Polls `cond` until it holds or `limit` (generous: a loaded 2-core CI
  /// stretches every step) has passed; returns whether it held.
  static bool wait_for(const std::function<bool()>& cond, std::chrono::milliseconds limit = 60s) {
    const auto t0 = std::chrono::steady_clock::now();
    while (!cond()) {
      if (std::chrono::steady_clock::now() - t0 > limit) return false;
      std::this_thread::sleep_for(10ms);
    }
    return true;
  }
  /// Waits until the job's lease has run out by the database clock.
  bool wait_lease_expired(std::int64_t id) {
    return wait_for([&] {
      return scalar("SELECT (lease_expires < now())::int FROM jobs WHERE id = " + std::to_string(id)) == 1;
    });
  }
  /// Claims again and again until a job is ready (its run_after passed).
  std::optional<db::ClaimedJob> claim_when_ready(db::JobQueue& q, const std::string& owner) {
    std::optional<db::ClaimedJob> job;
    wait_for([&] { return static_cast<bool>(job = q.claim(owner)); });
    return job;
  }
  /// The retry delay the last fail() or rescue gave the job, in ms: run_after
  /// minus the time of that update, both the database's now() of the same
  /// transaction (read before the next claim, which moves updated_at).
  double delay_ms(std::int64_t id) {
    auto c = pool->acquire();
    return c->exec("SELECT extract(epoch FROM run_after - updated_at)::float8 * 1000 FROM jobs WHERE id = $1",
                   db::Params().int64(id))
        .real(0, 0);
  }
  /// 1 when the job's latest claim came no earlier than its run_after.
  std::int64_t claimed_after_run_after(std::int64_t id) {
    return scalar("SELECT (started_at >= run_after)::int FROM jobs WHERE id = " + std::to_string(id));
  }
  static auto store(const db::Fence& f, const std::string& who) {
    return [f, who](db::Connection& c) {
      c.exec("INSERT INTO test_runs VALUES ($1, $2, $3)",
             db::Params().int64(f.job_id).int64(f.attempt).text(who));
    };
  }
  std::unique_ptr<db::Pool> pool;
};

}  // namespace

TEST_F(Queue, TwoWorkersRunTenJobsEachExactlyOnce) {
  auto q = make(30);
  for (int i = 0; i < 10; ++i) q.enqueue(db::JobSpec{});
  std::mutex m;
  std::multiset<std::int64_t> ran;
  auto worker = [&](const std::string& name) {
    db::JobQueue wq = make(30);
    while (auto job = wq.claim(name)) {
      std::this_thread::sleep_for(10ms);
      ASSERT_EQ(wq.complete(job->fence, store(job->fence, name)), db::Completion::Succeeded);
      std::lock_guard lk(m);
      ran.insert(job->fence.job_id);
    }
  };
  std::thread a(worker, "a"), b(worker, "b");
  a.join();
  b.join();
  EXPECT_EQ(ran.size(), 10u);
  EXPECT_EQ(std::set<std::int64_t>(ran.begin(), ran.end()).size(), 10u);
  EXPECT_EQ(scalar("SELECT count(*) FROM test_runs"), 10);
  EXPECT_EQ(scalar("SELECT count(DISTINCT job_id) FROM test_runs"), 10);
  EXPECT_EQ(scalar("SELECT count(DISTINCT worker) FROM test_runs"), 2);
  EXPECT_EQ(q.count(db::JobState::Succeeded), 10);
}

TEST_F(Queue, ExpiredLeaseCannotHeartbeatOrComplete) {
  // Claimed and renewed under a long lease, then renewed once for 0.3 s: no
  // step depends on how fast the test gets from the claim to a heartbeat.
  auto q = make(0.3, 0.2, 1.0);
  auto long_lease = make(60);
  std::int64_t id = q.enqueue(db::JobSpec{});
  auto job = long_lease.claim("slow");
  ASSERT_TRUE(job);
  EXPECT_EQ(job->fence.attempt, 1);
  EXPECT_EQ(long_lease.heartbeat(job->fence, 0.4, "working"), db::Heartbeat::Ok);
  EXPECT_EQ(q.heartbeat(job->fence, 0.5, "working"), db::Heartbeat::Ok);
  ASSERT_TRUE(wait_lease_expired(id));
  // Even before a rescuer ran, the expired lease is not honoured.
  EXPECT_EQ(q.heartbeat(job->fence, 0.6, "working"), db::Heartbeat::LeaseLost);
  EXPECT_EQ(q.complete(job->fence, store(job->fence, "slow")), db::Completion::LeaseLost);
  EXPECT_FALSE(q.fail(job->fence, "late", true));
  EXPECT_EQ(q.rescue_expired(), 1);
  // The rescue's backoff: first failure, [0.5, 1) × 0.2 s after the rescue.
  const double delay = delay_ms(id);
  EXPECT_GE(delay, 100 - 1e-3);
  EXPECT_LT(delay, 200);
  // Another worker takes it, not before run_after; the old token stays useless.
  auto again = claim_when_ready(q, "fast");
  ASSERT_TRUE(again);
  EXPECT_EQ(claimed_after_run_after(id), 1);
  EXPECT_EQ(again->fence.job_id, id);
  EXPECT_EQ(again->fence.attempt, 2);
  EXPECT_EQ(q.complete(job->fence, store(job->fence, "slow")), db::Completion::LeaseLost);
  EXPECT_EQ(q.complete(again->fence, store(again->fence, "fast")), db::Completion::Succeeded);
  EXPECT_EQ(scalar("SELECT count(*) FROM test_runs"), 1);
  EXPECT_EQ(scalar("SELECT attempt FROM test_runs"), 2);
  auto s = q.status(id);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, db::JobState::Succeeded);
  EXPECT_EQ(s->failures, 1);
}

TEST_F(Queue, StoreFailureRollsBackTheStateChange) {
  auto q = make(30);
  std::int64_t id = q.enqueue(db::JobSpec{});
  auto job = q.claim("w");
  ASSERT_TRUE(job);
  EXPECT_THROW(q.complete(job->fence,
                          [](db::Connection& c) {
                            c.exec("INSERT INTO test_runs VALUES (1, 1, 'x')");
                            c.exec("SELECT 1/0");
                          }),
               db::DbError);
  EXPECT_EQ(q.status(id)->state, db::JobState::Running);
  EXPECT_EQ(scalar("SELECT count(*) FROM test_runs"), 0);
}

TEST_F(Queue, CancelQueuedAndRunning) {
  auto q = make(30);
  std::int64_t queued = q.enqueue(db::JobSpec{});
  EXPECT_EQ(q.cancel(queued), db::JobState::Cancelled);
  EXPECT_FALSE(q.claim("w"));
  std::int64_t running = q.enqueue(db::JobSpec{});
  auto job = q.claim("w");
  ASSERT_TRUE(job);
  EXPECT_EQ(job->fence.job_id, running);
  db::JobWaiter waiter(PgEnvironment::conninfo());
  EXPECT_EQ(q.cancel(running), db::JobState::Running);
  auto notes = waiter.wait(60s);  // returns with the notification
  ASSERT_FALSE(notes.empty());
  EXPECT_EQ(notes.front(), "cancel:" + std::to_string(running));
  EXPECT_EQ(q.heartbeat(job->fence, 0.3, "x"), db::Heartbeat::CancelRequested);
  EXPECT_EQ(q.complete(job->fence, store(job->fence, "w")), db::Completion::Cancelled);
  EXPECT_TRUE(q.finish_cancelled(job->fence));
  EXPECT_EQ(q.status(running)->state, db::JobState::Cancelled);
  EXPECT_EQ(q.cancel(running), db::JobState::Cancelled);
  EXPECT_FALSE(q.cancel(987654));
  EXPECT_EQ(scalar("SELECT count(*) FROM test_runs"), 0);
}

// The delays are read from the database's own timestamps (run_after minus
// the failure's update time), not from the test's clock.
TEST_F(Queue, RetryWithCappedJitteredBackoffThenFailed) {
  auto q = make(30, 0.4, 0.6);
  db::JobSpec spec;
  spec.max_attempts = 3;
  std::int64_t id = q.enqueue(spec);
  auto j1 = q.claim("w");
  ASSERT_TRUE(j1);
  EXPECT_EQ(q.fail(j1->fence, "boom 1", true), db::JobState::Queued);
  // First delay in [0.5, 1) × 0.4 s.
  const double d1 = delay_ms(id);
  EXPECT_GE(d1, 200 - 1e-3);
  EXPECT_LT(d1, 400);
  // Not claimed before run_after: every claim that succeeds started at or after it.
  auto j2 = claim_when_ready(q, "w");
  ASSERT_TRUE(j2);
  EXPECT_EQ(claimed_after_run_after(id), 1);
  EXPECT_EQ(j2->fence.attempt, 2);
  EXPECT_EQ(q.fail(j2->fence, "boom 2", true), db::JobState::Queued);
  // Second delay capped at 0.6 s (0.8 s uncapped), jittered down to half.
  const double d2 = delay_ms(id);
  EXPECT_GE(d2, 300 - 1e-3);
  EXPECT_LT(d2, 600);
  auto j3 = claim_when_ready(q, "w");
  ASSERT_TRUE(j3);
  EXPECT_EQ(claimed_after_run_after(id), 1);
  EXPECT_EQ(q.fail(j3->fence, "boom 3", true), db::JobState::Failed);
  auto s = q.status(id);
  EXPECT_EQ(s->state, db::JobState::Failed);
  EXPECT_EQ(s->error, "boom 3");
  EXPECT_EQ(s->failures, 3);
  // A permanent failure does not retry.
  std::int64_t p = q.enqueue(spec);
  auto jp = q.claim("w");
  ASSERT_TRUE(jp);
  EXPECT_EQ(q.fail(jp->fence, "bad input", false), db::JobState::Failed);
  EXPECT_EQ(q.status(p)->failures, 1);
  EXPECT_GE(q.events(id).size(), 7u);
}

// Claimed under a 60-s lease (the "still valid" check cannot race the
// clock), then the lease is ended in the database (lease_expires = now()),
// which is what its running out looks like to the rescuer.
TEST_F(Queue, RescuerRequeuesExpiredLeasesUpToMaxAttempts) {
  auto q = make(60, 0.05, 0.05);
  auto run_out = [&](std::int64_t job) {
    auto c = pool->acquire();
    c->exec("UPDATE jobs SET lease_expires = now() WHERE id = $1", db::Params().int64(job));
  };
  db::JobSpec spec;
  spec.max_attempts = 2;
  std::int64_t id = q.enqueue(spec);
  auto j1 = q.claim("dead-1");
  ASSERT_TRUE(j1);
  EXPECT_EQ(q.rescue_expired(), 0);  // lease still valid
  run_out(id);
  ASSERT_TRUE(wait_lease_expired(id));
  EXPECT_EQ(q.rescue_expired(), 1);
  auto s = q.status(id);
  EXPECT_EQ(s->state, db::JobState::Queued);
  EXPECT_NE(s->error->find("dead-1"), std::string::npos);
  auto j2 = claim_when_ready(q, "dead-2");
  ASSERT_TRUE(j2);
  EXPECT_EQ(j2->fence.attempt, 2);
  EXPECT_EQ(q.rescue_expired(), 0);
  run_out(id);
  ASSERT_TRUE(wait_lease_expired(id));
  EXPECT_EQ(q.rescue_expired(), 1);
  EXPECT_EQ(q.status(id)->state, db::JobState::Failed);
  // A cancelled job whose worker died ends cancelled, not re-queued.
  std::int64_t c = q.enqueue(db::JobSpec{});
  auto jc = q.claim("dead-3");
  ASSERT_TRUE(jc);
  q.cancel(c);
  run_out(c);
  ASSERT_TRUE(wait_lease_expired(c));
  EXPECT_EQ(q.rescue_expired(), 1);
  EXPECT_EQ(q.status(c)->state, db::JobState::Cancelled);
}

TEST_F(Queue, ReleaseHandsBackWithoutCountingAFailure) {
  auto q = make(30);
  std::int64_t id = q.enqueue(db::JobSpec{});
  auto j = q.claim("stopping");
  ASSERT_TRUE(j);
  EXPECT_TRUE(q.release(j->fence));
  auto s = q.status(id);
  EXPECT_EQ(s->state, db::JobState::Queued);
  EXPECT_EQ(s->failures, 0);
  auto j2 = q.claim("other");
  ASSERT_TRUE(j2);
  EXPECT_EQ(j2->fence.attempt, 2);
  EXPECT_FALSE(q.release(j->fence));
}

// The waiter returns on the notification, not at its time-out: with a 60-s
// time-out, a wait that ends earlier with the payload was woken by it.
TEST_F(Queue, NotifyWakesAnIdleWaiter) {
  auto q = make(30);
  db::JobWaiter waiter(PgEnvironment::conninfo());
  const auto limit = std::chrono::milliseconds(60s);
  auto t0 = std::chrono::steady_clock::now();
  std::thread producer([&] {
    std::this_thread::sleep_for(100ms);
    q.enqueue(db::JobSpec{});
  });
  auto notes = waiter.wait(limit);
  auto waited = std::chrono::steady_clock::now() - t0;
  producer.join();
  ASSERT_FALSE(notes.empty());
  EXPECT_EQ(notes.front(), "queued");
  EXPECT_LT(waited, limit);
  std::cout << "[ measure ] NOTIFY woke the waiter " << std::chrono::duration<double>(waited).count()
            << " s after the wait began (enqueued after 0.1 s)\n";
  EXPECT_TRUE(waiter.wait(50ms).empty());
}

TEST_F(Queue, ClaimCompleteThroughput) {
  const int n = 400;
  {
    auto c = pool->acquire();
    c->exec("INSERT INTO jobs (org) SELECT 'default' FROM generate_series(1, " +
            std::to_string(n) + ")");
  }
  std::atomic<int> done{0};
  auto t0 = std::chrono::steady_clock::now();
  auto worker = [&] {
    db::JobQueue wq = make(30);
    while (auto j = wq.claim("bench"))
      if (wq.complete(j->fence, {}) == db::Completion::Succeeded) ++done;
  };
  std::thread a(worker), b(worker);
  a.join();
  b.join();
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(done.load(), n);
  std::cout << "[ measure ] claim+complete: " << n << " jobs in " << s << " s = " << n / s
            << " jobs/s (2 workers)\n";
}

STRAPGRAV_PG_TEST_MAIN()
