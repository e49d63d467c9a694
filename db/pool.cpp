#include "db/pool.hpp"

namespace strapgrav::db {

Pool::Handle::Handle(Pool* p, std::unique_ptr<Connection> c) noexcept
    : pool_(p), c_(std::move(c)) {}

Pool::Handle::Handle(Handle&& o) noexcept : pool_(o.pool_), c_(std::move(o.c_)) {
  o.pool_ = nullptr;
}

Pool::Handle::~Handle() {
  if (pool_ && c_) pool_->give_back(std::move(c_));
}

Pool::Pool(std::string conninfo, std::size_t max_size, std::chrono::milliseconds acquire_timeout)
    : conninfo_(std::move(conninfo)), max_(max_size == 0 ? 1 : max_size),
      timeout_(acquire_timeout) {}

Pool::Handle Pool::acquire() {
  std::unique_lock lk(m_);
  auto deadline = std::chrono::steady_clock::now() + timeout_;
  for (;;) {
    if (!idle_.empty()) {
      std::unique_ptr<Connection> c = std::move(idle_.back());
      idle_.pop_back();
      lk.unlock();
      if (c->ok()) return Handle(this, std::move(c));
      // A dead idle connection (server restarted): replace it.
      c.reset();
      lk.lock();
      --open_;
      continue;
    }
    if (open_ < max_) {
      ++open_;
      lk.unlock();
      try {
        return Handle(this, std::make_unique<Connection>(conninfo_));
      } catch (...) {
        lk.lock();
        --open_;
        cv_.notify_one();
        throw;
      }
    }
    if (cv_.wait_until(lk, deadline) == std::cv_status::timeout && idle_.empty() &&
        open_ >= max_)
      throw DbError("database: no free connection in the pool after " +
                        std::to_string(timeout_.count()) + " ms (pool size " +
                        std::to_string(max_) + ")",
                    "53300");
  }
}

void Pool::give_back(std::unique_ptr<Connection> c) noexcept {
  bool reuse = c->idle_ok();
  if (!reuse) c.reset();
  std::lock_guard lk(m_);
  if (reuse)
    idle_.push_back(std::move(c));
  else
    --open_;
  cv_.notify_one();
}

std::size_t Pool::open_count() const {
  std::lock_guard lk(m_);
  return open_;
}

}  // namespace strapgrav::db
