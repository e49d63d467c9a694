/**
 * @file pool.hpp
 * @brief A bounded pool of database connections shared by threads.
 */
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "db/connection.hpp"

namespace strapgrav::db {

/**
 * @brief At most `max_size` connections, opened lazily; acquire() waits up to
 *        the acquire time-out for a free one, then throws DbError ("53300").
 *
 * A connection that comes back broken or inside a transaction is closed
 * instead of being reused, so one failed request cannot poison the next; an
 * idle connection is probed (Connection::alive()) before it is lent, so
 * the connections a restarted server dropped are replaced, not handed to a
 * request (issue 13, defect 6).
 *
 * Reconnecting: when opening a connection fails, the next attempt waits a
 * backoff (reconnect_backoff_min, doubling up to reconnect_backoff_max;
 * reset by a success); acquire() meanwhile fails at once with DbError
 * "08001" instead of every request knocking on a server that is away.
 *
 * Bulk work (Use::Bulk: upload chunks written or read, 1-MiB messages) is
 * lent the idle connections that did bulk work before, ordinary work the
 * others: libpq keeps a connection's send and receive buffers at the largest
 * message it carried (about 2 MiB each after a chunk) for the connection's
 * life. Lent at random, every connection of the pool came to hold them and
 * the service's memory crept up for minutes (test_soak, issue 13: +12 % after
 * the warm-up); sorted, the buffers stay with as many connections as bulk
 * work runs at once. So a new connection is opened (below the bound) before
 * one of the other use is lent. A connection idle for `max_idle` is closed
 * when another one comes back: the pool, and the buffers with it, follows the
 * concurrency of the last seconds, not the highest there ever was.
 */
class Pool {
 public:
  /// A connection borrowed from the pool; returns it on destruction.
  class Handle {
   public:
    Handle(Handle&& o) noexcept;
    Handle& operator=(Handle&&) = delete;
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    ~Handle();
    /// The borrowed connection.
    Connection& operator*() const noexcept { return *c_; }
    /// The borrowed connection.
    Connection* operator->() const noexcept { return c_.get(); }

   private:
    friend class Pool;
    Handle(Pool* p, std::unique_ptr<Connection> c, bool bulk) noexcept;
    Pool* pool_;
    std::unique_ptr<Connection> c_;
    bool bulk_;  ///< the connection did bulk work (now or before)
  };

  /// What a connection is borrowed for (see the class comment).
  enum class Use {
    Ordinary,  ///< statements with small parameters and results
    Bulk,      ///< upload chunks (db::kChunkBytes) written or read
  };

  /// @param conninfo libpq conninfo or URL; @param max_size upper bound of open connections;
  /// @param acquire_timeout longest wait of acquire(); @param max_idle an idle connection
  /// unused this long is closed (see the class comment)
  Pool(std::string conninfo, std::size_t max_size,
       std::chrono::milliseconds acquire_timeout = std::chrono::seconds(10),
       std::chrono::milliseconds max_idle = std::chrono::seconds(10));
  Pool(const Pool&) = delete;
  Pool& operator=(const Pool&) = delete;

  /// Borrows a connection: an idle one of the same use, else a new one while
  /// below the bound, else an idle one of the other use; throws DbError on time-out.
  Handle acquire(Use use = Use::Ordinary);
  /// The conninfo the pool connects with (for dedicated LISTEN connections).
  [[nodiscard]] const std::string& conninfo() const noexcept { return conninfo_; }
  /// Upper bound of open connections.
  [[nodiscard]] std::size_t max_size() const noexcept { return max_; }
  /// Connections currently open (idle + borrowed).
  [[nodiscard]] std::size_t open_count() const;
  /// Connection attempts that failed in a row (0 once the server answers again).
  [[nodiscard]] int connect_failures() const;

  /// First wait after a failed connection attempt.
  static constexpr std::chrono::milliseconds reconnect_backoff_min{50};
  /// Longest wait between connection attempts (bounds the recovery delay after a restart).
  static constexpr std::chrono::milliseconds reconnect_backoff_max{1000};

 private:
  /// An idle connection and whether it did bulk work.
  struct Idle {
    std::unique_ptr<Connection> c;
    bool bulk = false;
    std::chrono::steady_clock::time_point since;  ///< returned at
  };
  void give_back(std::unique_ptr<Connection> c, bool bulk) noexcept;
  /// Opens a connection (a slot is reserved); records the failure for the backoff.
  std::unique_ptr<Connection> open_connection(std::unique_lock<std::mutex>& lk);
  int failures_ = 0;                                ///< failed connection attempts in a row
  std::chrono::steady_clock::time_point retry_at_;  ///< no attempt before this (backoff)
  std::string conninfo_;
  std::size_t max_;
  std::chrono::milliseconds timeout_;
  std::chrono::milliseconds max_idle_;
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::vector<Idle> idle_;  ///< the most recently returned last
  std::size_t open_ = 0;
};

}  // namespace strapgrav::db
