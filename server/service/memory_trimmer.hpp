/**
 * @file memory_trimmer.hpp
 * @brief Gives the C library's free heap pages back to the system at a
 *        fixed period (glibc malloc_trim(3)), for long-running processes.
 *
 * glibc returns freed memory to the system only from the top of a heap
 * (M_TRIM_THRESHOLD) and keeps one heap per arena, up to 8 per core: the
 * service's 1-MiB upload chunks, freed on many threads (a store and a
 * validation thread per upload, the HTTP handlers, the workers), left each
 * arena at its own high-water mark, so the resident set followed the rare
 * moments when many chunks were alive at once and rose for minutes under a
 * steady load (test_soak, issue 13). malloc_trim(0) releases the free pages
 * inside every arena (madvise), so the resident set follows the live heap.
 */
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace strapgrav::server {

/// A thread calling malloc_trim(0) every `period` until destroyed.
class MemoryTrimmer {
 public:
  /// Starts the thread; @param period time between two trims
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
