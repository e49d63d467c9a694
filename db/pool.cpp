#include "db/pool.hpp"

#include <algorithm>
#include <iterator>

namespace strapgrav::db {

Pool::Handle::Handle(Pool* p, std::unique_ptr<Connection> c, bool bulk) noexcept
    : pool_(p), c_(std::move(c)), bulk_(bulk) {}

Pool::Handle::Handle(Handle&& o) noexcept : pool_(o.pool_), c_(std::move(o.c_)), bulk_(o.bulk_) {
  o.pool_ = nullptr;
}

Pool::Handle::~Handle() {
  if (pool_ && c_) pool_->give_back(std::move(c_), bulk_);
}

Pool::Pool(std::string conninfo, std::size_t max_size, std::chrono::milliseconds acquire_timeout,
           std::chrono::milliseconds max_idle)
    : conninfo_(std::move(conninfo)), max_(max_size == 0 ? 1 : max_size),
      timeout_(acquire_timeout), max_idle_(max_idle) {}

Pool::Handle Pool::acquire(Use use) {
  const bool bulk = use == Use::Bulk;
  std::unique_lock lk(m_);
  auto deadline = std::chrono::steady_clock::now() + timeout_;
  bool may_open = true;  // false once opening failed while idle connections were there
  for (;;) {
    // The most recently returned idle connection of the same use; else a new
    // one while below the bound; else the most recent idle one of the other use.
    auto it = std::find_if(idle_.rbegin(), idle_.rend(), [bulk](const Idle& i) { return i.bulk == bulk; });
    // With no idle connection left, opening is the only way: it is tried
    // again (and its failure thrown) even after an earlier failure, else a
    // server that went away with idle connections in the pool left this loop
    // spinning once they had all been found dead (test_pg_restart).
    if (it == idle_.rend() && open_ < max_ && (may_open || idle_.empty())) {
      try {
        return Handle(this, open_connection(lk), bulk);
      } catch (...) {  // the server refuses new connections (or is away): an idle one may still work
        if (idle_.empty()) throw;
        may_open = false;
        continue;
      }
    }
    if (it == idle_.rend()) it = idle_.rbegin();
    if (it != idle_.rend()) {
      Idle picked = std::move(*it);
      idle_.erase(std::next(it).base());
      lk.unlock();
      std::unique_ptr<Connection> c = std::move(picked.c);
      if (c->alive()) return Handle(this, std::move(c), bulk || picked.bulk);
      // A dead idle connection (the server restarted or went away): replace it.
      c.reset();
      lk.lock();
      --open_;
      continue;
    }
    if (cv_.wait_until(lk, deadline) == std::cv_status::timeout && idle_.empty() &&
        open_ >= max_)
      throw DbError("database: no free connection in the pool after " +
                        std::to_string(timeout_.count()) + " ms (pool size " +
                        std::to_string(max_) + ")",
                    "53300");
  }
}

std::unique_ptr<Connection> Pool::open_connection(std::unique_lock<std::mutex>& lk) {
  const auto now = std::chrono::steady_clock::now();
  if (failures_ > 0 && now < retry_at_)
    throw DbError::from_server("connect", "08001", {}, "reconnecting (" + std::to_string(failures_) +
                                                           " failed attempts)");
  ++open_;
  lk.unlock();
  try {
    auto c = std::make_unique<Connection>(conninfo_);
    lk.lock();
    failures_ = 0;
    return c;
  } catch (...) {
    lk.lock();
    --open_;
    // Doubling backoff: 50 ms, 100 ms, … up to reconnect_backoff_max.
    const auto wait = std::min<std::chrono::milliseconds>(
        reconnect_backoff_max, reconnect_backoff_min * (1 << std::min(failures_, 10)));
    ++failures_;
    retry_at_ = std::chrono::steady_clock::now() + wait;
    cv_.notify_one();
    throw;
  }
}

void Pool::give_back(std::unique_ptr<Connection> c, bool bulk) noexcept {
  bool reuse = c->idle_ok();
  if (!reuse) c.reset();
  const auto now = std::chrono::steady_clock::now();
  std::vector<Idle> stale;  // closed outside the lock
  {
    std::lock_guard lk(m_);
    for (auto it = idle_.begin(); it != idle_.end();) {
      if (now - it->since < max_idle_) {
        ++it;
        continue;
      }
      stale.push_back(std::move(*it));
      it = idle_.erase(it);
      --open_;
    }
    if (reuse)
      idle_.push_back({std::move(c), bulk, now});
    else
      --open_;
  }
  // Bulk and ordinary waiters wait on one condition: wake them all.
  cv_.notify_all();
}

int Pool::connect_failures() const {
  std::lock_guard lk(m_);
  return failures_;
}

std::size_t Pool::open_count() const {
  std::lock_guard lk(m_);
  return open_;
}

}  // namespace strapgrav::db
