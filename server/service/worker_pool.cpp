#include "server/service/worker_pool.hpp"

#include <unistd.h>

#include <algorithm>
#include <random>
#include <thread>
#include <regex>
#include <signal.h>
#include <cerrno>

#include "server/service/detail/lease_keeper.hpp"
#include "server/service/service_log.hpp"

namespace strapgrav::server {

namespace fs = std::filesystem;
using namespace std::chrono;

namespace {

std::string default_name() {
  char host[256] = {0};
  ::gethostname(host, sizeof host - 1);
  return std::string(host) + ":" + std::to_string(::getpid());
}

/// The message of a runner's exception.
std::string message_of(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "unknown error";
  }
}

db::QueueOptions queue_options(const WorkerOptions& o) {
  db::QueueOptions q;
  q.lease_s = o.lease_s;
  q.backoff_base_s = o.backoff_base_s;
  q.backoff_cap_s = o.backoff_cap_s;
  return q;
}

/**
 * Runs `write`, a fenced outcome (complete, fail, release, finish_cancelled),
 * again while it fails because the database is away (restarting), for at
 * most `limit` (the lease: past it the fence refuses the write anyway) or
 * until the pool stops; other errors propagate. Without this, an outcome
 * lost to a database restart left the job to the rescuer, which ran it a
 * second time (issue 13, defect 6). `retried` is set when it had to retry.
 */
template <class Write>
auto retry_while_unavailable(Write&& write, milliseconds limit, const std::atomic<bool>& stopping,
                             const std::string& tag, bool& retried) -> decltype(write()) {
  const auto t0 = steady_clock::now();
  auto wait = milliseconds(200);
  for (;;) {
    try {
      return write();
    } catch (const db::DbError& e) {
      if (!e.connection_lost() || stopping || steady_clock::now() - t0 + wait > limit) throw;
      if (!retried) log_line("warn", tag + ": database unavailable while recording the outcome (retrying): " + e.what());
      retried = true;
    }
    std::this_thread::sleep_for(wait);
    wait = std::min(wait * 2, milliseconds(2000));
  }
}

}  // namespace

std::vector<fs::path> remove_stale_work_directories(const fs::path& root) {
  std::vector<fs::path> removed;
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return removed;
  static const std::regex job_dir("[0-9]+-[0-9]+-([0-9]+)");
  for (const fs::directory_entry& e : fs::directory_iterator(root, ec)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    if (!e.is_directory(ec) || !std::regex_match(name, m, job_dir)) continue;
    const auto pid = static_cast<pid_t>(std::stol(m[1]));
    // kill(pid, 0) probes without a signal: ESRCH means no such process.
    if (pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;
    fs::remove_all(e.path(), ec);
    if (!ec) removed.push_back(e.path());
  }
  return removed;
}

WorkerPool::WorkerPool(db::Pool& pool, WorkerOptions options, JobRunner runner)
    : pool_(pool), opt_(std::move(options)), runner_(std::move(runner)),
      queue_(pool, queue_options(opt_)) {
  if (opt_.name.empty()) opt_.name = default_name();
  if (opt_.work_root.empty()) opt_.work_root = fs::temp_directory_path() / "strapgrav-work";
  if (opt_.heartbeat_s <= 0 || opt_.heartbeat_s * 2 >= opt_.lease_s)
    throw std::invalid_argument("worker: heartbeat period must be below half the lease");
  if (!runner_) throw std::invalid_argument("worker: no job runner");
}

WorkerPool::~WorkerPool() {
  try {
    stop();
  } catch (...) {
  }
}

void WorkerPool::start() {
  if (started_) return;
  started_ = true;
  fs::create_directories(opt_.work_root);
  for (const fs::path& p : remove_stale_work_directories(opt_.work_root))
    log_line("info", "worker " + opt_.name + ": removed the stale job directory " + p.string());
  listener_ = std::thread([this] { listen_loop(); });
  for (int i = 0; i < std::max(1, opt_.workers); ++i)
    threads_.emplace_back([this, i] { work_loop(i); });
  log_line("info", "worker " + opt_.name + ": " + std::to_string(std::max(1, opt_.workers)) +
                       " slots, lease " + std::to_string(opt_.lease_s) + " s");
}

int WorkerPool::running() const {
  std::lock_guard lk(m_);
  return static_cast<int>(running_.size());
}

void WorkerPool::stop() {
  if (!started_ || stopped_) return;
  stopped_ = true;
  stopping_ = true;
  {
    std::lock_guard lk(m_);
    ++wake_gen_;
  }
  wake_.notify_all();
  // Running jobs may finish within the grace period; then they are asked to stop.
  {
    std::unique_lock lk(m_);
    wake_.wait_for(lk, opt_.shutdown_grace, [&] { return running_.empty(); });
    for (auto& [id, ctx] : running_) {
      log_line("info", "worker " + opt_.name + ": handing job " + std::to_string(id) + " back");
      ctx->request_stop(StopReason::Shutdown);
    }
  }
  for (auto& t : threads_)
    if (t.joinable()) t.join();
  threads_.clear();
  if (listener_.joinable()) listener_.join();
}

void WorkerPool::listen_loop() {
  std::unique_ptr<db::JobWaiter> waiter;
  auto last_rescue = steady_clock::now() - hours(1);
  const auto poll = milliseconds(static_cast<long>(opt_.poll_s * 1000));
  const auto wait_step = std::min(poll, milliseconds(500));
  bool unavailable = false;  // one log line per outage, not one per try
  while (!stopping_) {
    try {
      if (!waiter) {
        waiter = std::make_unique<db::JobWaiter>(pool_.conninfo());
        if (unavailable) log_line("info", "worker " + opt_.name + ": notifications back");
        unavailable = false;
      }
      for (const std::string& note : waiter->wait(wait_step)) {
        if (note.rfind("cancel:", 0) == 0) {
          std::int64_t id = std::stoll(note.substr(7));
          std::lock_guard lk(m_);
          if (auto it = pokes_.find(id); it != pokes_.end()) it->second();
        } else {
          std::lock_guard lk(m_);
          ++wake_gen_;
          wake_.notify_all();
        }
      }
    } catch (const std::exception& e) {
      if (!unavailable) log_line("warn", std::string("worker: notifications unavailable (polling): ") + e.what());
      unavailable = true;
      waiter.reset();
      std::this_thread::sleep_for(wait_step);
    }
    if (steady_clock::now() - last_rescue > milliseconds(static_cast<long>(opt_.rescue_s * 1000))) {
      last_rescue = steady_clock::now();
      try {
        if (int n = queue_.rescue_expired(); n > 0) {
          log_line("info", "worker " + opt_.name + ": returned " + std::to_string(n) +
                               " expired lease(s) to the queue");
          std::lock_guard lk(m_);
          ++wake_gen_;
          wake_.notify_all();
        }
      } catch (const std::exception& e) {
        log_line("warn", std::string("worker: rescuer failed: ") + e.what());
      }
    }
  }
}

void WorkerPool::work_loop(int slot) {
  const std::string owner = opt_.name + "/" + std::to_string(slot);
  std::mt19937 rng(static_cast<unsigned>(::getpid()) * 7919u + static_cast<unsigned>(slot));
  bool claim_failing = false;
  while (!stopping_) {
    std::uint64_t gen;
    {
      std::lock_guard lk(m_);
      gen = wake_gen_;
    }
    std::optional<db::ClaimedJob> job;
    try {
      job = queue_.claim(owner);
      if (claim_failing) log_line("info", "worker " + owner + ": claiming again");
      claim_failing = false;
    } catch (const std::exception& e) {
      if (!claim_failing) log_line("warn", "worker " + owner + ": claim failed (retrying): " + e.what());
      claim_failing = true;  // one line per outage
    }
    if (job) {
      run_job(*job);
      continue;
    }
    // Idle: wait for a notification, or poll (jittered so that workers spread out).
    std::uniform_int_distribution<long> jitter(0, static_cast<long>(opt_.poll_s * 250));
    auto wait = milliseconds(static_cast<long>(opt_.poll_s * 1000) + jitter(rng));
    std::unique_lock lk(m_);
    wake_.wait_for(lk, wait, [&] { return stopping_.load() || wake_gen_ != gen; });
  }
}

void WorkerPool::run_job(const db::ClaimedJob& job) {
  const db::Fence fence = job.fence;
  const std::string tag = "job " + std::to_string(fence.job_id) + " attempt " +
                          std::to_string(fence.attempt);
  fs::path dir = opt_.work_root / (std::to_string(fence.job_id) + "-" + std::to_string(fence.attempt) +
                                   "-" + std::to_string(::getpid()));
  std::error_code fec;
  fs::create_directories(dir, fec);
  auto ctx = std::make_shared<JobContext>(job, pool_, dir);

  // Heartbeat thread: renews the lease, writes progress, reads the cancel flag.
  detail::LeaseKeeper heart(queue_, fence, ctx, opt_.heartbeat_s, opt_.lease_s, tag);
  {
    std::lock_guard lk(m_);
    running_[fence.job_id] = ctx;
    pokes_[fence.job_id] = [&heart] { heart.poke(); };
  }
  ctx->on_stage_change([&heart] { heart.poke(); });  // a new stage is written at once
  heart.start();

  log_line("info", tag + ": started by " + opt_.name);
  const Attempt attempt = run_attempt(*ctx);
  ctx->on_stage_change({});
  heart.stop();
  {
    std::lock_guard lk(m_);
    running_.erase(fence.job_id);
    pokes_.erase(fence.job_id);
  }

  finish_attempt(job, *ctx, attempt, tag);
  fs::remove_all(dir, fec);
  std::lock_guard lk(m_);
  wake_.notify_all();
}

WorkerPool::Attempt WorkerPool::run_attempt(JobContext& ctx) const {
  Attempt a;
  try {
    a.results = runner_(ctx);
  } catch (const PermanentJobError&) {
    a.permanent = true;
    a.error = std::current_exception();
  } catch (...) {
    a.error = std::current_exception();
  }
  return a;
}

void WorkerPool::finish_attempt(const db::ClaimedJob& job, const JobContext& ctx, const Attempt& attempt,
                                const std::string& tag) {
  const db::Fence fence = job.fence;
  const db::JobResults& results = attempt.results;
  const std::exception_ptr& error = attempt.error;
  const bool permanent = attempt.permanent;
  const auto limit = milliseconds(static_cast<long>(opt_.lease_s * 1000));
  bool retried = false;
  auto keep_trying = [&](auto&& write) { return retry_while_unavailable(write, limit, stopping_, tag, retried); };
  try {
    const StopReason reason = ctx.stop_reason();
    if (reason == StopReason::LeaseLost) {
      log_line("warn", tag + ": lease lost; results discarded");
    } else if (!error && reason != StopReason::Cancelled) {
      auto outcome = keep_trying([&] {
        return queue_.complete(fence, [&](db::Connection& c) {
          if (job.flight_id) db::store_results(c, fence.job_id, *job.flight_id, results);
        });
      });
      // A retry after a lost connection cannot tell whether the first COMMIT
      // went through: the job's row does (succeeded by this very attempt).
      if (outcome == db::Completion::LeaseLost && retried) {
        const auto s = keep_trying([&] { return queue_.status(fence.job_id); });
        if (s && s->state == db::JobState::Succeeded && s->attempt == fence.attempt) outcome = db::Completion::Succeeded;
      }
      if (outcome == db::Completion::Succeeded)
        log_line("info", tag + ": succeeded");
      else if (outcome == db::Completion::Cancelled) {
        keep_trying([&] { return queue_.finish_cancelled(fence); });
        log_line("info", tag + ": cancelled");
      } else
        log_line("warn", tag + ": lease lost before completion; results discarded");
    } else if (reason == StopReason::Cancelled) {
      keep_trying([&] { return queue_.finish_cancelled(fence); });
      log_line("info", tag + ": cancelled");
    } else if (reason == StopReason::Shutdown) {
      keep_trying([&] { return queue_.release(fence); });
      log_line("info", tag + ": handed back");
    } else {
      std::string what = message_of(error);
      auto state = keep_trying([&] { return queue_.fail(fence, what, !permanent); });
      log_line("warn", tag + ": failed (" + (state ? to_string(*state) : "lease lost") + "): " + what);
    }
  } catch (const std::exception& e) {
    // Storing failed (e.g. malformed product, database down): count a failure.
    log_line("error", tag + ": could not finish: " + e.what());
    try {
      queue_.fail(fence, std::string("storing results failed: ") + e.what(), true);
    } catch (...) {
      // The lease expires and the rescuer retries the job.
    }
  }
}

}  // namespace strapgrav::server
