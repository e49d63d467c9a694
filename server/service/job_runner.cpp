#include "server/service/job_runner.hpp"

#include <algorithm>

namespace strapgrav::server {

namespace fs = std::filesystem;

JobContext::JobContext(db::ClaimedJob job, db::Pool& pool, fs::path work_dir)
    : job_(std::move(job)), pool_(pool), dir_(std::move(work_dir)) {}

void JobContext::progress(const std::string& stage, double fraction) {
  std::function<void()> tell;
  {
    std::lock_guard lk(m_);
    if (stage != stage_) tell = stage_listener_;
    stage_ = stage;
    // Progress within an attempt never goes backwards (the contract pollers
    // rely on), whatever order a runner's stages report in.
    fraction_ = std::max(fraction_, fraction < 0 ? 0 : (fraction > 1 ? 1 : fraction));
  }
  if (tell) tell();
}

void JobContext::on_stage_change(std::function<void()> listener) {
  std::lock_guard lk(m_);
  stage_listener_ = std::move(listener);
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

}  // namespace strapgrav::server
