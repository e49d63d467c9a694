#include "server/service/detail/lease_keeper.hpp"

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
  for (;;) {
    {
      std::unique_lock lk(m_);
      cv_.wait_for(lk, period, [&] { return done_ || poked_; });
      if (done_) return;
      poked_ = false;
    }
    auto [stage, fraction] = ctx_->snapshot();
    try {
      switch (queue_.heartbeat(fence_, fraction, stage)) {
        case db::Heartbeat::Ok: last_ok = steady_clock::now(); break;
        case db::Heartbeat::CancelRequested:
          last_ok = steady_clock::now();
          ctx_->request_stop(StopReason::Cancelled);
          break;
        case db::Heartbeat::LeaseLost: ctx_->request_stop(StopReason::LeaseLost); return;
      }
    } catch (const std::exception& e) {
      log_line("warn", tag_ + ": heartbeat failed: " + e.what());
      // Without a renewal for a whole lease, another worker may own the job.
      if (steady_clock::now() - last_ok > lease) {
        ctx_->request_stop(StopReason::LeaseLost);
        return;
      }
    }
  }
}

}  // namespace strapgrav::server::detail
