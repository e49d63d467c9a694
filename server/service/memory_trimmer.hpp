/**
 * @file memory_trimmer.hpp
 * @brief Keeps a long-running service's resident set following its live
 *        heap: blocks of 256 KiB and more come from mmap (glibc mallopt(3)
 *        M_MMAP_THRESHOLD) and free heap pages go back to the system at a
 *        fixed period (malloc_trim(3)).
 *
 * glibc raises its mmap threshold to the size of each mapped block freed
 * (up to 32 MiB), so after the first 2-MiB libpq buffer was freed every
 * 1-MiB upload chunk came from the arenas, up to 8 per core, one per thread
 * that allocated (a store and a validation thread per upload, the HTTP
 * handlers, the workers); each arena stayed at its own high-water mark and
 * the resident set rose for minutes under a steady load: 50 -> 75 MiB in
 * test_soak (issue 13) with a live heap of 20 MiB. With the threshold fixed
 * at 256 KiB (which also ends the dynamic adjustment) and a trim every 2 s
 * it stayed at 29-37 MiB. The cost is the page faults of mapping each chunk
 * buffer afresh (256 per MiB), small beside parsing and hashing that MiB.
 */
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace strapgrav::server {

/// Fixes the mmap threshold, then calls malloc_trim(0) every `period` on a thread until destroyed.
class MemoryTrimmer {
 public:
  /// Block size from which allocations are mapped (a 1-MiB upload chunk is).
  static constexpr int kMmapThresholdBytes = 256 * 1024;
  /// Sets the threshold and starts the thread; @param period time between two trims
  explicit MemoryTrimmer(std::chrono::milliseconds period = std::chrono::seconds(2));
  /// Stops and joins the thread.
  ~MemoryTrimmer();
  MemoryTrimmer(const MemoryTrimmer&) = delete;
  MemoryTrimmer& operator=(const MemoryTrimmer&) = delete;

 private:
  void run();
  std::chrono::milliseconds period_;
  std::mutex m_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace strapgrav::server
