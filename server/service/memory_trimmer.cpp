#include "server/service/memory_trimmer.hpp"

#include <malloc.h>

namespace strapgrav::server {

MemoryTrimmer::MemoryTrimmer(std::chrono::milliseconds period) : period_(period) {
  ::mallopt(M_MMAP_THRESHOLD, kMmapThresholdBytes);
  thread_ = std::thread([this] { run(); });
}

MemoryTrimmer::~MemoryTrimmer() {
  {
    std::lock_guard lk(m_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void MemoryTrimmer::run() {
  std::unique_lock lk(m_);
  while (!cv_.wait_for(lk, period_, [this] { return stop_; })) {
    lk.unlock();
    ::malloc_trim(0);  // pad 0: keep nothing beyond what is in use
    lk.lock();
  }
}

}  // namespace strapgrav::server
