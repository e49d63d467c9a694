#include "server/service/detail/lease_keeper.hpp"

#include <algorithm>
#include <chrono>
#include <future>
#include <optional>

#include "server/service/service_log.hpp"

namespace strapgrav::server::detail {

using namespace std::chrono;

LeaseKeeper::LeaseKeeper(db::JobQueue& queue, db::Fence fence, std::shared_ptr<JobContext> ctx, double heartbeat_s,
                         double lease_s, std::string tag)
    : queue_(queue), fence_(fence), ctx_(std::move(ctx)), heartbeat_s_(heartbeat_s), lease_s_(lease_s),
      tag_(std::move(tag)) {}

LeaseKeeper::~LeaseKeeper() { stop(); }

void LeaseKeeper::start() {
  thread_ = std::thread([this] { run(); });
}

void LeaseKeeper::poke() {
  std::lock_guard hl(m_);
  poked_ = true;
  cv_.notify_all();
}

void LeaseKeeper::stop() {
  {
    std::lock_guard lk(m_);
    done_ = true;
    cv_.notify_all();
  }
  if (thread_.joinable()) thread_.join();
}

std::optional<db::Heartbeat> LeaseKeeper::beat_before(steady_clock::time_point deadline) {
  auto [stage, fraction] = ctx_->snapshot();
  // The statement runs on its own thread so that this one can keep the
  // lease's time: under a cut network link (no RST) it blocks until the
  // connection's TCP time-outs (db/connection_options.hpp) end it, which
  // may be later than the lease.
  std::future<db::Heartbeat> pending =
      std::async(std::launch::async, [this, stage = stage, fraction = fraction] {
        return queue_.heartbeat(fence_, fraction, stage);
      });
  if (pending.wait_until(deadline) == std::future_status::timeout) {
    // Without a renewal for a whole lease, another worker may own the job.
    log_line("warn", tag_ + ": no heartbeat for a whole lease; stopping");
    ctx_->request_stop(StopReason::LeaseLost);
    pending.wait();  // bounded by those time-outs; its outcome no longer matters
    return std::nullopt;
  }
  return pending.get();  // rethrows the statement's error
}

void LeaseKeeper::run() {
  const auto period = milliseconds(static_cast<long>(heartbeat_s_ * 1000));
  const auto lease = milliseconds(static_cast<long>(lease_s_ * 1000));
  // The lease the database holds ends `lease` after it ran the last renewal,
  // which is after that renewal was sent: counted from the sending, the
  // deadline here comes before another worker may claim the job.
  auto renewed_at = steady_clock::now();
  // While the database is away (restarting), the next try comes after at
  // most a second instead of a whole period, so that the lease is renewed
  // as soon as it is back (issue 13, defect 6); one line when it fails, one
  // when it is back.
  const auto retry = std::min(period, milliseconds(1000));
  bool failing = false;
  for (;;) {
    {
      std::unique_lock lk(m_);
      cv_.wait_for(lk, failing ? retry : period, [&] { return done_ || poked_; });
      if (done_) return;
      poked_ = false;
    }
    const auto sent = steady_clock::now();
    try {
      const std::optional<db::Heartbeat> beat = beat_before(renewed_at + lease);
      if (!beat) return;  // the lease ran out while the statement hung: the job was stopped
      if (failing && *beat != db::Heartbeat::LeaseLost)
        log_line("info", tag_ + ": heartbeat renewed again after " +
                             std::to_string(duration<double>(steady_clock::now() - renewed_at).count()) + " s");
      failing = false;
      switch (*beat) {
        case db::Heartbeat::Ok: renewed_at = sent; break;
        case db::Heartbeat::CancelRequested:
          renewed_at = sent;
          ctx_->request_stop(StopReason::Cancelled);
          break;
        case db::Heartbeat::LeaseLost: ctx_->request_stop(StopReason::LeaseLost); return;
      }
    } catch (const std::exception& e) {
      if (!failing) log_line("warn", tag_ + ": heartbeat failed (retrying): " + e.what());
      failing = true;
      if (steady_clock::now() - renewed_at > lease) {
        log_line("warn", tag_ + ": no heartbeat for a whole lease; stopping");
        ctx_->request_stop(StopReason::LeaseLost);
        return;
      }
    }
  }
}

}  // namespace strapgrav::server::detail
