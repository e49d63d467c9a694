#include "server/service/worker_pool.hpp"

#include <unistd.h>

#include <random>

#include "server/service/service_log.hpp"

namespace strapgrav::server {

namespace fs = std::filesystem;
using namespace std::chrono;

// ---------------------------------------------------------------- JobContext

JobContext::JobContext(db::ClaimedJob job, db::Pool& pool, fs::path work_dir)
    : job_(std::move(job)), pool_(pool), dir_(std::move(work_dir)) {}

void JobContext::progress(const std::string& stage, double fraction) {
  std::lock_guard lk(m_);
  stage_ = stage;
  fraction_ = fraction < 0 ? 0 : (fraction > 1 ? 1 : fraction);
}

std::pair<std::string, double> JobContext::snapshot() const {
  std::lock_guard lk(m_);
  return {stage_, fraction_};
}

void JobContext::check_stop() const {
  switch (reason_.load()) {
    case StopReason::None: return;
    case StopReason::Cancelled: throw JobStopped("job cancelled");
    case StopReason::LeaseLost: throw JobStopped("lease lost");
    case StopReason::Shutdown: throw JobStopped("worker shutting down");
  }
}

void JobContext::request_stop(StopReason r) noexcept {
  StopReason none = StopReason::None;
  reason_.compare_exchange_strong(none, r);
}

// ---------------------------------------------------------------- WorkerPool

namespace {

std::string default_name() {
  char host[256] = {0};
  ::gethostname(host, sizeof host - 1);
  return std::string(host) + ":" + std::to_string(::getpid());
}

db::QueueOptions queue_options(const WorkerOptions& o) {
  db::QueueOptions q;
  q.lease_s = o.lease_s;
  q.backoff_base_s = o.backoff_base_s;
  q.backoff_cap_s = o.backoff_cap_s;
  return q;
}

}  // namespace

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
  while (!stopping_) {
    try {
      if (!waiter) waiter = std::make_unique<db::JobWaiter>(pool_.conninfo());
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
      log_line("warn", std::string("worker: notifications unavailable (polling): ") + e.what());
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
  while (!stopping_) {
    std::uint64_t gen;
    {
      std::lock_guard lk(m_);
      gen = wake_gen_;
    }
    std::optional<db::ClaimedJob> job;
    try {
      job = queue_.claim(owner);
    } catch (const std::exception& e) {
      log_line("warn", "worker " + owner + ": claim failed: " + e.what());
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
  std::mutex hm;
  std::condition_variable hcv;
  bool done = false;
  bool poked = false;
  {
    std::lock_guard lk(m_);
    running_[fence.job_id] = ctx;
    pokes_[fence.job_id] = [&] {
      std::lock_guard hl(hm);
      poked = true;
      hcv.notify_all();
    };
  }
  std::thread heart([&] {
    auto last_ok = steady_clock::now();
    const auto period = milliseconds(static_cast<long>(opt_.heartbeat_s * 1000));
    const auto lease = milliseconds(static_cast<long>(opt_.lease_s * 1000));
    for (;;) {
      {
        std::unique_lock lk(hm);
        hcv.wait_for(lk, period, [&] { return done || poked; });
        if (done) return;
        poked = false;
      }
      auto [stage, fraction] = ctx->snapshot();
      try {
        switch (queue_.heartbeat(fence, fraction, stage)) {
          case db::Heartbeat::Ok: last_ok = steady_clock::now(); break;
          case db::Heartbeat::CancelRequested:
            last_ok = steady_clock::now();
            ctx->request_stop(StopReason::Cancelled);
            break;
          case db::Heartbeat::LeaseLost: ctx->request_stop(StopReason::LeaseLost); return;
        }
      } catch (const std::exception& e) {
        log_line("warn", tag + ": heartbeat failed: " + e.what());
        // Without a renewal for a whole lease, another worker may own the job.
        if (steady_clock::now() - last_ok > lease) {
          ctx->request_stop(StopReason::LeaseLost);
          return;
        }
      }
    }
  });

  log_line("info", tag + ": started by " + opt_.name);
  db::JobResults results;
  std::exception_ptr error;
  bool permanent = false;
  try {
    results = runner_(*ctx);
  } catch (const PermanentJobError&) {
    permanent = true;
    error = std::current_exception();
  } catch (...) {
    error = std::current_exception();
  }
  {
    std::lock_guard lk(hm);
    done = true;
    hcv.notify_all();
  }
  heart.join();
  {
    std::lock_guard lk(m_);
    running_.erase(fence.job_id);
    pokes_.erase(fence.job_id);
  }

  auto message = [&]() -> std::string {
    try {
      std::rethrow_exception(error);
    } catch (const std::exception& e) {
      return e.what();
    } catch (...) {
      return "unknown error";
    }
  };

  try {
    const StopReason reason = ctx->stop_reason();
    if (reason == StopReason::LeaseLost) {
      log_line("warn", tag + ": lease lost; results discarded");
    } else if (!error && reason != StopReason::Cancelled) {
      auto outcome = queue_.complete(fence, [&](db::Connection& c) {
        if (job.flight_id) db::store_results(c, fence.job_id, *job.flight_id, results);
      });
      if (outcome == db::Completion::Succeeded)
        log_line("info", tag + ": succeeded");
      else if (outcome == db::Completion::Cancelled) {
        queue_.finish_cancelled(fence);
        log_line("info", tag + ": cancelled");
      } else
        log_line("warn", tag + ": lease lost before completion; results discarded");
    } else if (reason == StopReason::Cancelled) {
      queue_.finish_cancelled(fence);
      log_line("info", tag + ": cancelled");
    } else if (reason == StopReason::Shutdown) {
      queue_.release(fence);
      log_line("info", tag + ": handed back");
    } else {
      std::string what = message();
      auto state = queue_.fail(fence, what, !permanent);
      log_line("warn", tag + ": failed (" + (state ? *state : "lease lost") + "): " + what);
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
  fs::remove_all(dir, fec);
  std::lock_guard lk(m_);
  wake_.notify_all();
}

}  // namespace strapgrav::server
