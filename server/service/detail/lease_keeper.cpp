#include "server/service/detail/lease_keeper.hpp"

#include <algorithm>
#include <chrono>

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

void LeaseKeeper::run() {
  auto last_ok = steady_clock::now();
  const auto period = milliseconds(static_cast<long>(heartbeat_s_ * 1000));
  const auto lease = milliseconds(static_cast<long>(lease_s_ * 1000));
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
    auto [stage, fraction] = ctx_->snapshot();
    try {
      const db::Heartbeat beat = queue_.heartbeat(fence_, fraction, stage);
      if (failing && beat != db::Heartbeat::LeaseLost)
        log_line("info", tag_ + ": heartbeat renewed again after " +
                             std::to_string(duration<double>(steady_clock::now() - last_ok).count()) + " s");
      failing = false;
      switch (beat) {
        case db::Heartbeat::Ok: last_ok = steady_clock::now(); break;
        case db::Heartbeat::CancelRequested:
          last_ok = steady_clock::now();
          ctx_->request_stop(StopReason::Cancelled);
          break;
        case db::Heartbeat::LeaseLost: ctx_->request_stop(StopReason::LeaseLost); return;
      }
    } catch (const std::exception& e) {
      if (!failing) log_line("warn", tag_ + ": heartbeat failed (retrying): " + e.what());
      failing = true;
      // Without a renewal for a whole lease, another worker may own the job.
      if (steady_clock::now() - last_ok > lease) {
        log_line("warn", tag_ + ": no heartbeat for a whole lease; stopping");
        ctx_->request_stop(StopReason::LeaseLost);
        return;
      }
    }
  }
}

}  // namespace strapgrav::server::detail
